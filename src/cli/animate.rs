//! `splinetess animate`: the movers of a scene's curves as a GIF or APNG.

use super::import::ImportArgs;
use super::stages::{load_scene, Stages};
use splinetess::display::one_line;
use splinetess::output::{self, Destination, Format};
use splinetess::Error;
use std::path::{Path, PathBuf};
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
    #[command(flatten)]
    pub canvas: super::render::Canvas,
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
        canvas,
    } = args;
    if let Some(d) = frames_dir.as_deref().filter(|d| d.exists() && !d.is_dir()) {
        return Err(Error::Usage(format!(
            "--frames-dir {} is a file, not a folder: frames are written into a folder",
            d.display()
        )));
    }
    let dest = Destination::new(&output);
    let container = match Format::choose(&dest, format, &[Format::Gif, Format::Png])? {
        Format::Gif => splinetess::anim::Container::Gif,
        _ => splinetess::anim::Container::Apng,
    };
    let stages = Stages { verbose };
    let gpu = stages.gpu_soon();
    let mut spec = stages.run("parse", |_| load_scene(Some(&scene), &import))?;
    canvas.apply(&mut spec);
    let scene = stages.run("validate", |_| spec.validate())?;
    // The file's form (about 700 bytes a curve) is not needed beside the picture.
    drop(spec);
    let times = splinetess::anim::frame_times(&scene, fps, duration)?;
    check_budget(&scene, times.len())?;
    let gpu = gpu.wait()?;
    let frames = times.len();
    // The frames are written into a hidden folder beside DIR and moved in once the animation
    // is whole: a failed or interrupted run leaves DIR as it was.
    let staging = frames_dir.as_deref().map(FramesStaging::new).transpose()?;
    let request = splinetess::anim::Request {
        fps,
        times,
        output: dest,
        container,
        frames_dir: staging.as_ref().map(|s| s.dir.path().to_path_buf()),
    };
    stages.run("render+encode", |_| {
        splinetess::anim::write_animation(&gpu, &scene, &request)
    })?;
    if let Some(s) = staging {
        s.commit(frames)?;
    }
    if verbose {
        eprintln!(
            "wrote {frames} frames to {}",
            one_line(&request.output.name())
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The hidden folder `.DIR.XXXXXX` beside `--frames-dir DIR` that a run's frames are written
/// into, removed with what it holds when dropped (and by the signal handler).
struct FramesStaging {
    target: PathBuf,
    dir: tempfile::TempDir,
}

impl FramesStaging {
    fn new(target: &Path) -> Result<FramesStaging, Error> {
        let failed = |source| Error::Write {
            path: target.display().to_string(),
            source,
        };
        std::fs::create_dir_all(target).map_err(failed)?;
        let name = target
            .canonicalize()
            .map_err(failed)?
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        // In DIR's parent, so each frame moves in by a rename (one filesystem).
        let dir = output::temporary_dir(parent, &name).map_err(failed)?;
        Ok(FramesStaging {
            target: target.to_path_buf(),
            dir,
        })
    }

    /// Moves the `frames` frames into the folder and removes the frames of earlier runs that
    /// this one has not (`frame_NNNNN.png` from `frames` on); other files are left alone.
    fn commit(self, frames: usize) -> Result<(), Error> {
        let failed = |source| Error::Write {
            path: self.target.display().to_string(),
            source,
        };
        for k in 0..frames {
            let name = frame_name(k);
            std::fs::rename(self.dir.path().join(&name), self.target.join(&name))
                .map_err(failed)?;
        }
        for entry in std::fs::read_dir(&self.target).map_err(failed)? {
            let entry = entry.map_err(failed)?;
            let stale = entry
                .file_name()
                .to_str()
                .and_then(frame_index)
                .is_some_and(|k| k >= frames);
            if stale {
                std::fs::remove_file(entry.path()).map_err(failed)?;
            }
        }
        output::forget_temporary(self.dir.path());
        Ok(())
    }
}

impl Drop for FramesStaging {
    fn drop(&mut self) {
        output::forget_temporary(self.dir.path());
    }
}

/// `frame_00042.png`, as `anim` names frame 42.
fn frame_name(k: usize) -> String {
    format!("frame_{k:05}.png")
}

/// The frame number of a name `anim` gives frames (`frame_` then five or more digits).
fn frame_index(name: &str) -> Option<usize> {
    let digits = name.strip_prefix("frame_")?.strip_suffix(".png")?;
    if digits.len() < 5 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// Most mover shapes (movers, ghosts, trail pieces) one `animate` draws over all its frames:
/// each is a quad drawn every frame, about 40 µs on lavapipe with two cores, so the budget is
/// about 40 s there (a curve of 20 000 keys with `ghosts` draws 20 001 shapes a frame).
pub const MAX_SHAPES: u64 = 1_000_000;

/// Refuses, before anything is rendered, an animation whose frames would draw more than
/// [`MAX_SHAPES`] mover shapes in all, saying what to change.
fn check_budget(scene: &splinetess::ValidScene, frames: usize) -> Result<(), Error> {
    let per_frame = splinetess::anim::Movers::new(scene).capacity() as u64;
    let shapes = per_frame.saturating_mul(frames as u64);
    if shapes > MAX_SHAPES {
        return Err(Error::Usage(format!(
            "animate: {frames} frames of {per_frame} mover shapes each (movers, ghosts at every \
             key, trail pieces) are {shapes} shapes to draw, above the budget of {MAX_SHAPES}: \
             lower --fps or --duration, or give fewer curves `ghosts` (or fewer keys)"
        )));
    }
    Ok(())
}
