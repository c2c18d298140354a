//! `splinetess tessellate`: a scene's vertices to CSV or `.npy`, on the GPU or the CPU.

use super::import::ImportArgs;
use super::stages::{PendingGpu, Stages};
use clap::ValueEnum;
use indicatif::ProgressStyle;
use splinetess::display::one_line;
use splinetess::io::{self, Column};
use splinetess::output::{self, Destination, Format};
use splinetess::vertex::Options;
use splinetess::{cpu, Error};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// The compute shader (Vulkan, else GL).
    Gpu,
    /// The f64 reference evaluator.
    Cpu,
}

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// Scene JSON file.
    pub scene: PathBuf,
    #[command(flatten)]
    pub import: ImportArgs,
    /// Output file, `.csv` or `.npy` (`-`: standard output).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output format, csv or npy (default: from the extension; csv on standard output).
    #[arg(long)]
    pub format: Option<Format>,
    /// Columns to write, comma-separated, in this order (default: all 13).
    #[arg(long)]
    pub columns: Option<String>,
    /// Which path evaluates the curves.
    #[arg(long, value_enum, default_value_t = Backend::Gpu)]
    pub backend: Backend,
}

/// Runs the subcommand.
pub fn run(args: Args, verbose: bool) -> Result<ExitCode, Error> {
    let Args {
        scene,
        import,
        output,
        format,
        columns,
        backend,
    } = args;
    let dest = Destination::new(&output);
    let format = Format::choose(&dest, format, &[Format::Csv, Format::Npy])?;
    let columns = match columns {
        Some(list) => Column::parse_list(&list)?,
        None => Column::ALL.to_vec(),
    };
    let stages = Stages { verbose };
    let gpu = (backend == Backend::Gpu).then(|| stages.gpu_soon());
    let scene = stages.scene(Some(&scene), &import)?;
    let options = Options {
        extras: columns.iter().any(|c| c.is_extra()),
    };
    let rows = match backend {
        Backend::Cpu => {
            let prepared = stages.run("plan", |_| cpu::try_prepare(&scene.curves, options))?;
            let rows = prepared.vertex_count();
            // Chunks of curves tessellated and encoded on every thread, written in order as
            // they come: the tessellation is never held whole.
            let stage = "tessellate+write";
            write_vertex_file(&stages, stage, &dest, format, &columns, rows, |out| {
                out.write_prepared(&prepared).map_err(output::failed)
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
            let mut batches = stages.run("pack+upload", |_| gpu.prepare(&scene.curves, options))?;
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
    if verbose {
        eprintln!("wrote {rows} vertices to {}", one_line(&dest.name()));
    }
    Ok(ExitCode::SUCCESS)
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
