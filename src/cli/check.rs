//! `splinetess check`: every problem of scene files, without a GPU.

use super::import::ImportArgs;
use super::junit;
use splinetess::Error;
use std::path::PathBuf;
use std::process::ExitCode;

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// Scene JSON files.
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
    #[command(flatten)]
    pub import: ImportArgs,
    /// Write a JUnit XML report here: one test case per scene, its problems as the failure.
    #[arg(long, value_name = "FILE.xml")]
    pub junit: Option<PathBuf>,
}

/// `splinetess check`: each file's problems on stdout, a count on stderr, exit 2 if any.
pub fn run(args: Args) -> Result<ExitCode, Error> {
    let scenes = &args.scenes;
    let (mut problems, mut files) = (0, 0);
    let mut out = std::io::stdout().lock();
    let inputs: Vec<&std::path::Path> = scenes.iter().map(PathBuf::as_path).collect();
    junit::refuse_inputs(args.junit.as_deref(), &inputs)?;
    let mut cases = vec![];
    for path in scenes {
        let start = std::time::Instant::now();
        let found: Vec<String> = if args.import.imports(path) {
            // An imported file: the importer's one error, else the scene's problems.
            match args.import.load(path) {
                Ok(Some(scene)) => scene
                    .to_model()
                    .err()
                    .unwrap_or_default()
                    .iter()
                    .map(ToString::to_string)
                    .collect(),
                Ok(None) => vec![],
                Err(e) if e.is_input() => {
                    let line = e.to_string();
                    let prefix = format!("{}: ", path.display());
                    vec![line.strip_prefix(&prefix).unwrap_or(&line).to_string()]
                }
                Err(e) => return Err(e),
            }
        } else {
            // Import flags with a scene JSON are refused, as by every command.
            args.import.load(path)?;
            match super::stages::read_scene_text(path) {
                Ok(text) => {
                    let found: Vec<String> = splinetess::scene::check(&text)
                        .iter()
                        .map(ToString::to_string)
                        .collect();
                    if found.is_empty() {
                        warn_text(path, &text);
                    }
                    found
                }
                Err(Error::Read { source, .. }) => vec![format!("cannot read: {source}")],
                Err(e) => return Err(e),
            }
        };
        let name = super::stages::input_name(path);
        for p in &found {
            use std::io::Write;
            // Escaped: neither a file name nor a value of the scene can forge a line.
            let line = splinetess::display::one_line(&format!("{name}: {p}"));
            writeln!(out, "{line}").map_err(|source| Error::Write {
                path: "standard output".into(),
                source,
            })?;
        }
        problems += found.len();
        files += usize::from(!found.is_empty());
        if args.junit.is_some() {
            cases.push(junit::Case::new(path, found, None, start.elapsed()));
        }
    }
    if let Some(j) = &args.junit {
        junit::write(j, "splinetess check", &cases)?;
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

/// Warns on standard error of text that a valid scene cannot fit into its image (drawn cut at
/// the edges): a warning, not a problem, so the exit code is unchanged.
fn warn_text(path: &std::path::Path, text: &str) {
    let Ok(scene) = splinetess::Scene::from_json(text) else {
        return;
    };
    let width = scene.width.unwrap_or(splinetess::scene::DEFAULT_WIDTH);
    let labels: Vec<(usize, &str)> = scene
        .curves
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.label.as_deref().map(|l| (i, l)))
        .collect();
    for w in splinetess::text::fit_warnings(scene.title.as_deref(), &labels, width) {
        let line = format!(
            "splinetess: warning: {}: {w}",
            super::stages::input_name(path)
        );
        eprintln!("{}", splinetess::display::one_line(&line));
    }
}
