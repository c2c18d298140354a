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
    /// Nodes of the Lagrange and natural cardinal functions, 2 to 24 (default 4); for nurbs
    /// the number of blending functions of the default clamped uniform knots (default 7).
    #[arg(long)]
    pub points: Option<usize>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 400)]
    pub height: u32,
    /// Nurbs: the degree, 1 to 3 (default 3).
    #[arg(long)]
    pub degree: Option<u32>,
    /// Nurbs: the knot vector, comma-separated (scipy's convention: one blending function
    /// per knot beyond degree + 1).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub knots: Option<Vec<f64>>,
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
        degree,
        knots,
    } = args;
    let dest = Destination::new(&output);
    Format::choose(&dest, format, &[Format::Png])?;
    if width < 240 || height < 180 {
        return Err(Error::Usage(format!(
            "--width {width} --height {height}: the plot's axes need at least 240×180 pixels"
        )));
    }
    if kind == KindName::Nurbs {
        let nurbs = nurbs_options(tension.or(bias).or(continuity), points, degree, knots)?;
        let figure = splinetess::plot::nurbs_basis_figure(&nurbs, width, height);
        let scene = figure.scene.validate()?;
        write_render(&open_gpu(verbose)?, &scene, &figure.labels, &dest)?;
        return Ok(ExitCode::SUCCESS);
    }
    if degree.is_some() || knots.is_some() {
        let name = if degree.is_some() { "degree" } else { "knots" };
        return Err(Error::Usage(format!(
            "--{name} does not apply to {kind} (only to nurbs)"
        )));
    }
    let tcb = basis_options(kind, tension, bias, continuity, points)?;
    let points = points.unwrap_or(4);
    let figure = splinetess::plot::basis_figure(kind, tcb, points, width, height);
    let scene = figure.scene.validate()?;
    write_render(&open_gpu(verbose)?, &scene, &figure.labels, &dest)?;
    Ok(ExitCode::SUCCESS)
}

/// The knots of `plot-basis nurbs`, checked as a scene's `knots` are (the same messages).
fn nurbs_options(
    tcb: Option<f64>,
    points: Option<usize>,
    degree: Option<u32>,
    knots: Option<Vec<f64>>,
) -> Result<splinetess::nurbs::Nurbs, Error> {
    if tcb.is_some() {
        return Err(Error::Usage(
            "--tension, --bias and --continuity do not apply to nurbs".into(),
        ));
    }
    if points.is_some() && knots.is_some() {
        return Err(Error::Usage(
            "--points and --knots conflict: the knots give the number of functions".into(),
        ));
    }
    let k = degree.unwrap_or(3) as usize;
    let n = match (&knots, points) {
        (Some(t), _) if (1..=3).contains(&k) && t.len() < 2 * k + 2 => {
            return Err(Error::Usage(format!(
                "--knots: degree {k} needs at least {} knots (degree + 1 blending functions), \
                 got {}",
                2 * k + 2,
                t.len()
            )))
        }
        (Some(t), _) => t.len().saturating_sub(k + 1),
        (None, Some(n)) if !(2..=64).contains(&n) => {
            return Err(Error::Usage(format!("--points must be in 2..=64, got {n}")))
        }
        (None, p) => p.unwrap_or(7),
    };
    let mut spec = splinetess::scene::CurveSpec::new(KindName::Nurbs, vec![[0.0, 0.0]; n]);
    spec.degree = degree;
    spec.knots = knots;
    let curve = spec.validate(0)?;
    curve
        .nurbs
        .ok_or_else(|| Error::Usage("nurbs curve without knots".into()))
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
