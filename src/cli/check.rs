//! `splinetess check`: every problem of scene files, without a GPU.

use super::import::ImportArgs;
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
}

/// `splinetess check`: each file's problems on stdout, a count on stderr, exit 2 if any.
pub fn run(args: Args) -> Result<ExitCode, Error> {
    let scenes = &args.scenes;
    let (mut problems, mut files) = (0, 0);
    let mut out = std::io::stdout().lock();
    for path in scenes {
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
            match super::stages::read_scene_text(path) {
                Ok(text) => splinetess::scene::check(&text)
                    .iter()
                    .map(ToString::to_string)
                    .collect(),
                Err(Error::Read { source, .. }) => vec![format!("cannot read: {source}")],
                Err(e) => return Err(e),
            }
        };
        let name = super::stages::input_name(path);
        for p in &found {
            use std::io::Write;
            // Escaped: neither a file name nor a value of the scene can forge a line.
            let line = splinetess::error::one_line(&format!("{name}: {p}"));
            writeln!(out, "{line}").map_err(|source| Error::Write {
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
