//! Times `picture::paint` of a scene (the CPU half of `render`), median of N runs.
use std::time::Instant;
fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("scene.json");
    let n: usize = args.next().map_or(5, |s| s.parse().unwrap());
    let text = std::fs::read_to_string(path).unwrap();
    let scene = splinetess::Scene::from_json(&text)
        .unwrap()
        .validate()
        .unwrap();
    let mut times = vec![];
    for _ in 0..n {
        let t = Instant::now();
        let p = splinetess::picture::paint(&scene).unwrap();
        let img = p.composite();
        times.push(t.elapsed().as_secs_f64());
        std::hint::black_box(img);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "paint+composite median {:.3} s (min {:.3})",
        times[n / 2],
        times[0]
    );
}
