//! Scene JSON parsed into serde types, with messages a user can act on: the field's JSON path
//! (`curves[2].points`), JSON's own words (array, object) and, for an unknown name, the known
//! name nearest to it (a likely typo, by edit distance).

use crate::display::{one_line, shown, MAX_SHOWN};
use crate::error::SceneError;

/// Parses a scene, mapping serde's errors to messages that name the field (`curves[2].points`),
/// say JSON's words (array, object) and suggest the nearest known name for an unknown one.
pub(crate) fn parse_scene_json<T: serde::de::DeserializeOwned>(
    text: &str,
) -> Result<T, SceneError> {
    let first = text.trim_start().chars().next();
    if first.is_some()
        && first != Some('{')
        && serde_json::from_str::<serde::de::IgnoredAny>(text).is_ok()
    {
        let found = match first {
            Some('[') => "an array",
            Some('"') => "a string",
            Some('t' | 'f') => "a boolean",
            Some('n') => "null",
            _ => "a number",
        };
        return Err(SceneError::NotAnObject { found });
    }
    // The fast parse first; the path-tracking one only to explain a failure.
    let e = match serde_json::from_str(text) {
        Ok(v) => return Ok(v),
        Err(e) => e,
    };
    let mut de = serde_json::Deserializer::from_str(text);
    let path = match serde_path_to_error::deserialize::<_, T>(&mut de) {
        Err(pe) => pe.path().to_string(),
        Ok(_) => ".".to_string(),
    };
    Err(json_error(&e, path))
}

/// serde's error `e` at JSON path `path` as [`SceneError::Json`]: JSON's words, the nearest known
/// name for an unknown one, the path before the message.
pub(crate) fn json_error(e: &serde_json::Error, path: String) -> SceneError {
    // Cut first: an unknown `kind` of 50 MB is shown as its first 80 characters, and nothing
    // below walks the rest.
    let mut message = json_words(&one_line(&strip_position(&e.to_string())));
    if let Some(s) = suggestion(&message) {
        message = match message.split_once(", expected one of ") {
            Some((head, known)) => format!("{head}; did you mean `{s}`? (expected one of {known})"),
            None => format!("{message}; did you mean `{s}`?"),
        };
    }
    if path != "." && !path.is_empty() {
        // A path holds the file's own names too (an unknown field's).
        let path = if path.chars().nth(2 * MAX_SHOWN).is_some() {
            shown(&path)
        } else {
            one_line(&path)
        };
        message = format!("{path}: {message}");
    }
    SceneError::Json {
        line: e.line(),
        column: e.column(),
        message,
    }
}

fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// serde's type names as a JSON user knows them.
fn json_words(msg: &str) -> String {
    let mut out = msg
        .replace("a sequence", "an array")
        .replace("sequence", "array")
        .replace("a map", "an object")
        .replace("invalid type: map", "invalid type: object")
        .replace("expected f64", "expected a number")
        .replace("expected f32", "expected a number")
        .replace(
            "expected u32",
            "expected a whole number from 0 to 4294967295",
        )
        .replace(
            "expected u64",
            "expected a whole number from 0 to 18446744073709551615",
        )
        .replace("expected i64", "expected a whole number")
        .replace("expected u8", "expected a whole number from 0 to 255");
    while let Some(i) = out.find("struct ") {
        let rest = &out[i + 7..];
        let end = rest
            .find(|c: char| !c.is_alphanumeric())
            .unwrap_or(rest.len());
        out.replace_range(i..i + 7 + end, "an object");
    }
    out
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" (or variant): the known name
/// nearest to `x`, if it is a likely typo.
fn suggestion(msg: &str) -> Option<String> {
    let rest = msg
        .strip_prefix("unknown field `")
        .or_else(|| msg.strip_prefix("unknown variant `"))?;
    let (given, rest) = rest.split_once('`')?;
    let (_, known) = rest.split_once("expected ")?;
    known
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|k| (edit_distance(given, k), k))
        .filter(|(d, _)| *d <= given.chars().count().div_ceil(3))
        .min()
        .map(|(_, k)| k.to_string())
}

/// Levenshtein distance of `a` and `b`, in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}
