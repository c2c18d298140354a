//! `splinetess animate`: the movers of a scene's curves as a GIF or APNG.

use super::import::ImportArgs;
use super::stages::Stages;
use splinetess::output::{Destination, Format};
use splinetess::Error;
use std::path::PathBuf;
use std::process::ExitCode;

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// Scene JSON file (curves with a `mover`).
    pub scene: PathBuf,
    #[command(flatten)]
    pub import: ImportArgs,
    /// Output, `.gif` or `.png` (`-`: standard output).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output format, gif or png, for names without the extension.
    #[arg(long)]
    pub format: Option<Format>,
    /// Frames per second, 1 to 240.
    #[arg(long, default_value_t = 30)]
    pub fps: u32,
    /// Also write every frame as DIR/frame_00000.png, … (for video tools).
    #[arg(long, value_name = "DIR")]
    pub frames_dir: Option<PathBuf>,
    /// Seconds from the first key (default: to the last key of the curves with movers).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
}

/// Runs the subcommand.
pub fn run(args: Args, verbose: bool) -> Result<ExitCode, Error> {
    let Args {
        scene,
        import,
        output,
        format,
        fps,
        frames_dir,
        duration,
    } = args;
    let dest = Destination::new(&output);
    let container = match Format::choose(&dest, format, &[Format::Gif, Format::Png])? {
        Format::Gif => splinetess::anim::Container::Gif,
        _ => splinetess::anim::Container::Apng,
    };
    let stages = Stages { verbose };
    let gpu = stages.gpu_soon();
    let scene = stages.scene(Some(&scene), &import)?;
    let times = splinetess::anim::frame_times(&scene, fps, duration)?;
    let gpu = gpu.wait()?;
    let frames = times.len();
    let request = splinetess::anim::Request {
        fps,
        times,
        output: dest,
        container,
        frames_dir,
    };
    stages.run("render+encode", |_| {
        splinetess::anim::write_animation(&gpu, &scene, &request)
    })?;
    if verbose {
        eprintln!("wrote {frames} frames to {}", request.output.name());
    }
    Ok(ExitCode::SUCCESS)
}
