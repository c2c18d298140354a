//! `splinetess bench`: batched tessellation throughput, optionally plotted.

use super::stages::open_gpu;
use splinetess::bench::{self, BenchArgs};
use splinetess::{io, legend, Error};
use std::process::ExitCode;

/// Runs the subcommand.
pub fn run(args: BenchArgs, verbose: bool) -> Result<ExitCode, Error> {
    args.config()?;
    let gpu = open_gpu(verbose)?;
    let all = bench::run(&gpu, &args)?;
    if let Some(path) = &args.plot {
        let figure = splinetess::plot::throughput_figure(&all, 720, 440);
        let scene = figure.scene.validate()?;
        io::write_png(path, &legend::render(&gpu, &scene, &figure.labels)?)?;
    }
    Ok(ExitCode::SUCCESS)
}
