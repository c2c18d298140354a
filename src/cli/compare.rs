//! `splinetess compare`: two images by the golden rule.

use super::junit;
use splinetess::compare::{self, MaxPixels, Tolerance};
use splinetess::output::{Destination, Format};
use splinetess::{io, output, Error};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// The image to check.
    pub actual: PathBuf,
    /// The reference image.
    pub reference: PathBuf,
    /// Write the difference image here (pixels over the tolerance in red).
    #[arg(long)]
    pub diff: Option<PathBuf>,
    #[command(flatten)]
    pub tolerance: ToleranceArgs,
    /// Write a JUnit XML report here: one test case, the comparison's line as its failure.
    #[arg(long, value_name = "FILE.xml")]
    pub junit: Option<PathBuf>,
}

/// The golden rule's thresholds.
#[derive(clap::Args)]
pub struct ToleranceArgs {
    /// Largest channel difference of a matching pixel, out of 255 [default: 16].
    #[arg(long)]
    pub max_channel_diff: Option<u8>,
    /// Pixels allowed over it: a count (`40`) or a percentage of the reference's lit
    /// (non-background) pixels (`0.2%`) [default: 0.2%].
    #[arg(long, value_parser = MaxPixels::parse)]
    pub max_pixels: Option<MaxPixels>,
}

impl ToleranceArgs {
    pub fn tolerance(&self, background: Option<[u8; 4]>) -> Tolerance {
        let golden = Tolerance::default();
        Tolerance {
            max_channel_diff: self.max_channel_diff.unwrap_or(golden.max_channel_diff),
            max_pixels: self.max_pixels.unwrap_or(golden.max_pixels),
            background,
        }
    }
}

/// Compares, prints the one line on stdout, writes the difference image on failure and the
/// JUnit report (`junit`: the report's path and suite) if asked; the exit code: 0 within, 1 not.
pub fn report(
    actual: &image::RgbaImage,
    reference: &image::RgbaImage,
    names: (&Path, &Path),
    tolerance: &Tolerance,
    diff: Option<&Path>,
    junit: Option<(&Path, &str, std::time::Instant)>,
) -> Result<ExitCode, Error> {
    let c = match compare::compare(actual, reference, tolerance) {
        Ok(c) => c,
        Err(e) => return Err(failed_case(e, names, junit)),
    };
    let line = format!(
        "{} vs {}: {}",
        names.0.display(),
        names.1.display(),
        c.summary(tolerance)
    );
    // The line goes to standard error when the difference image takes standard output.
    let to_stdout = diff.is_none_or(|d| Destination::new(d) != Destination::Stdout);
    let say = |line: String| {
        let line = splinetess::display::one_line(&line) + "\n";
        if to_stdout {
            output::print(&line)
        } else {
            eprint!("{line}");
            Ok(())
        }
    };
    let written = diff.filter(|_| !c.passed);
    let shown = match written {
        Some(path) => match io::write_png(path, &c.difference) {
            Ok(()) => format!("{line}; difference image: {}", path.display()),
            Err(e) => {
                // The comparison's result stands whatever became of its picture.
                say(line)?;
                return Err(e);
            }
        },
        None => line,
    };
    say(shown.clone())?;
    if let Some((path, suite, start)) = junit {
        let case = junit::Case::new(
            names.0,
            if c.passed { vec![] } else { vec![shown] },
            written.map(|d| format!("difference image: {}", d.display())),
            start.elapsed(),
        );
        junit::write(path, suite, &[case])?;
    }
    Ok(ExitCode::from(if c.passed { 0 } else { 1 }))
}

/// A comparison that could not be made (images of two sizes, a reference that cannot be read):
/// a failing case in the JUnit report, so that CI shows it, then the error itself.
pub fn failed_case(
    e: Error,
    names: (&Path, &Path),
    junit: Option<(&Path, &str, std::time::Instant)>,
) -> Error {
    let Some((path, suite, start)) = junit else {
        return e;
    };
    let line = format!("{} vs {}: {e}", names.0.display(), names.1.display());
    let case = junit::Case::new(names.0, vec![line], None, start.elapsed());
    match junit::write(path, suite, &[case]) {
        Ok(()) => e,
        Err(write) => write,
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode, Error> {
    let Args {
        actual,
        reference,
        diff,
        tolerance,
        junit,
    } = args;
    let start = std::time::Instant::now();
    if let Some(d) = diff.as_deref() {
        // A difference image is a PNG whatever its name: `d.jpg` would lie.
        Format::choose(&Destination::new(d), None, &[Format::Png])?;
        for (input, what) in [(&actual, "image to check"), (&reference, "reference")] {
            if output::same_file(d, input) {
                return Err(Error::Usage(format!(
                    "--diff {} is the {what}: the difference image would replace it",
                    d.display()
                )));
            }
        }
    }
    junit::refuse_inputs(junit.as_deref(), &[&actual, &reference])?;
    let names = (actual.as_path(), reference.as_path());
    let junit = junit.as_deref().map(|j| (j, "splinetess compare", start));
    let (a, r) = match compare::read_image(&actual)
        .and_then(|a| Ok((a, compare::read_image(&reference)?)))
    {
        Ok(images) => images,
        Err(e) if e.is_input() => return Err(failed_case(e, names, junit)),
        Err(e) => return Err(e),
    };
    report(
        &a,
        &r,
        names,
        &tolerance.tolerance(None),
        diff.as_deref(),
        junit,
    )
}
