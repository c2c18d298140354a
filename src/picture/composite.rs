//! A picture as strips and their compositing: each strip a run of pixels in one row with its
//! coverage, drawn premultiplied source-over in the target's stored (sRGB-encoded) values, in
//! order, over the background: on the CPU here ([`Picture::composite`]), or by the GPU
//! (`gpu::composite`, from the same strips).

use crate::layout::Strip;

/// A scene as strips in painter's order.
#[derive(Debug, Clone, Default)]
pub struct Picture {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The background, premultiplied RGBA8.
    pub background: [u8; 4],
    /// The strips, composited in order.
    pub strips: Vec<Strip>,
    /// Coverage bytes of solid strips.
    pub alphas: Vec<u8>,
    /// Premultiplied colours of the pixels of varying strips (RGBA8, `r` in the low byte).
    pub colors: Vec<u32>,
    /// Through a camera: the depth (clip z/w) of each pixel of [`Picture::colors`]; the
    /// composite keeps the nearest (`LessEqual`, as a depth buffer does); else empty.
    pub depths: Vec<f32>,
}

/// Premultiplied RGBA8 as one `u32`, `r` in the low byte.
pub(super) fn pack(c: [u8; 4]) -> u32 {
    u32::from_le_bytes(c)
}

/// `round(a·b/255)` in integers.
#[inline]
pub(super) fn mul255(a: u32, b: u32) -> u32 {
    let t = a * b + 128;
    (t + (t >> 8)) >> 8
}

/// Straight sRGB-encoded RGBA in [0, 1] to premultiplied RGBA8.
pub fn premultiplied(c: [f32; 4]) -> [u8; 4] {
    let a = c[3].clamp(0.0, 1.0);
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c[0] * a), q(c[1] * a), q(c[2] * a), q(a)]
}

/// Premultiplied RGBA8 `src` scaled by `coverage`/255, over `dst`.
#[inline]
pub fn over(dst: &mut [u8], src: u32, coverage: u32) {
    let s = src.to_le_bytes();
    let sa = mul255(u32::from(s[3]), coverage);
    let keep = 255 - sa;
    for c in 0..4 {
        let sc = mul255(u32::from(s[c]), coverage);
        dst[c] = (sc + mul255(u32::from(dst[c]), keep)).min(255) as u8;
    }
}

impl Picture {
    /// The image, premultiplied RGBA8, row by row: the background, then every strip over it in
    /// order.
    pub fn composite(&self) -> Vec<u8> {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut image = Vec::with_capacity(w * h * 4);
        for _ in 0..w * h {
            image.extend_from_slice(&self.background);
        }
        let threads = crate::parallel::threads().min(h.max(1));
        let band = h.div_ceil(threads.max(1)).max(1);
        let bands: Vec<(usize, &mut [u8])> = image.chunks_mut(band * w * 4).enumerate().collect();
        crate::parallel::run_jobs(bands, |(b, pixels)| {
            let rows = (b * band) as u32..((b + 1) * band) as u32;
            self.composite_rows(rows, pixels);
        });
        image
    }

    /// Composites the strips of `rows` into `pixels`, which hold those rows.
    pub fn composite_rows(&self, rows: std::ops::Range<u32>, pixels: &mut [u8]) {
        let w = self.width as usize;
        let mut depth = if self.depths.is_empty() {
            Vec::new()
        } else {
            vec![1.0f32; w * rows.len()]
        };
        for s in &self.strips {
            if !rows.contains(&s.y) {
                continue;
            }
            let row = (s.y - rows.start) as usize * w;
            let (x, n, o) = (s.x as usize, s.len as usize, s.offset as usize);
            let px = &mut pixels[(row + x) * 4..(row + x + n) * 4];
            if s.color != 0 {
                for (p, &a) in px.chunks_exact_mut(4).zip(&self.alphas[o..o + n]) {
                    over(p, s.color, u32::from(a));
                }
            } else if depth.is_empty() {
                for (p, &c) in px.chunks_exact_mut(4).zip(&self.colors[o..o + n]) {
                    over(p, c, 255);
                }
            } else {
                let z = &mut depth[row + x..row + x + n];
                let colors = self.colors[o..o + n].iter().zip(&self.depths[o..o + n]);
                for ((p, (&c, &d)), z) in px.chunks_exact_mut(4).zip(colors).zip(z) {
                    if d <= *z {
                        over(p, c, 255);
                        *z = d;
                    }
                }
            }
        }
    }
}
