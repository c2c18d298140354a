//! The `splinetess` command-line tool.

use clap::{error::ErrorKind, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use splinetess::compare::{self, MaxPixels, Tolerance};
use splinetess::io::Column;
use splinetess::kind::{Ends, KindName, Tcb};
use splinetess::output::{self, Destination, Format};
use splinetess::{batch::Options, bench, cpu, io, text, Error, Gpu, Scene};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The scene rendered when `render` is given none: every kind side by side.
const DEMO_SCENE: &str = include_str!("../golden/demo.json");

#[derive(Parser)]
#[command(
    name = "splinetess",
    version,
    about = "Tessellate and render spline trajectories on the GPU"
)]
struct Cli {
    /// Print the adapter and each stage's time on stderr.
    #[arg(long, short, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Backend {
    /// The compute shader (Vulkan, else GL).
    Gpu,
    /// The f64 reference evaluator.
    Cpu,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (default: the built-in demo of every kind) to a PNG.
    Render {
        /// Scene JSON file; omitted: the demo scene.
        scene: Option<PathBuf>,
        /// Output PNG (`-`: standard output).
        #[arg(short, long, default_value = "splinetess.png")]
        output: PathBuf,
        /// Output format (only png), for names without the extension.
        #[arg(long)]
        format: Option<Format>,
        /// Image width in pixels, instead of the scene's.
        #[arg(long)]
        width: Option<u32>,
        /// Image height in pixels, instead of the scene's.
        #[arg(long)]
        height: Option<u32>,
        /// Background colour (`#rrggbb` or `#rrggbbaa`), instead of the scene's.
        #[arg(long)]
        background: Option<String>,
        #[command(flatten)]
        expect: Expect,
    },
    /// Compare two images by the golden rule (exit 0 within, 1 not); one line on stdout.
    Compare {
        /// The image to check.
        actual: PathBuf,
        /// The reference image.
        reference: PathBuf,
        /// Write the difference image here (pixels over the tolerance in red).
        #[arg(long)]
        diff: Option<PathBuf>,
        #[command(flatten)]
        tolerance: ToleranceArgs,
    },
    /// Tessellate a scene's curves into a CSV of vertices
    /// (curve,vertex,t,x,y,z,dx,dy,dz,ddx,ddy,ddz,s).
    Tessellate {
        /// Scene JSON file.
        scene: PathBuf,
        /// Output file, `.csv` or `.npy` (`-`: standard output).
        #[arg(short, long)]
        output: PathBuf,
        /// Output format, csv or npy (default: from the extension; csv on standard output).
        #[arg(long)]
        format: Option<Format>,
        /// Columns to write, comma-separated, in this order (default: all 13).
        #[arg(long)]
        columns: Option<String>,
        /// Which path evaluates the curves.
        #[arg(long, value_enum, default_value_t = Backend::Gpu)]
        backend: Backend,
    },
    /// Draw a kind's blending functions b_0 … b_3 over u ∈ [0, 1] (Lagrange and natural: the
    /// cardinal functions through --points equispaced nodes).
    PlotBasis {
        /// The kind.
        kind: KindName,
        /// Output PNG (`-`: standard output).
        #[arg(short, long, default_value = "basis.png")]
        output: PathBuf,
        /// Output format (only png), for names without the extension.
        #[arg(long)]
        format: Option<Format>,
        /// Tension (cardinal, kochanek-bartels; default 0).
        #[arg(long, allow_negative_numbers = true)]
        tension: Option<f64>,
        /// Bias (cardinal, kochanek-bartels; default 0).
        #[arg(long, allow_negative_numbers = true)]
        bias: Option<f64>,
        /// Continuity (kochanek-bartels; default 0).
        #[arg(long, allow_negative_numbers = true)]
        continuity: Option<f64>,
        /// Nodes of the Lagrange and natural cardinal functions, 2 to 24 (default 4).
        #[arg(long)]
        points: Option<usize>,
    },
    /// Render the movers of a scene's curves as an animated GIF or PNG (APNG), by extension.
    Animate {
        /// Scene JSON file (curves with a `mover`).
        scene: PathBuf,
        /// Output, `.gif` or `.png` (`-`: standard output).
        #[arg(short, long)]
        output: PathBuf,
        /// Output format, gif or png, for names without the extension.
        #[arg(long)]
        format: Option<Format>,
        /// Frames per second, 1 to 240.
        #[arg(long, default_value_t = 30)]
        fps: u32,
        /// Also write every frame as DIR/frame_00000.png, … (for video tools).
        #[arg(long, value_name = "DIR")]
        frames_dir: Option<PathBuf>,
        /// Seconds from the first key (default: to the last key of the curves with movers).
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
    },
    /// Validate scene files without a GPU: every problem, one per line on stdout as
    /// `FILE: PATH: message`; exit 2 if any, 0 and nothing printed when all are valid.
    Check {
        /// Scene JSON files.
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
    },
    /// Print the JSON Schema (draft 2020-12) of the scene format.
    Schema,
    /// List the curve kinds with their end conditions and the points each needs.
    Kinds,
    /// Measure batched tessellation throughput on the GPU and CPU paths.
    Bench(bench::BenchArgs),
    /// Write a scene of random curves of mixed kinds (for tests and benchmarks).
    RandomScene {
        /// Number of curves.
        #[arg(long, default_value_t = 10_000)]
        curves: usize,
        /// Seed of the generator.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Largest half-width of a curve, in units of the 100 × 100 field (> 0).
        #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
        spread: f64,
        /// Image width and height in pixels, 1 to 16384.
        #[arg(long, default_value_t = 512)]
        size: u32,
        /// Output JSON (`-`: standard output).
        #[arg(short, long)]
        output: PathBuf,
        /// Output format (only json), for names without the extension.
        #[arg(long)]
        format: Option<Format>,
    },
}

/// `render --expect`: the reference and the comparison's thresholds.
#[derive(clap::Args)]
struct Expect {
    /// Compare the rendered image with this reference PNG: exit 0 within the tolerance, 1 not
    /// (then OUTPUT-difference.png is written beside the output).
    #[arg(long, value_name = "REF.png")]
    expect: Option<PathBuf>,
    #[command(flatten)]
    tolerance: ToleranceArgs,
}

/// The golden rule's thresholds.
#[derive(clap::Args)]
struct ToleranceArgs {
    /// Largest channel difference of a matching pixel, out of 255 [default: 16].
    #[arg(long)]
    max_channel_diff: Option<u8>,
    /// Pixels allowed over it: a count (`40`) or a percentage of the reference's lit
    /// (non-background) pixels (`0.2%`) [default: 0.2%].
    #[arg(long, value_parser = MaxPixels::parse)]
    max_pixels: Option<MaxPixels>,
}

impl ToleranceArgs {
    fn tolerance(&self, background: Option<[u8; 4]>) -> Tolerance {
        let golden = Tolerance::default();
        Tolerance {
            max_channel_diff: self.max_channel_diff.unwrap_or(golden.max_channel_diff),
            max_pixels: self.max_pixels.unwrap_or(golden.max_pixels),
            background,
        }
    }
}

/// Compares, prints the one line on stdout and writes the difference image on failure; the exit
/// code: 0 within, 1 not.
fn report(
    actual: &image::RgbaImage,
    reference: &image::RgbaImage,
    names: (&Path, &Path),
    tolerance: &Tolerance,
    diff: Option<&Path>,
) -> Result<ExitCode, Error> {
    let c = compare::compare(actual, reference, tolerance)?;
    let mut line = format!(
        "{} vs {}: {}",
        names.0.display(),
        names.1.display(),
        c.summary(tolerance)
    );
    if let Some(path) = diff.filter(|_| !c.passed) {
        io::write_png(path, &c.difference)?;
        line = format!("{line}; difference image: {}", path.display());
    }
    println!("{line}");
    Ok(ExitCode::from(if c.passed { 0 } else { 1 }))
}

/// Runs the command's stages: with `--verbose`, each stage's wall time on stderr; on a terminal,
/// a spinner for any stage still running after a second (nothing in pipes and CI logs).
struct Stages {
    verbose: bool,
}

impl Stages {
    fn run<T>(&self, name: &str, f: impl FnOnce(&ProgressBar) -> T) -> T {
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

    fn scene(&self, path: Option<&Path>) -> Result<splinetess::ValidScene, Error> {
        let scene = self.run("parse", |_| load_scene(path))?;
        Ok(self.run("validate", |_| scene.validate())?)
    }

    fn gpu(&self) -> Result<Gpu, Error> {
        self.gpu_soon().wait()
    }

    /// Opens the GPU on a thread of its own, so that instance, adapter and device creation
    /// (about 80 ms on lavapipe) overlaps reading and validating the scene.
    fn gpu_soon(&self) -> PendingGpu {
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
struct PendingGpu(Option<std::thread::JoinHandle<OpenedGpu>>);

type OpenedGpu = (Result<Gpu, splinetess::Error>, Duration, bool);

impl PendingGpu {
    fn wait(mut self) -> Result<Gpu, Error> {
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

/// Mesa's drivers print `error: XDG_RUNTIME_DIR is invalid or not set` while probing when the
/// variable is unset (headless machines, CI): give the process a private runtime directory, 0700
/// and ours as a login session's is, before any GPU instance exists.
fn quiet_mesa() {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt};
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let Ok(me) = std::fs::metadata("/proc/self") else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("splinetess-runtime-{}", me.uid()));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    if let Ok(m) = std::fs::symlink_metadata(&dir) {
        if m.is_dir() && m.uid() == me.uid() && m.mode() & 0o777 == 0o700 {
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

fn load_scene(path: Option<&Path>) -> Result<Scene, Error> {
    let text = match path {
        Some(p) => std::fs::read_to_string(p).map_err(|source| Error::Read {
            path: p.display().to_string(),
            source,
        })?,
        None => DEMO_SCENE.to_string(),
    };
    Ok(Scene::from_json(&text)?)
}

fn open_gpu(verbose: bool) -> Result<Gpu, Error> {
    Stages { verbose }.gpu()
}

/// Writes the vertex file of `format` (`.npy`, else CSV) of `rows` rows to `dest` as stage
/// `stage`: the header, then whatever `parts` hands the writer.
fn write_vertex_file(
    stages: &Stages,
    stage: &str,
    dest: &Destination,
    format: Format,
    columns: &[Column],
    rows: usize,
    parts: impl FnOnce(&mut io::VertexWriter<'_>) -> Result<(), Error>,
) -> Result<(), Error> {
    stages.run(stage, |bar| {
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} {elapsed} {bytes}") {
            bar.set_style(style);
        }
        output::write(dest, |w| {
            let mut w = bar.wrap_write(w);
            let mut out = match format {
                Format::Npy => io::VertexWriter::npy(&mut w, columns, rows),
                _ => io::VertexWriter::csv(&mut w, columns),
            }
            .map_err(output::failed)?;
            parts(&mut out)?;
            out.finish().map_err(output::failed)
        })
    })
}

/// Renders `scene` with its title, legend and `labels` and streams the PNG to `dest` band by
/// band (the image is never held whole).
fn write_render(
    gpu: &Gpu,
    scene: &splinetess::ValidScene,
    labels: &[text::Label],
    dest: &Destination,
) -> Result<(), Error> {
    output::write(dest, |w| {
        io::write_png_rows(w, scene.width, scene.height, |png| {
            text::render_rows(gpu, scene, labels, &mut |rows| {
                png.write_all(rows).map_err(output::failed)
            })
        })
    })
}

/// Hands the heap's free pages back to the system. glibc keeps what a parsed scene's many small
/// allocations freed (64 MB of the 100 000-curve scene) until told: without this, the GPU
/// buffers allocated next come on top of it in the peak.
fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn malloc_trim(pad: usize) -> std::ffi::c_int;
        }
        // SAFETY: malloc_trim only releases memory the allocator holds free; it takes no
        // pointer and may be called at any time.
        unsafe {
            malloc_trim(0);
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode, Error> {
    match cli.command {
        Command::Render {
            scene,
            output,
            format,
            width,
            height,
            background,
            expect,
        } => {
            let dest = Destination::new(&output);
            Format::choose(&dest, format, &[Format::Png])?;
            let thresholds = expect.tolerance.max_channel_diff.is_some()
                || expect.tolerance.max_pixels.is_some();
            if expect.expect.is_none() && thresholds {
                return Err(Error::Usage(
                    "--max-channel-diff and --max-pixels need --expect REF.png".into(),
                ));
            }
            if expect.expect.is_some() && dest.is_stream() {
                return Err(Error::Usage(
                    "--expect needs a file output (-o out.png): the difference image is written \
                     beside it"
                        .into(),
                ));
            }
            // Read before rendering: a bad reference fails fast, without a GPU.
            let reference = expect
                .expect
                .as_deref()
                .map(compare::read_image)
                .transpose()?;
            let stages = Stages {
                verbose: cli.verbose,
            };
            let gpu = stages.gpu_soon();
            let mut spec = stages.run("parse", |_| load_scene(scene.as_deref()))?;
            spec.width = width.or(spec.width);
            spec.height = height.or(spec.height);
            if let Some(b) = background {
                spec.background = Some(splinetess::scene::ColorSpec::Hex(b));
            }
            let scene = stages.run("validate", |_| spec.validate())?;
            if let Some(r) = &reference {
                if r.dimensions() != (scene.width, scene.height) {
                    return Err(Error::ImageMismatch(format!(
                        "the scene renders {}×{} pixels, the reference {}×{}",
                        scene.width,
                        scene.height,
                        r.width(),
                        r.height()
                    )));
                }
            }
            let gpu = gpu.wait()?;
            let Some(reference) = reference else {
                stages.run("render+write", |_| write_render(&gpu, &scene, &[], &dest))?;
                if cli.verbose {
                    eprintln!("wrote {}", dest.name());
                }
                return Ok(ExitCode::SUCCESS);
            };
            // The comparison needs the whole image: render, write it (kept either way), compare.
            let image = stages.run("render", |_| text::render(&gpu, &scene, &[]))?;
            stages.run("write", |_| io::write_png(&output, &image))?;
            let background = compare::background_pixel(scene.background);
            let tolerance = expect.tolerance.tolerance(Some(background));
            let names = (
                output.as_path(),
                expect.expect.as_deref().unwrap_or(&output),
            );
            let diff = compare::difference_path(&output);
            return report(&image, &reference, names, &tolerance, Some(&diff));
        }
        Command::Compare {
            actual,
            reference,
            diff,
            tolerance,
        } => {
            let a = compare::read_image(&actual)?;
            let r = compare::read_image(&reference)?;
            let names = (actual.as_path(), reference.as_path());
            return report(&a, &r, names, &tolerance.tolerance(None), diff.as_deref());
        }
        Command::Tessellate {
            scene,
            output,
            format,
            columns,
            backend,
        } => {
            let dest = Destination::new(&output);
            let format = Format::choose(&dest, format, &[Format::Csv, Format::Npy])?;
            let columns = match columns {
                Some(list) => Column::parse_list(&list)?,
                None => Column::ALL.to_vec(),
            };
            let stages = Stages {
                verbose: cli.verbose,
            };
            let gpu = (backend == Backend::Gpu).then(|| stages.gpu_soon());
            let scene = stages.scene(Some(&scene))?;
            let options = Options {
                extras: columns.iter().any(|c| c.is_extra()),
            };
            let rows = match backend {
                Backend::Cpu => {
                    let prepared =
                        stages.run("plan", |_| cpu::try_prepare(&scene.curves, options))?;
                    let rows = prepared.vertex_count();
                    // Chunks of curves tessellated and encoded on every thread, written here in
                    // order as they come: the tessellation is never held whole.
                    let stage = "tessellate+write";
                    write_vertex_file(&stages, stage, &dest, format, &columns, rows, |out| {
                        let encoder = out.encoder().clone();
                        // Written chunks' buffers go back to the threads: no fresh pages each.
                        let spare = std::sync::Mutex::new(Vec::<Vec<u8>>::new());
                        let spare = || {
                            spare
                                .lock()
                                .unwrap_or_else(std::sync::PoisonError::into_inner)
                        };
                        prepared.stream(
                            |part| {
                                let mut bytes = spare().pop().unwrap_or_default();
                                let rows = part.rows();
                                encoder
                                    .encode(rows, part.first_curve as u32, &mut bytes)
                                    .map_err(output::failed)?;
                                Ok((bytes, rows.len(), part.curves_ended))
                            },
                            |(mut bytes, rows, curves)| {
                                out.write_encoded(&bytes, rows, curves)
                                    .map_err(output::failed)?;
                                bytes.clear();
                                spare().push(bytes);
                                Ok(())
                            },
                        )
                    })?;
                    // The process ends next: freeing the curves and plans one allocation at a
                    // time would cost 20 – 30 ms of the 100 000-curve scene for nothing.
                    std::mem::forget(prepared);
                    std::mem::forget(scene);
                    rows
                }
                Backend::Gpu => {
                    let gpu = gpu.map_or_else(|| stages.gpu(), PendingGpu::wait)?;
                    // Gpu::tessellate_with's steps, timed one by one; the file is written from
                    // the batches' buffers where they lie, with no copy of the vertices.
                    let mut batches =
                        stages.run("pack+upload", |_| gpu.prepare(&scene.curves, options))?;
                    // The batches hold all the file needs: the curves' memory goes back first.
                    drop(scene);
                    return_freed_memory();
                    stages.run("compute", |_| {
                        gpu.submit_checked(|enc| {
                            for b in &batches {
                                gpu.tessellator.encode(enc, b);
                            }
                        })
                    })?;
                    let rows = gpu.vertex_total(&mut batches)?;
                    let stage = "readback+write";
                    write_vertex_file(&stages, stage, &dest, format, &columns, rows, |out| {
                        gpu.read_back_with(batches, |part| out.write(part).map_err(output::failed))
                    })?;
                    rows
                }
            };
            if cli.verbose {
                eprintln!("wrote {rows} vertices to {}", dest.name());
            }
        }
        Command::PlotBasis {
            kind,
            output,
            format,
            tension,
            bias,
            continuity,
            points,
        } => {
            let dest = Destination::new(&output);
            Format::choose(&dest, format, &[Format::Png])?;
            let tcb = basis_options(kind, tension, bias, continuity, points)?;
            let points = points.unwrap_or(4);
            let figure = splinetess::plot::basis_figure(kind, tcb, points, 640, 400);
            let scene = figure.scene.validate()?;
            write_render(&open_gpu(cli.verbose)?, &scene, &figure.labels, &dest)?;
        }
        Command::Animate {
            scene,
            output,
            format,
            fps,
            frames_dir,
            duration,
        } => {
            let dest = Destination::new(&output);
            let container = match Format::choose(&dest, format, &[Format::Gif, Format::Png])? {
                Format::Gif => splinetess::anim::Container::Gif,
                _ => splinetess::anim::Container::Apng,
            };
            let stages = Stages {
                verbose: cli.verbose,
            };
            let gpu = stages.gpu_soon();
            let scene = stages.scene(Some(&scene))?;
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
            if cli.verbose {
                eprintln!("wrote {frames} frames to {}", request.output.name());
            }
        }
        Command::Kinds => print!("{}", kinds_table()),
        Command::Schema => print!("{}", splinetess::scene::json_schema()),
        Command::Check { scenes } => return check(&scenes),
        Command::Bench(args) => {
            args.config()?;
            let gpu = open_gpu(cli.verbose)?;
            let all = bench::run(&gpu, &args)?;
            if let Some(path) = &args.plot {
                let figure = splinetess::plot::throughput_figure(&all, 720, 440);
                let scene = figure.scene.validate()?;
                io::write_png(path, &text::render(&gpu, &scene, &figure.labels)?)?;
            }
        }
        Command::RandomScene {
            curves,
            seed,
            spread,
            size,
            output,
            format,
        } => {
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
            let scene = splinetess::scene::random_scene(curves, seed, spread, size);
            output::write(&dest, |w| {
                serde_json::to_writer(&mut *w, &scene)
                    .map_err(|e| output::failed(std::io::Error::other(e)))
            })?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `splinetess check`: each file's problems on stdout, a count on stderr, exit 2 if any.
fn check(scenes: &[PathBuf]) -> Result<ExitCode, Error> {
    let (mut problems, mut files) = (0, 0);
    let mut out = std::io::stdout().lock();
    for path in scenes {
        let found: Vec<String> = match std::fs::read_to_string(path) {
            Ok(text) => splinetess::check::check(&text)
                .iter()
                .map(ToString::to_string)
                .collect(),
            Err(e) => vec![format!("cannot read: {e}")],
        };
        for p in &found {
            use std::io::Write;
            writeln!(out, "{}: {p}", path.display()).map_err(|source| Error::Write {
                path: "standard output".into(),
                source,
            })?;
        }
        problems += found.len();
        files += usize::from(!found.is_empty());
    }
    if problems == 0 {
        return Ok(ExitCode::SUCCESS);
    }
    let s = |n: usize| if n == 1 { "" } else { "s" };
    eprintln!(
        "splinetess: error: {problems} problem{} in {files} of {} file{}",
        s(problems),
        scenes.len(),
        s(scenes.len())
    );
    Ok(ExitCode::from(2))
}

/// Checks `plot-basis`'s options against the kind: each applies to some kinds only, and an
/// option that would be ignored is an error rather than silence.
fn basis_options(
    kind: KindName,
    tension: Option<f64>,
    bias: Option<f64>,
    continuity: Option<f64>,
    points: Option<usize>,
) -> Result<Tcb, Error> {
    use KindName::*;
    let cardinal = matches!(kind, Cardinal | KochanekBartels);
    for (name, value, applies, kinds) in [
        (
            "tension",
            tension,
            cardinal,
            "cardinal and kochanek-bartels",
        ),
        ("bias", bias, cardinal, "cardinal and kochanek-bartels"),
        (
            "continuity",
            continuity,
            kind == KochanekBartels,
            "kochanek-bartels",
        ),
    ] {
        match value {
            Some(_) if !applies => {
                return Err(Error::Usage(format!(
                    "--{name} does not apply to {kind} (only to {kinds})"
                )))
            }
            Some(v) if !v.is_finite() => {
                return Err(Error::Usage(format!(
                    "--{name} must be a finite number, got {v}"
                )))
            }
            _ => {}
        }
    }
    let max = splinetess::scene::MAX_LAGRANGE_POINTS;
    match points {
        Some(_) if !matches!(kind, Lagrange | Natural) => Err(Error::Usage(format!(
            "--points does not apply to {kind} (only to lagrange and natural, whose cardinal \
             functions depend on the number of nodes)"
        ))),
        Some(n) if !(2..=max).contains(&n) => Err(Error::Usage(format!(
            "--points must be in 2..={max}, got {n}"
        ))),
        _ => Ok(Tcb {
            tension: tension.unwrap_or(0.0),
            bias: bias.unwrap_or(0.0),
            continuity: continuity.unwrap_or(0.0),
        }),
    }
}

/// The point-count rule of a kind with an end condition, in the scene validator's terms.
fn point_rule(kind: KindName, ends: Ends) -> String {
    let need = kind.min_points(ends);
    let closed = ends == Ends::Closed;
    match kind {
        KindName::Bezier if closed => format!("3k, at least {need}"),
        KindName::Bezier => format!("3k+1, at least {need}"),
        KindName::Quadratic if closed => format!("2k, at least {need}"),
        KindName::Quadratic => format!("2k+1, at least {need}"),
        KindName::QuadraticDerivatives => format!("3k, at least {need}"),
        KindName::Lagrange => format!("{need} to {}", splinetess::scene::MAX_LAGRANGE_POINTS),
        _ => format!("at least {need}"),
    }
}

/// `splinetess kinds`: one line per kind and end condition (the kind's default first).
fn kinds_table() -> String {
    let mut out = format!("{:<22} {:<8} {}\n", "kind", "ends", "points");
    for kind in KindName::ALL {
        for (i, &ends) in kind.ends().iter().enumerate() {
            let name = if i == 0 { kind.as_str() } else { "" };
            let default = if i == 0 { " (default)" } else { "" };
            out.push_str(&format!(
                "{name:<22} {:<8} {}{default}\n",
                ends.as_str(),
                point_rule(kind, ends)
            ));
        }
    }
    out
}

/// What to do without a GPU adapter, for the command that needed one.
fn no_adapter_hint(command: &Command) -> &'static str {
    match command {
        Command::Tessellate { .. } => "; or tessellate without a GPU: `--backend cpu`",
        Command::Bench(_) => "; bench measures the GPU path and needs one",
        _ => "; rendering needs one (there is no CPU renderer)",
    }
}

/// Clap's error as the one line every error is: the message and clap's tips (a similar
/// argument, how to pass a value that starts with `-`), without the usage block.
fn argument_error(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .take_while(|l| !l.starts_with("Usage:"));
    let first = lines.next().unwrap_or("bad arguments");
    let mut msg = first.strip_prefix("error: ").unwrap_or(first).to_string();
    let (mut listed, mut tips) = (Vec::new(), Vec::new());
    for l in lines {
        match l.strip_prefix("tip: ") {
            Some(tip) => tips.push(tip),
            None => listed.push(l),
        }
    }
    if !listed.is_empty() {
        msg = format!("{msg} {}", listed.join(", "));
    }
    for tip in tips {
        msg = format!("{msg}; {tip}");
    }
    msg + " (see --help)"
}

fn main() -> ExitCode {
    // Before any thread exists: the environment is only safe to change then.
    quiet_mesa();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e)
            if !e.use_stderr()
                || e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand =>
        {
            // --help, --version, and a bare command: clap's own text.
            e.exit()
        }
        Err(e) => {
            eprintln!("splinetess: error: {}", argument_error(&e));
            return ExitCode::from(2);
        }
    };
    let hint = no_adapter_hint(&cli.command);
    match output::remove_temporaries_on_signals().and_then(|()| run(cli)) {
        Ok(code) => code,
        Err(e @ Error::NoAdapter { .. }) => {
            eprintln!("splinetess: error: {e}{hint}");
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("splinetess: error: {e}");
            // 2: the input is wrong (like clap's usage errors); 3: the machine failed.
            ExitCode::from(if e.is_input() { 2 } else { 3 })
        }
    }
}
