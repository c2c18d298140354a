fn main() {
    let a: Vec<String> = std::env::args().collect();
    let im = image::open(&a[1]).unwrap().to_rgba8();
    let n = |i: usize, d: u32| a.get(i).map(|s| s.parse().unwrap()).unwrap_or(d);
    let (x0, y0, w, h, ch) = (n(2, 0), n(3, 0), n(4, im.width()), n(5, im.height()), n(6, 0));
    for y in y0..(y0 + h).min(im.height()) {
        let row: String = (x0..(x0 + w).min(im.width())).map(|x| format!("{:x}", im.get_pixel(x, y)[ch as usize] / 16)).collect();
        println!("{row}");
    }
}
