//! `splinetess random-scene`: a scene of random curves of mixed kinds.

use splinetess::output::{self, Destination, Format};
use splinetess::Error;
use std::path::PathBuf;
use std::process::ExitCode;

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// Number of curves.
    #[arg(long, default_value_t = 10_000)]
    pub curves: usize,
    /// Seed of the generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Largest half-width of a curve, in units of the 100 × 100 field (> 0).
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
    if !(spread.is_finite() && spread > 0.0) {
        return Err(Error::Usage(format!(
            "--spread must be a positive number, got {spread}"
        )));
    }
    let scene = splinetess::random::random_scene(curves, seed, spread, size);
    output::write(&dest, |w| {
        serde_json::to_writer(&mut *w, &scene).map_err(|e| output::failed(std::io::Error::other(e)))
    })?;
    Ok(ExitCode::SUCCESS)
}
