//! What the subcommands share: their stages timed and shown, the GPU opened beside parsing, the
//! scene loaded, a render streamed to its destination.

use super::import::ImportArgs;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use splinetess::output::{self, Destination};
use splinetess::{io, legend, text, Error, Gpu, Scene, ValidScene};
use std::io::IsTerminal;
use std::path::Path;
use std::time::{Duration, Instant};

/// The scene rendered when `render` is given none: every kind side by side.
const DEMO_SCENE: &str = include_str!("../../golden/demo.json");

/// Runs the command's stages: with `--verbose`, each stage's wall time on stderr; on a terminal,
/// a spinner for any stage still running after a second (nothing in pipes and CI logs).
pub struct Stages {
    pub verbose: bool,
}

impl Stages {
    pub fn run<T>(&self, name: &str, f: impl FnOnce(&ProgressBar) -> T) -> T {
        let (bar, _shown_after) = spinner(name);
        let start = Instant::now();
        let out = f(&bar);
        bar.finish_and_clear();
        if self.verbose {
            let ms = start.elapsed().as_secs_f64() * 1e3;
            eprintln!("{name:>16}: {ms:10.1} ms");
        }
        out
    }

    pub fn scene(&self, path: Option<&Path>, import: &ImportArgs) -> Result<ValidScene, Error> {
        let scene = self.run("parse", |_| load_scene(path, import))?;
        Ok(self.run("validate", |_| scene.validate())?)
    }

    pub fn gpu(&self) -> Result<Gpu, Error> {
        self.gpu_soon().wait()
    }

    /// Opens the GPU on a thread of its own, so that instance, adapter and device creation
    /// (about 80 ms on lavapipe) overlaps reading and validating the scene.
    pub fn gpu_soon(&self) -> PendingGpu {
        let verbose = self.verbose;
        PendingGpu(Some(std::thread::spawn(move || {
            let start = Instant::now();
            let gpu = Gpu::new();
            (gpu, start.elapsed(), verbose)
        })))
    }
}

/// A GPU being opened by [`Stages::gpu_soon`]. Dropped unused (the scene was refused), it
/// still waits for the thread: a process must not exit while a driver initialises.
pub struct PendingGpu(Option<std::thread::JoinHandle<OpenedGpu>>);

pub type OpenedGpu = (Result<Gpu, splinetess::Error>, Duration, bool);

impl PendingGpu {
    pub fn wait(mut self) -> Result<Gpu, Error> {
        let opened = self.0.take().map(|t| t.join());
        let Some(Ok((gpu, took, verbose))) = opened else {
            return Err(Error::Gpu("the thread opening the GPU panicked".into()));
        };
        let gpu = gpu?;
        if verbose {
            let ms = took.as_secs_f64() * 1e3;
            // Opened beside parse and validate: its time is not added to theirs.
            eprintln!("{:>16}: {ms:10.1} ms", "adapter");
            eprintln!("adapter: {}", gpu.describe());
        }
        Ok(gpu)
    }
}

impl Drop for PendingGpu {
    fn drop(&mut self) {
        if let Some(t) = self.0.take() {
            let _ = t.join();
        }
    }
}

/// A spinner hidden until a second has passed (never shown when stderr is not a terminal); the
/// returned sender ends the wait when dropped.
fn spinner(name: &str) -> (ProgressBar, Option<std::sync::mpsc::Sender<()>>) {
    if !std::io::stderr().is_terminal() {
        return (ProgressBar::hidden(), None);
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} {elapsed}") {
        bar.set_style(style);
    }
    bar.set_message(name.to_string());
    bar.enable_steady_tick(Duration::from_millis(100));
    let (tx, rx) = std::sync::mpsc::channel::<()>();
    let shown = bar.clone();
    std::thread::spawn(move || {
        if rx.recv_timeout(Duration::from_secs(1))
            == Err(std::sync::mpsc::RecvTimeoutError::Timeout)
            && !shown.is_finished()
        {
            shown.set_draw_target(ProgressDrawTarget::stderr());
        }
    });
    (bar, Some(tx))
}

/// The scene of `path` (none: the demo): a file of another tool imported (by `import`'s
/// flags), else the scene JSON.
pub fn load_scene(path: Option<&Path>, import: &ImportArgs) -> Result<Scene, Error> {
    if let Some(p) = path {
        if let Some(scene) = import.load(p)? {
            return Ok(scene);
        }
    }
    let text = match path {
        Some(p) => read_scene_text(p)?,
        None => DEMO_SCENE.to_string(),
    };
    Ok(Scene::from_json(&text)?)
}

/// The text of the scene file `path`; `-` is standard input, as for every Unix tool.
pub fn read_scene_text(path: &Path) -> Result<String, Error> {
    let read = if path.as_os_str() == "-" {
        std::io::read_to_string(std::io::stdin().lock())
    } else {
        std::fs::read_to_string(path)
    };
    read.map_err(|source| Error::Read {
        path: input_name(path),
        source,
    })
}

/// An input file's name in messages: `standard input` for `-`.
pub fn input_name(path: &Path) -> String {
    if path.as_os_str() == "-" {
        "standard input".into()
    } else {
        path.display().to_string()
    }
}

pub fn open_gpu(verbose: bool) -> Result<Gpu, Error> {
    Stages { verbose }.gpu()
}

/// Renders `scene` with its title, legend and `labels` and streams the PNG to `dest` band by
/// band (the image is never held whole).
pub fn write_render(
    gpu: &Gpu,
    scene: &ValidScene,
    labels: &[text::Label],
    dest: &Destination,
) -> Result<(), Error> {
    output::write(dest, |w| {
        io::write_png_rows(w, scene.width, scene.height, |png| {
            legend::render_rows(gpu, scene, labels, &mut |rows| {
                png.write_all(rows).map_err(output::failed)
            })
        })
    })
}
