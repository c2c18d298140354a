//! The `splinetess` command line: parses the arguments and dispatches to the subcommand's body in
//! [`cli`]; errors become one line on stderr and an exit code (2: the input, 3: the machine).

mod cli;

use clap::{error::ErrorKind, Parser, Subcommand};
use splinetess::display::one_line;
use splinetess::{output, Error};
use std::io::IsTerminal;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "splinetess",
    version,
    about = "Tessellate and render spline trajectories on the GPU"
)]
struct Cli {
    /// Print the adapter and each stage's time on stderr.
    #[arg(long, short, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (default: the built-in demo of every kind) to a PNG.
    Render(cli::render::Args),
    /// Compare two images by the golden rule (exit 0 within, 1 not); one line on stdout.
    Compare(cli::compare::Args),
    /// Tessellate a scene's curves into a CSV of vertices
    /// (curve,vertex,t,x,y,z,dx,dy,dz,ddx,ddy,ddz,s).
    Tessellate(cli::tessellate::Args),
    /// Draw a kind's blending functions b_0 … b_3 over u ∈ [0, 1] (Lagrange and natural: the
    /// cardinal functions through --points equispaced nodes).
    PlotBasis(cli::plot_basis::Args),
    /// Render the movers of a scene's curves as an animated GIF or PNG (APNG), by extension.
    Animate(cli::animate::Args),
    /// Validate scene files without a GPU: every problem, one per line on stdout as
    /// `FILE: PATH: message`; exit 2 if any, 0 and nothing printed when all are valid.
    Check(cli::check::Args),
    /// Write the scene JSON that a GPX, glTF, CSV, GeoJSON or SVG file becomes (standard output by
    /// default); render, tessellate, animate and check read these files directly too.
    Import(cli::import::Args),
    /// Print the JSON Schema (draft 2020-12) of the scene format.
    Schema,
    /// List the curve kinds with their end conditions and the points each needs.
    Kinds,
    /// Measure batched tessellation throughput on the GPU and CPU paths.
    Bench(cli::bench::BenchArgs),
    /// Write a scene of random curves of mixed kinds (for tests and benchmarks).
    RandomScene(cli::random_scene::Args),
}

fn run(command: Command, verbose: bool) -> Result<ExitCode, Error> {
    match command {
        Command::Render(args) => cli::render::run(args, verbose),
        Command::Compare(args) => cli::compare::run(args),
        Command::Tessellate(args) => cli::tessellate::run(args, verbose),
        Command::PlotBasis(args) => cli::plot_basis::run(args, verbose),
        Command::Animate(args) => cli::animate::run(args, verbose),
        Command::Check(args) => cli::check::run(args),
        Command::Import(args) => cli::import::run(args),
        Command::Kinds => {
            output::print(&cli::kinds::kinds_table())?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Schema => {
            output::print(&splinetess::scene::json_schema())?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(args) => cli::bench::run(args, verbose),
        Command::RandomScene(args) => cli::random_scene::run(args),
    }
}

/// What to do without a GPU adapter, for the command that needed one.
fn no_adapter_hint(command: &Command) -> &'static str {
    match command {
        Command::Tessellate(_) => "; or tessellate without a GPU: `--backend cpu`",
        Command::Bench(_) => "; bench measures the GPU path and needs one",
        _ => "; rendering needs one (there is no CPU renderer)",
    }
}

/// Clap's error as the one line every error is: the message and clap's tips (a similar
/// argument, how to pass a value that starts with `-`), without the usage block.
fn argument_error(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .take_while(|l| !l.starts_with("Usage:"));
    // clap's closing "For more information, try '--help'." is what `(see --help)` says.
    let mut lines = lines.filter(|l| !l.starts_with("For more information"));
    let first = lines.next().unwrap_or("bad arguments");
    let mut msg = first.strip_prefix("error: ").unwrap_or(first).to_string();
    let (mut listed, mut tips) = (Vec::new(), Vec::new());
    for l in lines {
        match l.strip_prefix("tip: ") {
            Some(tip) => tips.push(tip),
            None => listed.push(l),
        }
    }
    if !listed.is_empty() {
        msg = format!("{msg} {}", listed.join(", "));
    }
    for tip in tips {
        msg = format!("{msg}; {}", option_value_tip(tip));
    }
    splinetess::display::one_line(&(msg + " (see --help)"))
}

/// clap's tip for a value that starts with `-` (`to pass '-1' as a value, use '-- -1'`) holds
/// for positional arguments only: after an option, the way is `--option=-1`.
fn option_value_tip(tip: &str) -> String {
    let value = tip
        .strip_prefix("to pass '")
        .and_then(|rest| rest.split_once("' as a value"))
        .map(|(v, _)| v);
    let args: Vec<String> = std::env::args().collect();
    let option = value.and_then(|v| {
        let at = args.iter().position(|a| a == v)?;
        let before = args.get(at.checked_sub(1)?)?;
        (before.starts_with("--") && before.len() > 2 && !before.contains('=')).then_some(before)
    });
    match (value, option) {
        (Some(v), Some(o)) => format!("to pass '{v}' as the value of {o}, write {o}={v}"),
        _ => tip.to_string(),
    }
}

/// Mesa's drivers print `error: XDG_RUNTIME_DIR is invalid or not set` while probing when the
/// variable is unset (headless machines, CI): give the process a private runtime directory, 0700
/// and ours as a login session's is, before any GPU instance exists.
fn quiet_mesa() {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt};
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let Ok(me) = std::fs::metadata("/proc/self") else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("splinetess-runtime-{}", me.uid()));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    if let Ok(m) = std::fs::symlink_metadata(&dir) {
        if m.is_dir() && m.uid() == me.uid() && m.mode() & 0o777 == 0o700 {
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

/// The system's allocator, except that an allocation it cannot satisfy ends the process as a
/// machine failure: one line, exit 3, the temporary files of unfinished outputs removed (Rust's
/// own handler aborts, leaving them behind). A failed allocation anywhere, the data path's
/// large buffers above all, so never gives a partial output file.
struct Allocator;

// SAFETY: every call is the system allocator's with the same arguments; a null result ends
// the process instead of being returned.
unsafe impl std::alloc::GlobalAlloc for Allocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        checked(std::alloc::System.alloc(layout), layout.size())
    }

    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        checked(std::alloc::System.alloc_zeroed(layout), layout.size())
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, size: usize) -> *mut u8 {
        checked(std::alloc::System.realloc(ptr, layout, size), size)
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        std::alloc::System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static ALLOCATOR: Allocator = Allocator;

/// `p`, unless it is null: then the process ends, saying how much could not be had (written
/// without allocating: there is no memory).
fn checked(p: *mut u8, size: usize) -> *mut u8 {
    if p.is_null() {
        use std::io::Write;
        let mut digits = itoa::Buffer::new();
        let mb = digits.format(size.div_ceil(1 << 20));
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(b"splinetess: error: out of memory (");
        let _ = err.write_all(mb.as_bytes());
        let _ = err.write_all(b" MB more could not be allocated)\n");
        output::remove_temporaries_now();
        std::process::exit(3);
    }
    p
}

/// Starting a thread fails when memory is short (its stack cannot be mapped), and std panics
/// then: that panic is the machine's failure, as a failed allocation is, and ends the process
/// the same way. Every other panic keeps Rust's report.
fn threads_failing_for_memory() {
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(why) = message.strip_prefix("failed to spawn thread") {
            eprintln!(
                "splinetess: error: out of memory (a thread could not be started{})",
                one_line(why)
            );
            output::remove_temporaries_now();
            std::process::exit(3);
        }
        report(info)
    }));
}

fn main() -> ExitCode {
    // Before any thread exists: the environment is only safe to change then.
    quiet_mesa();
    // A panic inside an importer's parser becomes that file's error line, not a report.
    splinetess::import::guard::install_quiet_hook();
    threads_failing_for_memory();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() && !std::io::stdout().is_terminal() => {
            // --help and --version into a pipe or a file, which may fail like any output.
            return match output::print(&e.render().to_string()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(err) => {
                    eprintln!("splinetess: error: {err}");
                    ExitCode::from(3)
                }
            };
        }
        Err(e)
            if !e.use_stderr()
                || e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand =>
        {
            // On a terminal, and a bare command: clap's own text and colours.
            e.exit()
        }
        Err(e) => {
            eprintln!("splinetess: error: {}", argument_error(&e));
            return ExitCode::from(2);
        }
    };
    let hint = no_adapter_hint(&cli.command);
    match cli::signals::remove_temporaries_on_signals().and_then(|()| run(cli.command, cli.verbose))
    {
        Ok(code) => code,
        Err(e @ Error::NoAdapter { .. }) => {
            eprintln!("splinetess: error: {}", one_line(&format!("{e}{hint}")));
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("splinetess: error: {}", one_line(&e.to_string()));
            // 2: the input is wrong (like clap's usage errors); 3: the machine failed.
            ExitCode::from(if e.is_input() { 2 } else { 3 })
        }
    }
}
