//! Image comparison by the golden rule the project's own tests use: a pixel matches when every
//! channel is within [`Tolerance::max_channel_diff`] of the reference's pixel at the same place,
//! and the images agree when at most [`Tolerance::max_pixels`] pixels do not match (by default
//! 0.2 % of the reference's *lit* pixels, those that are not the background).
//!
//! Measured over every golden scene, lavapipe (Vulkan) and llvmpipe (GL) differ by at most 1/255
//! but for one pixel at 6/255, so the default 16/255 leaves room for a real GPU's arithmetic,
//! while a curve moved by one pixel or a missing curve fails.
//!
//! ```
//! use splinetess::compare::{compare, Tolerance};
//! let a = image::RgbaImage::from_pixel(8, 8, image::Rgba([16, 16, 24, 255]));
//! let mut b = a.clone();
//! b.put_pixel(3, 3, image::Rgba([255, 136, 0, 255]));
//! let c = compare(&b, &a, &Tolerance::default())?;
//! assert_eq!((c.pixels_over, c.worst, c.passed), (1, 239, false));
//! # Ok::<(), splinetess::Error>(())
//! ```

use crate::error::Error;
use image::RgbaImage;
use std::path::Path;

/// The channel difference of the golden rule, out of 255.
pub const DEFAULT_MAX_CHANNEL_DIFF: u8 = 16;
/// The share of the reference's lit pixels that may differ by more, by default (0.2 %).
pub const DEFAULT_MAX_FRACTION: f64 = 0.002;

/// How many pixels may be over the channel difference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MaxPixels {
    /// A count of pixels.
    Count(u64),
    /// A fraction of the reference's lit pixels, rounded up (`0.002` is 0.2 %).
    FractionOfLit(f64),
}

impl MaxPixels {
    /// Parses `40` (a count) or `0.2%` (a percentage of the lit pixels).
    pub fn parse(text: &str) -> Result<MaxPixels, String> {
        let t = text.trim();
        if let Some(p) = t.strip_suffix('%') {
            match p.trim().parse::<f64>() {
                Ok(v) if v.is_finite() && (0.0..=100.0).contains(&v) => {
                    Ok(MaxPixels::FractionOfLit(v / 100.0))
                }
                _ => Err(format!(
                    "{text:?} is not a percentage in 0%..=100% (or a pixel count)"
                )),
            }
        } else {
            t.parse::<u64>().map(MaxPixels::Count).map_err(|_| {
                format!("{text:?} is not a pixel count (or a percentage such as 0.2%)")
            })
        }
    }
}

impl std::fmt::Display for MaxPixels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MaxPixels::Count(n) => write!(f, "{n}"),
            MaxPixels::FractionOfLit(x) => write!(f, "{}%", x * 100.0),
        }
    }
}

/// The thresholds of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Largest difference of any channel (R, G, B or A) for a pixel to match, out of 255.
    pub max_channel_diff: u8,
    /// How many pixels may fail to match.
    pub max_pixels: MaxPixels,
    /// The background, whose pixels in the reference are not lit; `None`: the reference's most
    /// frequent colour.
    pub background: Option<[u8; 4]>,
}

impl Default for Tolerance {
    /// The golden rule: 16/255, 0.2 % of the lit pixels, the background found in the reference.
    fn default() -> Tolerance {
        Tolerance {
            max_channel_diff: DEFAULT_MAX_CHANNEL_DIFF,
            max_pixels: MaxPixels::FractionOfLit(DEFAULT_MAX_FRACTION),
            background: None,
        }
    }
}

/// What a comparison found.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Image width and height.
    pub size: (u32, u32),
    /// Pixels with a channel differing by more than the tolerance.
    pub pixels_over: u64,
    /// The largest channel difference anywhere, out of 255.
    pub worst: u8,
    /// Pixels of the reference that are not the background.
    pub lit: u64,
    /// The background the lit pixels were counted against.
    pub background: [u8; 4],
    /// Pixels allowed over the tolerance.
    pub allowed: u64,
    /// Whether `pixels_over <= allowed`.
    pub passed: bool,
    /// The pixels over the tolerance in red, the others as a dim grey of the actual image.
    pub difference: RgbaImage,
}

impl Comparison {
    /// One line for a log: the pixels over, the allowance and the worst difference.
    pub fn summary(&self, tolerance: &Tolerance) -> String {
        let total = self.size.0 as u64 * self.size.1 as u64;
        let allowed = match tolerance.max_pixels {
            MaxPixels::Count(n) => format!("allowed {n}"),
            MaxPixels::FractionOfLit(_) => format!(
                "allowed {}: {} of {} lit",
                self.allowed, tolerance.max_pixels, self.lit
            ),
        };
        format!(
            "{} of {total} pixels over {}/255 ({allowed}), worst difference {}/255: {}",
            self.pixels_over,
            tolerance.max_channel_diff,
            self.worst,
            if self.passed { "within" } else { "NOT within" }
        )
    }
}

/// Compares `actual` with the `reference` pixel by pixel (see the module's rule). Images of
/// different sizes are an error ([`Error::ImageMismatch`]).
pub fn compare(
    actual: &RgbaImage,
    reference: &RgbaImage,
    tolerance: &Tolerance,
) -> Result<Comparison, Error> {
    if actual.dimensions() != reference.dimensions() {
        return Err(Error::ImageMismatch(format!(
            "the image is {}×{} pixels, the reference {}×{}",
            actual.width(),
            actual.height(),
            reference.width(),
            reference.height()
        )));
    }
    let background = tolerance
        .background
        .unwrap_or_else(|| most_frequent(reference));
    // On the raw bytes, an equal pixel at the cost of one comparison: a 16384² reference is
    // 268 million pixels.
    let mut raw = vec![0u8; actual.as_raw().len()];
    let (mut over, mut worst, mut lit) = (0u64, 0u8, 0u64);
    let pixels = actual.as_raw().chunks_exact(4);
    for ((p, q), d) in pixels
        .zip(reference.as_raw().chunks_exact(4))
        .zip(raw.chunks_exact_mut(4))
    {
        let diff = if p == q {
            0
        } else {
            (0..4).map(|k| p[k].abs_diff(q[k])).max().unwrap_or(0)
        };
        worst = worst.max(diff);
        lit += u64::from(q != background);
        let shown = if diff > tolerance.max_channel_diff {
            over += 1;
            [255, 0, 0, 255]
        } else {
            let g = ((p[0] as u16 + p[1] as u16 + p[2] as u16) / 12) as u8;
            [g, g, g, 255]
        };
        d.copy_from_slice(&shown);
    }
    let difference = RgbaImage::from_raw(actual.width(), actual.height(), raw)
        .ok_or_else(|| Error::ImageMismatch("the image's pixels do not fill it".into()))?;
    let allowed = match tolerance.max_pixels {
        MaxPixels::Count(n) => n,
        MaxPixels::FractionOfLit(f) => (lit as f64 * f).ceil() as u64,
    };
    Ok(Comparison {
        size: actual.dimensions(),
        pixels_over: over,
        worst,
        lit,
        background,
        allowed,
        passed: over <= allowed,
        difference,
    })
}

/// The colour most pixels of `image` have (ties: the smallest RGBA value).
fn most_frequent(image: &RgbaImage) -> [u8; 4] {
    let mut counts = std::collections::HashMap::<[u8; 4], u64>::new();
    // Counted by runs of one colour: a render is mostly long runs of its background, so a
    // 16384² reference costs thousands of map updates, not 268 million.
    let mut pixels = image.as_raw().chunks_exact(4);
    if let Some(first) = pixels.next() {
        let (mut colour, mut run) = (first, 1u64);
        for p in pixels {
            if p == colour {
                run += 1;
            } else {
                *counts.entry(pixel(colour)).or_default() += run;
                (colour, run) = (p, 1);
            }
        }
        *counts.entry(pixel(colour)).or_default() += run;
    }
    counts
        .into_iter()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
        .map_or([0; 4], |(c, _)| c)
}

fn pixel(bytes: &[u8]) -> [u8; 4] {
    [bytes[0], bytes[1], bytes[2], bytes[3]]
}

/// Reads a PNG (or any format the build decodes) as RGBA: [`Error::Read`] when the file cannot
/// be read, [`Error::Decode`] when it is not an image or is larger than the largest render
/// ([`MAX_IMAGE_SIDE`](crate::scene::MAX_IMAGE_SIDE) on each side), whose pixels are decoded
/// whatever their count: every render of the tool can be a reference.
pub fn read_image(path: &Path) -> Result<RgbaImage, Error> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| Error::Read {
        path: name.clone(),
        source,
    })?;
    let decode = |why: String| Error::Decode {
        path: name.clone(),
        why,
    };
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(&bytes[..]))
            .with_guessed_format()
            .map_err(|e| decode(e.to_string()))
    };
    let (w, h) = reader()?
        .into_dimensions()
        .map_err(|e| decode(e.to_string()))?;
    let side = crate::scene::MAX_IMAGE_SIDE;
    if w > side || h > side {
        return Err(decode(format!(
            "{w}×{h} pixels is too large (the largest render is {side}×{side})"
        )));
    }
    // The decoder's own limit (512 MiB) is below a 16384² render's 1 GiB: room for the largest
    // image at 16 bits per channel, the widest a PNG has, and nothing beyond.
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(side);
    limits.max_image_height = Some(side);
    limits.max_alloc = Some(u64::from(side) * u64::from(side) * 8 + (64 << 20));
    let mut reader = reader()?;
    reader.limits(limits);
    reader
        .decode()
        .map(image::DynamicImage::into_rgba8)
        .map_err(|e| decode(e.to_string()))
}

/// `out.png` → `out-difference.png`, beside it.
pub fn difference_path(output: &Path) -> std::path::PathBuf {
    let stem = output.file_stem().unwrap_or_default().to_string_lossy();
    output.with_file_name(format!("{stem}-difference.png"))
}

/// A scene's background (straight RGBA floats) as the 8-bit pixel the renderer writes.
pub fn background_pixel(background: [f32; 4]) -> [u8; 4] {
    background.map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
}
