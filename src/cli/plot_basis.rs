//! `splinetess plot-basis`: a kind's blending functions drawn over `u ∈ [0, 1]`.

use super::stages::{open_gpu, write_render};
use splinetess::kind::{KindName, Tcb};
use splinetess::output::{Destination, Format};
use splinetess::Error;
use std::path::PathBuf;
use std::process::ExitCode;

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// The kind.
    pub kind: KindName,
    /// Output PNG (`-`: standard output).
    #[arg(short, long, default_value = "basis.png")]
    pub output: PathBuf,
    /// Output format (only png), for names without the extension.
    #[arg(long)]
    pub format: Option<Format>,
    /// Tension (cardinal, kochanek-bartels; default 0).
    #[arg(long, allow_negative_numbers = true)]
    pub tension: Option<f64>,
    /// Bias (cardinal, kochanek-bartels; default 0).
    #[arg(long, allow_negative_numbers = true)]
    pub bias: Option<f64>,
    /// Continuity (kochanek-bartels; default 0).
    #[arg(long, allow_negative_numbers = true)]
    pub continuity: Option<f64>,
    /// Nodes of the Lagrange and natural cardinal functions, 2 to 24 (default 4).
    #[arg(long)]
    pub points: Option<usize>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 400)]
    pub height: u32,
}

/// Runs the subcommand.
pub fn run(args: Args, verbose: bool) -> Result<ExitCode, Error> {
    let Args {
        kind,
        output,
        format,
        tension,
        bias,
        continuity,
        points,
        width,
        height,
    } = args;
    let dest = Destination::new(&output);
    Format::choose(&dest, format, &[Format::Png])?;
    let tcb = basis_options(kind, tension, bias, continuity, points)?;
    let points = points.unwrap_or(4);
    if width < 240 || height < 180 {
        return Err(Error::Usage(format!(
            "--width {width} --height {height}: the plot's axes need at least 240×180 pixels"
        )));
    }
    let figure = splinetess::plot::basis_figure(kind, tcb, points, width, height);
    let scene = figure.scene.validate()?;
    write_render(&open_gpu(verbose)?, &scene, &figure.labels, &dest)?;
    Ok(ExitCode::SUCCESS)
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
