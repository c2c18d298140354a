//! `--junit FILE`: a JUnit XML report of `check`, `compare` and `render --expect` (one test case
//! per scene or image), the format GitHub, GitLab and Jenkins show per test.

use splinetess::output::{self, Destination};
use splinetess::Error;
use std::io::Write;
use std::path::Path;
use std::time::Duration;

/// One test case: a scene checked or an image compared.
pub struct Case {
    /// The scene's or image's path, as given.
    pub name: String,
    /// The failure's lines; empty when it passed.
    pub failures: Vec<String>,
    /// What goes to the case's output (the difference image's path).
    pub output: Option<String>,
    /// How long it took.
    pub time: Duration,
}

impl Case {
    /// A case named after `path`.
    pub fn new(path: &Path, failures: Vec<String>, output: Option<String>, time: Duration) -> Case {
        Case {
            name: path.display().to_string(),
            failures,
            output,
            time,
        }
    }
}

/// `text` escaped for XML 1.0 character data. Characters XML 1.0 cannot hold at all (most C0
/// controls) are written as `\u{..}`, so a hostile name cannot break the file.
pub fn escape(text: &str) -> String {
    escape_in(text, false)
}

/// `text` escaped for an XML attribute: as [`escape`], and tabs and line breaks as character
/// references (`&#10;`), which a parser's attribute normalisation would turn into spaces.
pub fn escape_attribute(text: &str) -> String {
    escape_in(text, true)
}

fn escape_in(text: &str, attribute: bool) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' if attribute => out.push_str(&format!("&#{};", c as u32)),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || matches!(c as u32, 0xFFFE | 0xFFFF) => {
                out.push_str(&format!("\\u{{{:x}}}", c as u32))
            }
            c => out.push(c),
        }
    }
    out
}

/// The report of `cases` for the suite `suite` (`splinetess check` …).
pub fn report(suite: &str, cases: &[Case]) -> String {
    let failures = cases.iter().filter(|c| !c.failures.is_empty()).count();
    let total: f64 = cases.iter().map(|c| c.time.as_secs_f64()).sum();
    let suite = escape_attribute(suite);
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x += &format!(
        "<testsuites name=\"{suite}\" tests=\"{}\" failures=\"{failures}\" time=\"{total:.3}\">\n",
        cases.len()
    );
    x += &format!(
        "  <testsuite name=\"{suite}\" tests=\"{}\" failures=\"{failures}\" errors=\"0\" \
         time=\"{total:.3}\">\n",
        cases.len()
    );
    for c in cases {
        x += &format!(
            "    <testcase classname=\"{suite}\" name=\"{}\" time=\"{:.3}\"",
            escape_attribute(&c.name),
            c.time.as_secs_f64()
        );
        if c.failures.is_empty() && c.output.is_none() {
            x += "/>\n";
            continue;
        }
        x += ">\n";
        if let Some(first) = c.failures.first() {
            x += &format!(
                "      <failure message=\"{}\">{}</failure>\n",
                escape_attribute(first),
                escape(&c.failures.join("\n"))
            );
        }
        if let Some(o) = &c.output {
            x += &format!("      <system-out>{}</system-out>\n", escape(o));
        }
        x += "    </testcase>\n";
    }
    x += "  </testsuite>\n</testsuites>\n";
    x
}

/// Writes the report to `path` (whole or not at all, as every output).
pub fn write(path: &Path, suite: &str, cases: &[Case]) -> Result<(), Error> {
    let text = report(suite, cases);
    output::write(&Destination::new(path), |w| {
        w.write_all(text.as_bytes()).map_err(|source| Error::Write {
            path: path.display().to_string(),
            source,
        })
    })
}

/// Refuses a report path that is one of `inputs` (by identity, as every output): the report
/// would replace a scene or a reference.
pub fn refuse_inputs(report: Option<&Path>, inputs: &[&Path]) -> Result<(), Error> {
    let Some(r) = report else { return Ok(()) };
    match inputs.iter().find(|i| output::same_file(r, i)) {
        Some(i) => Err(Error::Usage(format!(
            "--junit {} is the input {}: the report would replace it",
            r.display(),
            i.display()
        ))),
        None => Ok(()),
    }
}
