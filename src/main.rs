//! The `splinetess` command-line tool.

use clap::{Parser, Subcommand, ValueEnum};
use splinetess::kind::{KindName, Tcb};
use splinetess::output::{self, Destination, Format};
use splinetess::{batch::Options, bench, cpu, io, Error, Gpu, Scene, Tessellation};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The scene rendered when `render` is given none: every kind side by side.
const DEMO_SCENE: &str = include_str!("../golden/demo.json");

#[derive(Parser)]
#[command(
    name = "splinetess",
    version,
    about = "Tessellate and render spline trajectories on the GPU"
)]
struct Cli {
    /// Print the adapter and timings on stderr.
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
        /// Tension (cardinal, kochanek-bartels).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        tension: f64,
        /// Bias (cardinal, kochanek-bartels).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        bias: f64,
        /// Continuity (kochanek-bartels).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        continuity: f64,
        /// Nodes of the Lagrange and natural cardinal functions.
        #[arg(long, default_value_t = 4)]
        points: usize,
    },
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
        /// Largest half-width of a curve, in units of the 100 × 100 field.
        #[arg(long, default_value_t = 4.0)]
        spread: f64,
        /// Image width and height in pixels.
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
    let gpu = Gpu::new()?;
    if verbose {
        eprintln!("adapter: {}", gpu.describe());
    }
    Ok(gpu)
}

/// Renders `scene` and streams the PNG to `dest` band by band (the image is never held whole).
fn write_render(
    gpu: &Gpu,
    scene: &splinetess::ValidScene,
    dest: &Destination,
) -> Result<(), Error> {
    output::write(dest, |w| {
        io::write_png_rows(w, scene.width, scene.height, |png| {
            gpu.render_rows(scene, &mut |rows| {
                png.write_all(rows).map_err(output::failed)
            })
        })
    })
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Render {
            scene,
            output,
            format,
        } => {
            let dest = Destination::new(&output);
            Format::choose(&dest, format, &[Format::Png])?;
            let scene = load_scene(scene.as_deref())?.validate()?;
            let gpu = open_gpu(cli.verbose)?;
            write_render(&gpu, &scene, &dest)?;
            if cli.verbose {
                eprintln!("wrote {}", dest.name());
            }
        }
        Command::Tessellate {
            scene,
            output,
            format,
            backend,
        } => {
            let dest = Destination::new(&output);
            let _format = Format::choose(&dest, format, &[Format::Csv, Format::Npy])?;
            let scene = load_scene(Some(&scene))?.validate()?;
            let options = Options { extras: true };
            let t: Tessellation = match backend {
                Backend::Cpu => cpu::try_tessellate_with(&scene.curves, options)?,
                Backend::Gpu => open_gpu(cli.verbose)?.tessellate_with(&scene.curves, options)?,
            };
            output::write(&dest, |w| io::write_csv(w, &t).map_err(output::failed))?;
            if cli.verbose {
                eprintln!("wrote {} vertices to {}", t.vertices.len(), dest.name());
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
            let tcb = Tcb {
                tension,
                bias,
                continuity,
            };
            let scene = splinetess::plot::basis_scene(kind, tcb, points.clamp(2, 24), 640, 400);
            write_render(&open_gpu(cli.verbose)?, &scene.validate()?, &dest)?;
        }
        Command::Bench(args) => {
            args.config()?;
            let gpu = open_gpu(cli.verbose)?;
            let all = bench::run(&gpu, &args)?;
            if let Some(path) = &args.plot {
                let scene = splinetess::plot::throughput_scene(&all, 720, 440);
                io::write_png(path, &gpu.render(&scene.validate()?)?)?;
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
            let scene = splinetess::scene::random_scene(curves, seed, spread, size);
            output::write(&dest, |w| {
                serde_json::to_writer(&mut *w, &scene)
                    .map_err(|e| output::failed(std::io::Error::other(e)))
            })?;
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match output::remove_temporaries_on_signals().and_then(|()| run(cli)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("splinetess: error: {e}");
            // 2: the input is wrong (like clap's usage errors); 3: the machine failed.
            ExitCode::from(if e.is_input() { 2 } else { 3 })
        }
    }
}
