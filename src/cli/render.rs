//! `splinetess render`: a scene to a PNG (optionally checked against a reference), an SVG or a
//! PDF.

use super::compare::{failed_case, report, ToleranceArgs};
use super::import::ImportArgs;
use super::junit;
use super::stages::{load_scene, write_render, Stages};
use splinetess::compare;
use splinetess::display::one_line;
use splinetess::output::{self, Destination, Format};
use splinetess::{io, legend, vector, Error};
use std::path::PathBuf;
use std::process::ExitCode;

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// Scene JSON file; omitted: the demo scene.
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub import: ImportArgs,
    /// Output PNG, SVG or PDF, by its extension (`-`: standard output, PNG).
    #[arg(short, long, default_value = "splinetess.png")]
    pub output: PathBuf,
    /// Output format (png, svg, pdf), for names without the extension.
    #[arg(long)]
    pub format: Option<Format>,
    #[command(flatten)]
    pub canvas: Canvas,
    #[command(flatten)]
    pub expect: Expect,
}

/// The image's size and background instead of the scene's (`render`, `animate`).
#[derive(clap::Args, Default)]
pub struct Canvas {
    /// Image width in pixels, instead of the scene's.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels, instead of the scene's.
    #[arg(long)]
    pub height: Option<u32>,
    /// Background colour (`#rrggbb` or `#rrggbbaa`), instead of the scene's.
    #[arg(long)]
    pub background: Option<String>,
}

impl Canvas {
    /// Puts the flags given into `spec`.
    pub fn apply(self, spec: &mut splinetess::Scene) {
        spec.width = self.width.or(spec.width);
        spec.height = self.height.or(spec.height);
        if let Some(b) = self.background {
            spec.background = Some(splinetess::scene::ColorSpec::Hex(b));
        }
    }
}

/// `render --expect`: the reference and the comparison's thresholds.
#[derive(clap::Args)]
pub struct Expect {
    /// Compare the rendered image with this reference PNG: exit 0 within the tolerance, 1 not
    /// (then OUTPUT-difference.png is written beside the output).
    #[arg(long, value_name = "REF.png")]
    pub expect: Option<PathBuf>,
    #[command(flatten)]
    pub tolerance: ToleranceArgs,
    /// Write a JUnit XML report of the comparison here (one test case; needs --expect).
    #[arg(long, value_name = "FILE.xml")]
    pub junit: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args, verbose: bool) -> Result<ExitCode, Error> {
    let Args {
        scene,
        import,
        output,
        format,
        canvas,
        expect,
    } = args;
    let dest = Destination::new(&output);
    let format = Format::choose(&dest, format, &[Format::Png, Format::Svg, Format::Pdf])?;
    let vector = matches!(format, Format::Svg | Format::Pdf);
    if vector && expect.expect.is_some() {
        return Err(Error::Usage(format!(
            "--expect compares PNG renders, not {} output",
            format.name()
        )));
    }
    let thresholds =
        expect.tolerance.max_channel_diff.is_some() || expect.tolerance.max_pixels.is_some();
    let start = std::time::Instant::now();
    if expect.expect.is_none() && expect.junit.is_some() {
        return Err(Error::Usage("--junit needs --expect REF.png".into()));
    }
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
    if let Some(input) = scene.as_deref().filter(|i| output::same_file(&output, i)) {
        return Err(Error::Usage(format!(
            "-o {} is the input {}: the render would replace it",
            output.display(),
            input.display()
        )));
    }
    if let Some(r) = expect.expect.as_deref() {
        // The render and its difference image are written beside each other: neither may be
        // the reference it is checked against, or a failed check would replace it.
        let diff = compare::difference_path(&output);
        for (path, what) in [(&output, "output"), (&diff, "difference image")] {
            if output::same_file(path, r) {
                return Err(Error::Usage(format!(
                    "the {what} {} is the reference of --expect: the render would replace it",
                    path.display()
                )));
            }
        }
    }
    if let Some(r) = expect.expect.as_deref() {
        let diff = compare::difference_path(&output);
        let mut inputs = vec![r, output.as_path(), diff.as_path()];
        inputs.extend(scene.as_deref());
        junit::refuse_inputs(expect.junit.as_deref(), &inputs)?;
    }
    // A comparison that cannot be made is still a failing case of the JUnit report.
    let junit = expect
        .junit
        .as_deref()
        .map(|j| (j, "splinetess render --expect", start));
    let names = (
        output.as_path(),
        expect.expect.as_deref().unwrap_or(&output),
    );
    let unmade = |e: Error| {
        if e.is_input() {
            failed_case(e, names, junit)
        } else {
            e
        }
    };
    // Read before rendering: a bad reference fails fast, without a GPU.
    let reference = expect
        .expect
        .as_deref()
        .map(compare::read_image)
        .transpose()
        .map_err(unmade)?;
    let stages = Stages { verbose };
    let gpu = (!vector).then(|| stages.gpu_soon());
    let mut spec = stages.run("parse", |_| load_scene(scene.as_deref(), &import))?;
    canvas.apply(&mut spec);
    let scene = stages.run("validate", |_| spec.validate())?;
    // The file's form (about 700 bytes a curve) is not needed beside the picture.
    drop(spec);
    if let Some(r) = &reference {
        if r.dimensions() != (scene.width, scene.height) {
            return Err(unmade(Error::ImageMismatch(format!(
                "the scene renders {}×{} pixels, the reference {}×{}",
                scene.width,
                scene.height,
                r.width(),
                r.height()
            ))));
        }
    }
    let Some(gpu) = gpu else {
        // Vector output: no GPU, the curves' exact Béziers (see `splinetess::vector`).
        stages.run("write", |_| {
            let drawing = vector::drawing(&scene, &legend::scene_labels(&scene))?;
            if let Some(w) = (format == Format::Pdf).then(|| vector::pdf::warnings(&drawing)) {
                w.into_iter()
                    .for_each(|w| eprintln!("splinetess: warning: {w}"));
            }
            output::write(&dest, |w| {
                match format {
                    Format::Pdf => vector::pdf::write(&drawing, w),
                    _ => vector::svg::write(&drawing, w),
                }
                .map_err(output::failed)
            })
        })?;
        if verbose {
            eprintln!("wrote {}", dest.name());
        }
        return Ok(ExitCode::SUCCESS);
    };
    let gpu = gpu.wait()?;
    let Some(reference) = reference else {
        stages.run("render+write", |_| write_render(&gpu, &scene, &[], &dest))?;
        if verbose {
            eprintln!("wrote {}", one_line(&dest.name()));
        }
        return Ok(ExitCode::SUCCESS);
    };
    // The comparison needs the whole image: render, write it (kept either way), compare.
    let image = stages.run("render", |_| legend::render(&gpu, &scene, &[]))?;
    stages.run("write", |_| io::write_png(&output, &image))?;
    let background = compare::background_pixel(scene.background);
    let tolerance = expect.tolerance.tolerance(Some(background));
    let diff = compare::difference_path(&output);
    report(&image, &reference, names, &tolerance, Some(&diff), junit)
}
