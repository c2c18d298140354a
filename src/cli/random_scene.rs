//! `splinetess random-scene`: a scene of random curves of mixed kinds.

use splinetess::display::Num;
use splinetess::output::{self, Destination, Format};
use splinetess::{random, Error};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// Number of curves (at most 10 000 000).
    #[arg(long, default_value_t = 10_000)]
    pub curves: usize,
    /// Seed of the generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Largest half-width of a curve, in units of the 100 × 100 field (> 0, at most 1e17).
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub spread: f64,
    /// Image width and height in pixels, 1 to 16384.
    #[arg(long, default_value_t = 512)]
    pub size: u32,
    /// Output JSON (`-`: standard output).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output format (only json), for names without the extension.
    #[arg(long)]
    pub format: Option<Format>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode, Error> {
    let Args {
        curves,
        seed,
        spread,
        size,
        output,
        format,
    } = args;
    let dest = Destination::new(&output);
    Format::choose(&dest, format, &[Format::Json])?;
    let max = splinetess::scene::MAX_IMAGE_SIDE;
    if size == 0 || size > max {
        return Err(Error::Usage(format!(
            "--size must be in 1..={max} (the largest image side), got {size}"
        )));
    }
    let max_spread = random::MAX_SPREAD;
    if !(spread.is_finite() && spread > 0.0 && spread <= max_spread) {
        return Err(Error::Usage(format!(
            "--spread must be a positive number of at most {max_spread:e}, got {} (tangents \
             reach twice the spread, and the scene format bounds them by ±{:e})",
            Num(spread),
            splinetess::scene::MAX_COORDINATE
        )));
    }
    if curves > random::MAX_CURVES {
        return Err(Error::Usage(format!(
            "--curves must be at most {} (about 130 bytes of JSON each), got {curves}",
            random::MAX_CURVES
        )));
    }
    // Streamed curve by curve: the bytes of `random_scene`'s JSON, never the scene in memory.
    let frame = serde_json::to_string(&random::random_frame(size)).map_err(json_failed)?;
    let head = frame.strip_suffix("]}").unwrap_or(&frame);
    output::write(&dest, |w| {
        w.write_all(head.as_bytes()).map_err(output::failed)?;
        for (i, curve) in random::random_curves(curves, seed, spread).enumerate() {
            if i > 0 {
                w.write_all(b",").map_err(output::failed)?;
            }
            serde_json::to_writer(&mut *w, &curve).map_err(json_failed)?;
        }
        w.write_all(b"]}").map_err(output::failed)
    })?;
    Ok(ExitCode::SUCCESS)
}

fn json_failed(e: serde_json::Error) -> Error {
    output::failed(std::io::Error::other(e))
}
