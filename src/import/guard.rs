//! The last guard around the parsers of other projects (gltf, gpx, usvg, csv, serde_json): a
//! panic inside one, a bug that this file reached, becomes the file's one error
//! ([`ImportError::ReaderFailed`]), so that `check a.gltf b.gpx --junit j.xml` still checks
//! `b.gpx` and writes its report. The known panics are validated away before the parser is
//! asked; this guard is for the ones nobody has found yet.

use crate::error::{Error, ImportError};
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};

thread_local! {
    /// How many guards this thread is inside: the quiet hook says nothing while above 0.
    static DEPTH: Cell<u32> = const { Cell::new(0) };
    /// Where the last panic inside a guard happened, as the quiet hook saw it.
    static PLACE: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Runs `read` (the import of the file `path` as `format`); a panic inside it becomes
/// [`ImportError::ReaderFailed`] with the panic's message.
pub fn catch<T>(
    path: &str,
    format: &'static str,
    read: impl FnOnce() -> Result<T, Error>,
) -> Result<T, Error> {
    DEPTH.with(|d| d.set(d.get() + 1));
    let result = catch_unwind(AssertUnwindSafe(read));
    DEPTH.with(|d| d.set(d.get() - 1));
    result.unwrap_or_else(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into());
        let why = match PLACE.with(|p| p.borrow_mut().take()) {
            Some(place) => format!("{why} ({place})"),
            None => why,
        };
        Err(ImportError::ReaderFailed {
            path: path.to_string(),
            format,
            why,
        }
        .into())
    })
}

/// Installs a panic hook that is silent inside a [`catch`] (its error says it instead, on one
/// line, with the place: `usvg-0.51.0/src/tree/mod.rs:529`) and leaves every other panic to
/// the hook installed before. For programs (the CLI, the Python module); a library that embeds
/// splinetess may keep its own hook.
pub fn install_quiet_hook() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if DEPTH.with(Cell::get) == 0 {
            previous(info);
            return;
        }
        let place = info.location().map(|l| {
            // A dependency's file from its registry folder on: `crate-1.2.3/src/…`.
            let file = l.file();
            let short = file
                .split_once("/registry/src/")
                .and_then(|(_, rest)| rest.split_once('/'))
                .map_or(file, |(_, rest)| rest);
            format!("{short}:{}", l.line())
        });
        PLACE.with(|p| *p.borrow_mut() = place);
    }));
}
