//! References found inside an imported file (a glTF buffer's `uri`, and any later importer that
//! follows one): the rule that a file from a stranger reaches nothing else.
//!
//! A reference is read only when it is a relative path that resolves (after `..` and symbolic
//! links) to a **regular file inside the importing file's own folder**, and only as many bytes
//! as the file declares, its size checked before a byte is read. Absolute paths, URI schemes
//! (`file:`, `http:`, …), paths leading out of the folder, devices (`/dev/zero`), FIFOs and
//! folders are refused with one line naming the reference as written, never its bytes.

use crate::error::Error;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The file `reference` names beside `input`, by the module's rule: the canonical path of a
/// regular file inside `input`'s folder, or the one-line reason it is refused.
pub fn resolve(input: &Path, reference: &str) -> Result<PathBuf, String> {
    if has_scheme(reference) {
        return Err("has a URI scheme; only data: URIs and files beside it are read".into());
    }
    let relative = Path::new(reference);
    if relative.is_absolute() || reference.starts_with(['/', '\\']) {
        return Err("is an absolute path; only files beside it are read".into());
    }
    let folder = match input.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let folder = folder
        .canonicalize()
        .map_err(|e| format!("its folder cannot be resolved ({e})"))?;
    let file = folder
        .join(relative)
        .canonicalize()
        .map_err(|e| format!("cannot be opened ({e})"))?;
    if !file.starts_with(&folder) {
        return Err("resolves outside the file's folder; only files beside it are read".into());
    }
    let meta = std::fs::metadata(&file).map_err(|e| format!("cannot be opened ({e})"))?;
    if !meta.is_file() {
        return Err("is not a regular file".into());
    }
    Ok(file)
}

/// Reads exactly `declared` bytes of the file `reference` names beside `input` (the module's
/// rule). The file's size is checked before reading and again on the opened file; a longer
/// file is read only up to `declared`.
pub fn read(input: &Path, reference: &str, declared: usize) -> Result<Vec<u8>, String> {
    let path = resolve(input, reference)?;
    let file = std::fs::File::open(&path).map_err(|e| format!("cannot be opened ({e})"))?;
    // The opened file itself, in case the name was swapped since it was resolved.
    let meta = file
        .metadata()
        .map_err(|e| format!("cannot be opened ({e})"))?;
    if !meta.is_file() {
        return Err("is not a regular file".into());
    }
    if meta.len() < declared as u64 {
        return Err(format!(
            "holds {} bytes but declares {declared}",
            meta.len()
        ));
    }
    let mut out = Vec::new();
    out.try_reserve_exact(declared)
        .map_err(|_| format!("declares {declared} bytes, more than this machine can hold"))?;
    file.take(declared as u64)
        .read_to_end(&mut out)
        .map_err(|e| format!("cannot be read ({e})"))?;
    if out.len() < declared {
        return Err(format!("holds {} bytes but declares {declared}", out.len()));
    }
    Ok(out)
}

/// Whether `reference` starts with a URI scheme (`scheme:`, RFC 3986: a letter, then letters,
/// digits, `+`, `-`, `.`). A Windows drive (`C:`) counts as one: it is refused either way.
fn has_scheme(reference: &str) -> bool {
    let Some((scheme, _)) = reference.split_once(':') else {
        return false;
    };
    let mut chars = scheme.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
}

/// An error of a refused or unreadable reference: the input, the place in it, the reference as
/// written (escaped by the error's display) and why.
pub(crate) fn refused(name: &str, place: &str, reference: &str, why: String) -> Error {
    let shown: String = reference.chars().take(120).collect();
    let more = if shown.len() < reference.len() {
        "…"
    } else {
        ""
    };
    super::at(name, place, format!("uri {shown:?}{more} {why}"))
}
