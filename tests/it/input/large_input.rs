//! A 100 MB scene file renders correctly within bounded memory.
//!
//! Peak resident memory measured at 0.9 GB, asserted below 3 GB; 45 s on a 2-core machine before
//! strokes compared competing segments, 3.5 min with it at load average 5.

use crate::common;

use std::io::Write;

/// Peak resident memory of a running process, from /proc (Linux), in bytes.
fn peak_rss(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn a_100_mb_scene_renders_within_bounded_memory() {
    if common::gpu().is_none() {
        return;
    }
    let path = common::tmp("scene-100mb.json");
    // 5 000 random walks of 1 000 points, steps of about a pixel: about 100 MB of JSON. (Long
    // random segments crossing the whole picture a thousand times per curve would time the
    // scan converter, which costs 16 crossings per pixel of every edge's height, not memory.)
    let mut rng = splinetess::random::Rng::new(71);
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    write!(f, r#"{{"width": 256, "height": 256, "curves": ["#).unwrap();
    for c in 0..5000 {
        if c > 0 {
            write!(f, ",").unwrap();
        }
        write!(
            f,
            r#"{{"kind": "linear", "samples_per_segment": 1, "points": ["#
        )
        .unwrap();
        let (mut x, mut y) = (rng.range(0.0, 1000.0), rng.range(0.0, 1000.0));
        for p in 0..1000 {
            let sep = if p > 0 { "," } else { "" };
            write!(f, "{sep}[{x:.6},{y:.6}]").unwrap();
            x = (x + rng.range(-4.0, 4.0)).clamp(0.0, 1000.0);
            y = (y + rng.range(-4.0, 4.0)).clamp(0.0, 1000.0);
        }
        write!(f, "]}}").unwrap();
    }
    write!(f, "]}}").unwrap();
    f.flush().unwrap();
    drop(f);
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size >= 100_000_000, "{size} bytes");

    let out = common::tmp("scene-100mb.png");
    let mut child = common::bin()
        .arg("render")
        .arg(&path)
        .arg("-o")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut peak = 0;
    let status = loop {
        if let Some(rss) = peak_rss(child.id()) {
            peak = peak.max(rss);
        }
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert!(status.success(), "render of the 100 MB scene failed");
    let img = common::read_png(&out);
    assert_eq!(img.dimensions(), (256, 256));
    // 5 000 walks cover most of the picture inside the 5 % margin (232² ≈ 54 000 pixels).
    let bg = [16, 16, 24, 255];
    assert!(common::lit(&img, bg) > 50_000);
    eprintln!("100 MB scene: peak resident memory {} MB", peak >> 20);
    assert!(peak < 3 << 30, "peak resident memory {peak} bytes");
    std::fs::remove_file(&path).unwrap();
}
