//! `splinetess bench`: batched tessellation throughput, optionally plotted; the measurements
//! themselves are in [`harness`].

pub mod harness;

use super::stages::open_gpu;
use clap::Args;
use harness::{bench_frames, measure_all, BenchConfig, Measurement};
use splinetess::gpu::Gpu;
use splinetess::kind::KindName;
use splinetess::plot::Throughput;
use splinetess::random::Workload;
use splinetess::{io, legend, Error};
use std::process::ExitCode;

/// Runs the subcommand.
pub fn run(args: BenchArgs, verbose: bool) -> Result<ExitCode, Error> {
    args.config()?;
    let gpu = open_gpu(verbose)?;
    let all = measure(&gpu, &args)?;
    if let Some(path) = &args.plot {
        let points: Vec<Throughput> = all
            .iter()
            .map(|m| Throughput {
                path: &m.path,
                curves: m.curves,
                mverts_per_s: m.mverts_per_s,
            })
            .collect();
        let kind = all.first().map_or("", |m| m.kind.as_str());
        let figure = splinetess::plot::throughput_figure(kind, &points, 720, 440);
        let scene = figure.scene.validate()?;
        io::write_png(path, &legend::render(&gpu, &scene, &figure.labels)?)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `splinetess bench`'s options.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Curves in the batch (not with --sweep, which runs 10², 10³ … 10⁶).
    #[arg(long, conflicts_with = "sweep")]
    pub curves: Option<usize>,
    /// Control points per curve (must fit the kind: 3k+1 for Bézier, 2k+1 for quadratic, 3k for
    /// quadratic-derivatives, 2 to 24 for Lagrange).
    #[arg(long, default_value_t = 8)]
    pub points: usize,
    /// Samples per segment.
    #[arg(long, default_value_t = 16)]
    pub samples: u32,
    /// Curve kind.
    #[arg(long, default_value = "catmull-rom")]
    pub kind: KindName,
    /// 2 or 3 dimensions.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub dims: u8,
    /// Measured GPU runs (median reported).
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    /// Measured CPU runs per thread count.
    #[arg(long, default_value_t = 3)]
    pub cpu_runs: usize,
    /// Skip the CPU paths.
    #[arg(long)]
    pub no_cpu: bool,
    /// Also compute derivatives and arc length (48 bytes per vertex).
    #[arg(long)]
    pub derivatives: bool,
    /// One JSON object per line instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Run N = 10², 10³ … 10⁶ and print a table of throughput against N.
    #[arg(long)]
    pub sweep: bool,
    /// With --sweep: draw throughput against N into this PNG.
    #[arg(long, requires = "sweep")]
    pub plot: Option<std::path::PathBuf>,
    /// Animate instead: move every curve each frame (default 10 000 curves) and report the host
    /// time per frame and the frame time at 1920 × 1080 (line strips, strokes, strokes + MSAA 4).
    #[arg(long, conflicts_with_all = ["sweep", "derivatives"])]
    pub frames: bool,
    /// Knot spacing of catmull-rom, cardinal and kochanek-bartels curves (0.5 centripetal, 1
    /// chordal); the same points with uniform knots are measured in the same run beside them
    /// (rows ending in `-uniform`).
    #[arg(long, conflicts_with = "frames")]
    pub alpha: Option<f64>,
}

impl BenchArgs {
    /// The configuration these options ask for, or why they cannot be honoured.
    pub fn config(&self) -> Result<BenchConfig, Error> {
        let usage = |m: String| Err(Error::Usage(m));
        if self.curves == Some(0) {
            return usage("bench: --curves must be at least 1".into());
        }
        if self.runs == 0 || self.cpu_runs == 0 {
            return usage("bench: --runs and --cpu-runs must be at least 1".into());
        }
        if self.samples == 0 || self.samples > splinetess::scene::MAX_SAMPLES {
            return usage(format!(
                "bench: --samples must be 1 to {}",
                splinetess::scene::MAX_SAMPLES
            ));
        }
        let n = self.points;
        let fits = match self.kind {
            KindName::Bezier => n >= 4 && (n - 1).is_multiple_of(3),
            KindName::Quadratic => n >= 3 && (n - 1).is_multiple_of(2),
            KindName::QuadraticDerivatives => n >= 3 && n.is_multiple_of(3),
            KindName::Lagrange => (2..=splinetess::scene::MAX_LAGRANGE_POINTS).contains(&n),
            KindName::Nurbs => n >= 4,
            k => n >= k.min_points(k.ends()[0]),
        };
        if !fits {
            let rule = match self.kind {
                KindName::Bezier => "3k+1 points (4, 7, 10, …)".to_string(),
                KindName::Quadratic => "2k+1 points (3, 5, 7, …)".to_string(),
                KindName::QuadraticDerivatives => "3k points (3, 6, 9, …)".to_string(),
                KindName::Lagrange => {
                    format!("2 to {} points", splinetess::scene::MAX_LAGRANGE_POINTS)
                }
                KindName::Nurbs => "at least 4 points (a cubic)".to_string(),
                k => format!("at least {} points", k.min_points(k.ends()[0])),
            };
            return usage(format!(
                "bench: --kind {} needs {rule}, not --points {n}",
                self.kind
            ));
        }
        let cardinal = matches!(
            self.kind,
            KindName::CatmullRom | KindName::Cardinal | KindName::KochanekBartels
        );
        let alpha = match self.alpha {
            Some(_) if !cardinal => {
                return usage(format!(
                    "bench: --alpha applies to catmull-rom, cardinal and kochanek-bartels, not --kind {}",
                    self.kind
                ))
            }
            Some(a) if !(0.0..=1.0).contains(&a) => {
                return usage(format!("bench: --alpha must be in [0, 1], not {a}"))
            }
            a => a.unwrap_or(0.0),
        };
        let curves = self.curves.unwrap_or(Workload::default().curves);
        // Checked before any curve exists: at most (points − 1) segments of samples + 1
        // vertices each, against the output budget both backends keep.
        let per_vertex: u128 = if self.derivatives { 48 } else { 16 };
        let vertices = curves as u128 * (n.max(2) - 1) as u128 * (u128::from(self.samples) + 1);
        let budget = splinetess::lower::MAX_OUTPUT_BYTES;
        if vertices * per_vertex > u128::from(budget) {
            return usage(format!(
                "bench: {curves} curves of {n} points at {} samples per segment make up to \
                 {vertices} vertices ({} bytes), above the output budget of {budget} bytes: \
                 fewer --curves, --points or --samples",
                self.samples,
                vertices * per_vertex
            ));
        }
        Ok(BenchConfig {
            workload: Workload {
                alpha,
                curves,
                points: n,
                samples: self.samples,
                kind: self.kind,
                dims: self.dims,
                ..Default::default()
            },
            runs: self.runs,
            extras: self.derivatives,
            ..Default::default()
        })
    }
}

/// Runs `bench` as the command line asks: prints the table (or JSON lines) and returns every
/// row (for `--plot`).
fn measure(gpu: &Gpu, args: &BenchArgs) -> Result<Vec<Measurement>, Error> {
    let mut cfg = args.config()?;
    if args.frames {
        cfg.workload.curves = args.curves.unwrap_or(10_000);
        let rows = bench_frames(gpu, &cfg)?;
        if !args.json {
            print_header()?;
        }
        for m in &rows {
            print_row(m, args.json)?;
        }
        return Ok(rows);
    }
    let sizes: Vec<usize> = if args.sweep {
        (2..=6).map(|e| 10usize.pow(e)).collect()
    } else {
        vec![cfg.workload.curves]
    };
    if !args.json {
        print_header()?;
    }
    let mut all = Vec::new();
    for n in sizes {
        let mut cfg = cfg.clone();
        cfg.workload.curves = n;
        let rows = measure_all(gpu, &cfg, args.cpu_runs, args.no_cpu)?;
        for m in &rows {
            print_row(m, args.json)?;
        }
        all.extend(rows);
    }
    Ok(all)
}

fn print_header() -> Result<(), Error> {
    splinetess::output::print(&format!(
        "{}\n",
        format_args!(
            "{:>19} {:>8} {:>9} {:>9} {:>9} {:>6} {:>6} {:>8} {:>7} {:>8}  timer/device",
            "path",
            "curves",
            "vertices",
            "ms",
            "Mverts/s",
            "GB/s",
            "floor",
            "pack ms",
            "upload",
            "readback",
        )
    ))
}

/// One row of the table, or one JSON line.
fn print_row(m: &Measurement, json: bool) -> Result<(), Error> {
    if json {
        let line = serde_json::to_string(m).unwrap_or_default();
        return splinetess::output::print(&format!("{line}\n"));
    }
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.2}"));
    splinetess::output::print(&format!(
        "{:>19} {:>8} {:>9} {:>9.3} {:>9.1} {:>6.2} {:>6} {:>8} {:>7} {:>8}  {} {}\n",
        m.path,
        m.curves,
        m.vertices,
        m.ms,
        m.mverts_per_s,
        m.gbytes_per_s,
        opt(m.floor_fraction),
        opt(m.pack_ms),
        opt(m.upload_ms),
        opt(m.readback_ms),
        m.timer,
        m.device
    ))
}
