//! How a value from the input is shown in a message: escaped for a terminal (a newline or an
//! escape sequence in a file name cannot forge a line), cut to [`MAX_SHOWN`] characters, and
//! numbers ([`Num`]) in the notation that keeps them short.

/// A number as a message shows it: `{}` for everyday magnitudes, `{:e}` beyond them (`1e308`,
/// not its 309 digits).
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a.is_finite() && a != 0.0 && !(1e-4..1e16).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// Most characters of a value from the input that a message shows ([`shown`]).
pub const MAX_SHOWN: usize = 80;

/// Whether `c` must not reach a terminal as it is: control characters (escapes, newlines) and
/// the bidirectional overrides and isolates, which reorder what follows them on the line.
fn is_unsafe(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

fn push_safe(out: &mut String, c: char) {
    if is_unsafe(c) {
        out.extend(c.escape_default());
    } else {
        out.push(c);
    }
}

/// A value from the input as a message shows it: unsafe characters escaped (`\n`, `\u{1b}`),
/// at most [`MAX_SHOWN`] characters of it, then `…`.
pub fn shown(value: &str) -> String {
    let mut out = String::new();
    for (n, c) in value.chars().enumerate() {
        if n == MAX_SHOWN {
            out.push('…');
            break;
        }
        push_safe(&mut out, c);
    }
    out
}

/// A string from the input in double quotes as Rust's `{:?}` writes it (control characters
/// escaped), at most [`MAX_SHOWN`] characters of it, then `…`.
pub fn quoted(value: &str) -> String {
    let mut cut: String = value.chars().take(MAX_SHOWN).collect();
    if cut.len() < value.len() {
        cut.push('…');
    }
    format!("{cut:?}")
}

/// A message as one line of a terminal or log: unsafe characters escaped (a file name with a
/// newline cannot forge a second line), every quoted value (between backticks or double quotes)
/// cut to [`MAX_SHOWN`] characters.
pub fn one_line(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(1 << 16));
    let mut rest = text;
    while let Some(i) = rest.find(['`', '"']) {
        text_safe(&mut out, &rest[..i]);
        let quote = rest[i..].chars().next().unwrap_or('`');
        let after = &rest[i + 1..];
        let end = quoted_end(after, quote);
        if end == after.len() {
            // An unmatched quote (one in a file name) opens nothing: the rest is plain text.
            push_safe(&mut out, quote);
            text_safe(&mut out, after);
            return out;
        }
        out.push(quote);
        let inner = &after[..end];
        if inner.chars().nth(MAX_SHOWN).is_some() {
            out.push_str(&shown(inner));
        } else {
            text_safe(&mut out, inner);
        }
        match after[end..].chars().next() {
            Some(q) => {
                out.push(q);
                rest = &after[end + q.len_utf8()..];
            }
            None => rest = "",
        }
    }
    text_safe(&mut out, rest);
    out
}

fn text_safe(out: &mut String, s: &str) {
    s.chars().for_each(|c| push_safe(out, c));
}

/// Where the quotation opened by `quote` ends in `s` (a double quote may be escaped inside, as
/// Rust's `{:?}` writes strings); `s.len()` when it does not.
fn quoted_end(s: &str, quote: char) -> usize {
    let mut escaped = false;
    for (i, c) in s.char_indices() {
        match c {
            '\\' if quote == '"' => escaped = !escaped,
            c if c == quote && !escaped => return i,
            _ => escaped = false,
        }
    }
    s.len()
}
