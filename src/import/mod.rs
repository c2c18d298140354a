//! Files of other tools into scenes: every importer yields a [`Scene`], the one model, so that
//! `splinetess import` writes what `render`, `tessellate`, `animate` and `check` read.
//!
//! - [`geo`]: WGS84 latitude/longitude/height to metres in a local east-north-up frame;
//! - [`gpx`]: GPS tracks, routes and waypoints;
//! - [`gltf`]: glTF 2.0 animation channels on node translations (rotations turn their movers),
//!   and its cameras;
//! - [`csv`]: point tables, one curve per id;
//! - [`geojson`]: `LineString` and `MultiLineString` features;
//! - [`svg`]: drawings, every subpath a curve of its lines and Béziers.

pub mod csv;
pub mod geo;
pub mod geojson;
pub mod gltf;
pub mod gpx;
pub mod guard;
pub mod reference;
pub mod svg;

use crate::error::{Error, ImportError};
use crate::kind::{Ends, KindName};
use crate::scene::{Coords, CurveSpec, MoverSpec, Scene};
use std::path::Path;

/// The formats `import` reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// GPS Exchange Format (`.gpx`).
    Gpx,
    /// glTF 2.0 (`.gltf` with its buffers, or `.glb`).
    Gltf,
    /// A table of points (`.csv`).
    Csv,
    /// GeoJSON (`.geojson`).
    Geojson,
    /// SVG drawings (`.svg`).
    Svg,
}

impl Format {
    /// Every format with its name.
    pub const ALL: [(Format, &'static str); 5] = [
        (Format::Gpx, "gpx"),
        (Format::Gltf, "gltf"),
        (Format::Csv, "csv"),
        (Format::Geojson, "geojson"),
        (Format::Svg, "svg"),
    ];

    /// The format a file's extension names (`.gpx`, `.gltf`, `.glb`, `.csv`, `.geojson`,
    /// `.svg`, any case); `None` for anything else, a scene's `.json` included.
    pub fn of_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "gpx" => Some(Format::Gpx),
            "gltf" | "glb" => Some(Format::Gltf),
            "csv" => Some(Format::Csv),
            "geojson" => Some(Format::Geojson),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }

    /// The format's name as its documents write it: `GPX`, `glTF`, `CSV`, `GeoJSON`, `SVG`.
    pub fn label(self) -> &'static str {
        match self {
            Format::Gpx => "GPX",
            Format::Gltf => "glTF",
            Format::Csv => "CSV",
            Format::Geojson => "GeoJSON",
            Format::Svg => "SVG",
        }
    }

    /// The format's name, as `--from` takes it.
    pub fn name(self) -> &'static str {
        Format::ALL
            .iter()
            .find(|(f, _)| *f == self)
            .map_or("", |(_, n)| n)
    }
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Format, String> {
        Format::ALL
            .iter()
            .find(|(_, n)| n.eq_ignore_ascii_case(s))
            .map(|(f, _)| *f)
            .ok_or_else(|| {
                format!("unknown format `{s}` (expected one of gpx, gltf, csv, geojson, svg)")
            })
    }
}

/// The columns of a point table, by header name; `None`: found by common names
/// ([`csv::DEFAULT_NAMES`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// The curve each row belongs to.
    pub id: Option<String>,
    /// x, or longitude in degrees.
    pub x: Option<String>,
    /// y, or latitude in degrees.
    pub y: Option<String>,
    /// z, or height in metres.
    pub z: Option<String>,
    /// Time: seconds, or ISO 8601 date-times.
    pub t: Option<String>,
}

/// How a file becomes a scene. The defaults are those of docs/importing.md.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Options {
    /// Curve kind of point data (GPX, CSV, GeoJSON); default catmull-rom.
    pub kind: Option<KindName>,
    /// Knot spacing of the cardinal family; default 0.5 (centripetal).
    pub alpha: Option<f64>,
    /// `samples_per_segment` of every curve; default the scene's (adaptive, 0.1 px).
    pub samples: Option<u32>,
    /// Stroke width in pixels; default the scene's (1.5).
    pub line_width: Option<f64>,
    /// The local frame's tangent point `[latitude, longitude]` in degrees; default the file's
    /// first point.
    pub origin: Option<[f64; 2]>,
    /// Drop heights: points `[east, north]`.
    pub flat: bool,
    /// Times divided by this; default 1.
    pub speedup: Option<f64>,
    /// Leave the files' times out (no `times`, no movers).
    pub no_times: bool,
    /// No mover on curves with times.
    pub no_mover: bool,
    /// GPX: no waypoint markers.
    pub no_waypoints: bool,
    /// Point tables: columns by name.
    pub columns: Columns,
    /// Point tables: x and y are longitude and latitude in degrees (also when the header's
    /// names say so: `lon`, `lat`, …).
    pub geographic: bool,
    /// glTF: frame the scene with the camera of this name ([`gltf`]'s rules); other formats
    /// refuse it.
    pub camera: Option<String>,
    /// Point tables: the byte between fields; default the most frequent of `,` `;` and tab
    /// in the header line (a comma where none is).
    pub delimiter: Option<u8>,
}

/// Knot spacing of imported point data when `--alpha` is not given: centripetal.
pub const DEFAULT_ALPHA: f64 = 0.5;

impl Options {
    /// The options that make sense on their own (a speedup above 0, an origin on the globe).
    pub fn check(&self) -> Result<(), Error> {
        if let Some(s) = self.speedup {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::Usage(format!(
                    "--speedup must be a positive number, got {s}"
                )));
            }
        }
        if let Some(a) = self.alpha {
            if !(0.0..=1.0).contains(&a) {
                return Err(Error::Usage(format!("--alpha must be in [0, 1], got {a}")));
            }
            if !matches!(
                self.kind(),
                KindName::CatmullRom | KindName::Cardinal | KindName::KochanekBartels
            ) {
                return Err(Error::Usage(format!(
                    "--alpha applies to catmull-rom, cardinal and kochanek-bartels, not {}",
                    self.kind()
                )));
            }
        }
        if let Some([lat, lon]) = self.origin {
            geo::check_degrees(lat, lon).map_err(|(what, value, max)| {
                Error::Usage(format!(
                    "--origin: {what} {value}° is outside [{}, {max}]",
                    -max
                ))
            })?;
        }
        Ok(())
    }

    /// The options that apply to `format` (`path` names the file): each flag that does not is
    /// refused with one line naming it and the format (`--kind` and `--alpha` on glTF and SVG
    /// by their readers, `--camera` by [`import_noting`]), and a `--kind` of point data must
    /// be one that points alone make.
    pub fn check_for(&self, format: Format, path: &str) -> Result<(), Error> {
        use Format::{Csv, Geojson, Gltf, Gpx};
        let c = &self.columns;
        // (flag, given, the formats it applies to, what they have in common)
        let flags: [(&str, bool, &[Format], &str); 13] = [
            (
                "--origin",
                self.origin.is_some(),
                &[Gpx, Csv, Geojson],
                "GPX, CSV, GeoJSON",
            ),
            ("--2d", self.flat, &[Gpx, Csv, Geojson], "GPX, CSV, GeoJSON"),
            (
                "--speedup",
                self.speedup.is_some(),
                &[Gpx, Gltf, Csv],
                "files with times: GPX, glTF, CSV",
            ),
            (
                "--no-times",
                self.no_times,
                &[Gpx, Gltf, Csv],
                "files with times: GPX, glTF, CSV",
            ),
            (
                "--no-mover",
                self.no_mover,
                &[Gpx, Gltf, Csv],
                "files with times: GPX, glTF, CSV",
            ),
            ("--no-waypoints", self.no_waypoints, &[Gpx], "GPX"),
            ("--id", c.id.is_some(), &[Csv], "CSV"),
            ("--x", c.x.is_some(), &[Csv], "CSV"),
            ("--y", c.y.is_some(), &[Csv], "CSV"),
            ("--z", c.z.is_some(), &[Csv], "CSV"),
            ("--t", c.t.is_some(), &[Csv], "CSV"),
            ("--geo", self.geographic, &[Csv], "CSV"),
            ("--delimiter", self.delimiter.is_some(), &[Csv], "CSV"),
        ];
        if let Some((flag, _, _, to)) = flags
            .iter()
            .find(|(_, given, formats, _)| *given && !formats.contains(&format))
        {
            return Err(Error::Usage(format!(
                "{path}: {flag} applies to {to}, not to a {} file",
                format.label()
            )));
        }
        if matches!(format, Gpx | Csv | Geojson) {
            if let Some(kind) = self.kind {
                if let Some(needs) = needs_more_than_points(kind) {
                    let from_points: Vec<&str> = KindName::ALL
                        .iter()
                        .filter(|k| needs_more_than_points(**k).is_none())
                        .map(|k| k.as_str())
                        .collect();
                    return Err(Error::Usage(format!(
                        "{path}: --kind {kind} needs {needs}, which a {} file does not give; \
                         the kinds made from points alone: {}",
                        format.label(),
                        from_points.join(", ")
                    )));
                }
            }
        }
        Ok(())
    }

    /// The kind of point data.
    pub fn kind(&self) -> KindName {
        self.kind.unwrap_or(KindName::CatmullRom)
    }

    /// A curve through `points` by these options: the kind with its knot spacing, `ends:
    /// extend` where the kind has it (the curve reaches both end points), the times (divided
    /// by the speedup) where the kind takes them, with a mover.
    pub fn curve(
        &self,
        points: Vec<Coords>,
        times: Option<Vec<f64>>,
        label: Option<String>,
    ) -> CurveSpec {
        let kind = self.kind();
        let mut c = CurveSpec::new(kind, Vec::<Coords>::new());
        c.points = points;
        if matches!(
            kind,
            KindName::CatmullRom | KindName::Cardinal | KindName::KochanekBartels
        ) {
            c.alpha = Some(self.alpha.unwrap_or(DEFAULT_ALPHA));
        }
        if kind.ends().contains(&Ends::Extend) {
            c.ends = Some(Ends::Extend);
        }
        c.times = times
            .filter(|_| kind.takes_times() && !self.no_times)
            // A Bézier is keyed at its joints, p_0, p_3, p_6, …
            .map(|t| match kind {
                KindName::Bezier => t.into_iter().step_by(3).collect(),
                _ => t,
            });
        self.finish(&mut c);
        c.label = label;
        c
    }

    /// Applies what every imported curve shares: speedup of its times, samples, width, mover.
    pub fn finish(&self, c: &mut CurveSpec) {
        if self.no_times {
            c.times = None;
        }
        if let (Some(t), Some(s)) = (c.times.as_mut(), self.speedup) {
            t.iter_mut().for_each(|x| *x /= s);
        }
        c.samples_per_segment = self.samples;
        c.width = self.line_width;
        if c.times.is_some() && !self.no_mover {
            c.mover = Some(MoverSpec {
                shape: None,
                size: None,
                color: None,
                trail: None,
                ghosts: None,
                facing: None,
            });
        }
    }
}

/// Reads `path` as `format` (by default: its extension's) into a scene.
pub fn import(path: &Path, format: Option<Format>, options: &Options) -> Result<Scene, Error> {
    import_noting(path, format, options).map(|(scene, _)| scene)
}

/// [`import`], with the file's warning line where it has one: what an SVG holds that is not
/// drawn as it is (text, images, gradients, …), what a table or a GeoJSON holds that is not
/// imported (columns, ids of one row, points, polygons), what a GPX holds that is not imported
/// (heart rate and other extensions, waypoint names, …). `path` `-` is standard input.
pub fn import_noting(
    path: &Path,
    format: Option<Format>,
    options: &Options,
) -> Result<(Scene, Option<String>), Error> {
    options.check()?;
    let stdin = path.as_os_str() == "-";
    let name = match stdin {
        true => "standard input".to_string(),
        false => path.display().to_string(),
    };
    let Some(format) = format.or_else(|| Format::of_path(path)) else {
        return Err(Error::Usage(format!(
            "{name}: not a file import reads by its extension (.gpx, .gltf, .glb, .csv, \
             .geojson, .svg); name the format with --from"
        )));
    };
    options.check_for(format, &name)?;
    if options.camera.is_some() && format != Format::Gltf {
        return Err(Error::Usage(format!(
            "{name}: --camera picks a camera of a glTF file; a {} file has none",
            format.name().to_ascii_uppercase()
        )));
    }
    guard::catch(&name, format.label(), || {
        read_format(path, &name, format, options)
    })
}

/// [`import_noting`] of a file whose format is known, without the guard.
fn read_format(
    path: &Path,
    name: &str,
    format: Format,
    options: &Options,
) -> Result<(Scene, Option<String>), Error> {
    let stdin = path.as_os_str() == "-";
    let read_err = |source| Error::Read {
        path: name.to_string(),
        source,
    };
    // `-` is standard input, read as the file would be (whole, or streamed for CSV).
    let bytes = || match stdin {
        true => {
            let mut b = Vec::new();
            std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut b).map(|_| b)
        }
        false => std::fs::read(path),
    };
    match format {
        Format::Gpx => {
            let text = xml_text(bytes().map_err(read_err)?, name, "GPX")?;
            gpx::read(&text, name, options)
        }
        Format::Gltf if stdin => Err(Error::Usage(
            "a glTF file is read by its path (its buffers lie beside it), not from standard \
             input"
                .into(),
        )),
        Format::Gltf => gltf::read(path, options),
        // A table is read twice (counts, then points): standard input is held whole.
        Format::Csv if stdin => {
            let bytes = bytes().map_err(read_err)?;
            csv::read(std::io::Cursor::new(bytes), name, options)
        }
        Format::Csv => {
            let file = std::fs::File::open(path).map_err(read_err)?;
            csv::read(file, name, options)
        }
        Format::Geojson => {
            let text = String::from_utf8(bytes().map_err(read_err)?).map_err(|_| {
                read_err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    "stream did not contain valid UTF-8",
                ))
            })?;
            geojson::read(&text, name, options)
        }
        Format::Svg => {
            let text = xml_text(bytes().map_err(read_err)?, name, "SVG")?;
            let drawing = svg::read(&text, name, options)?;
            Ok((drawing.scene, drawing.warning))
        }
    }
}

/// What a kind needs beyond points, where imported point data cannot make it: Hermite's
/// tangents, and the derivatives the points of `quadratic-derivatives` stand for.
fn needs_more_than_points(kind: KindName) -> Option<&'static str> {
    match kind {
        KindName::Hermite => Some("a tangent at every point"),
        KindName::QuadraticDerivatives => Some("first and second derivatives beside its positions"),
        _ => None,
    }
}

/// The text of an XML file (GPX, SVG): UTF-8 (its byte order mark dropped) or UTF-16 with a
/// byte order mark, decoded; a gzip stream (`.svgz`) or other bytes refused by what they are.
pub(crate) fn xml_text(bytes: Vec<u8>, path: &str, format: &'static str) -> Result<String, Error> {
    let syntax = |why: &str| {
        Error::from(ImportError::Syntax {
            path: path.to_string(),
            format,
            why: why.to_string(),
        })
    };
    let utf16 = |be: bool| {
        let units = bytes[2..]
            .chunks(2)
            .map(|c| match (be, c) {
                (_, [_]) => None,
                (true, [a, b]) => Some(u16::from_be_bytes([*a, *b])),
                (false, [a, b]) => Some(u16::from_le_bytes([*a, *b])),
                _ => None,
            })
            .collect::<Option<Vec<u16>>>();
        units
            .and_then(|u| String::from_utf16(&u).ok())
            .ok_or_else(|| syntax("UTF-16 (by its byte order mark) that does not decode"))
    };
    match bytes.as_slice() {
        [0x1f, 0x8b, ..] => Err(syntax(
            "a gzip-compressed file (svgz): it is not read; gunzip it first",
        )),
        [0xfe, 0xff, ..] => utf16(true),
        [0xff, 0xfe, ..] => utf16(false),
        _ => {
            let start = if bytes.starts_with(&[0xef, 0xbb, 0xbf]) {
                3
            } else {
                0
            };
            match std::str::from_utf8(&bytes[start..]) {
                Ok(s) => Ok(s.to_string()),
                Err(e) => {
                    let at = start + e.valid_up_to();
                    let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
                    Err(syntax(&format!(
                        "byte {at} (line {line}) is not UTF-8 (XML without a byte order mark \
                         is read as UTF-8; convert the file with iconv)"
                    )))
                }
            }
        }
    }
}

/// Longest name of a curve in the legend: a scene's label limit ([`crate::scene::MAX_TEXT`]).
const MAX_LABEL: usize = crate::scene::MAX_TEXT;

/// A name from a file as a legend label the scene accepts: runs of white space (newlines,
/// tabs) as one space, other control characters removed, trimmed, and cut to [`MAX_LABEL`]
/// characters ending in `…`. `Ok(None)` when nothing is left; `Err(why)` when a character is
/// left that the legend cannot draw (a script or emoji outside the bundled font, a
/// right-to-left script, a combining mark: [`crate::text::undrawable`]).
pub(crate) fn drawable_label(raw: &str) -> Result<Option<String>, String> {
    let mut s = String::with_capacity(raw.len());
    for word in raw.split(char::is_whitespace).filter(|w| !w.is_empty()) {
        if !s.is_empty() {
            s.push(' ');
        }
        s.extend(word.chars().filter(|c| !c.is_control()));
    }
    let s = s.trim();
    if s.is_empty() {
        return Ok(None);
    }
    if let Some(why) = crate::text::undrawable(s) {
        return Err(why);
    }
    match s.char_indices().nth(MAX_LABEL - 1) {
        Some((cut, _)) if s.chars().count() > MAX_LABEL => {
            Ok(Some(format!("{}…", s[..cut].trim_end())))
        }
        _ => Ok(Some(s.to_string())),
    }
}

/// The labels of one file's curves through [`drawable_label`], and what became of the ones
/// that changed, for the file's warning line.
#[derive(Debug, Default)]
pub(crate) struct Labels {
    /// Records whose name was left out, with why (the first few).
    left_out: Vec<(String, String)>,
    /// How many names were left out.
    dropped: usize,
    /// How many were made one line or shortened.
    changed: usize,
}

impl Labels {
    /// Records shown by name in the warning; the rest are counted.
    const SHOWN: usize = 3;

    /// The label of `record` (`track 2`, `feature 5`: the file's own words) named `raw`:
    /// drawable as it is, made so, or `None` (counted for [`Labels::note`]).
    pub(crate) fn label(&mut self, record: impl FnOnce() -> String, raw: &str) -> Option<String> {
        match drawable_label(raw) {
            Ok(l) => {
                if l.as_deref().is_some_and(|l| l != raw.trim()) {
                    self.changed += 1;
                }
                l
            }
            Err(why) => {
                self.dropped += 1;
                if self.left_out.len() < Self::SHOWN {
                    self.left_out.push((record(), why));
                }
                None
            }
        }
    }

    /// The warning's clause (`names the legend cannot draw left out: track 2 (U+6771 is …)`),
    /// `None` when every name was kept as it is.
    pub(crate) fn note(&self) -> Option<String> {
        let mut parts = Vec::new();
        if self.dropped > 0 {
            let mut named: Vec<String> = self
                .left_out
                .iter()
                .map(|(r, why)| format!("{r} ({why})"))
                .collect();
            if self.dropped > named.len() {
                named.push(format!("{} more", self.dropped - named.len()));
            }
            parts.push(format!(
                "names the legend cannot draw left out (the curves kept): {}",
                named.join(", ")
            ));
        }
        if self.changed > 0 {
            parts.push(format!(
                "{} name{} made one line of at most {MAX_LABEL} characters",
                self.changed,
                if self.changed == 1 { "" } else { "s" }
            ));
        }
        (!parts.is_empty()).then(|| parts.join("; "))
    }
}

/// Times of the points of a run where some have one: each untimed point between two timed ones
/// gets the time linear in the distance along the run between them,
/// `t_j = t_a + (t_b − t_a)·(s_j − s_a)/(s_b − s_a)` (`s` the cumulative chord length; evenly
/// spaced in index where `s_b = s_a`). Untimed points before the first or after the last
/// timed point are an error (`Err(index)`): there is nothing to interpolate between.
pub fn fill_times(points: &[Coords], times: &[Option<f64>]) -> Result<Vec<f64>, usize> {
    let mut s = Vec::with_capacity(points.len());
    let mut total = 0.0;
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            total += distance(&points[i - 1], p);
        }
        s.push(total);
    }
    let timed: Vec<usize> = (0..times.len()).filter(|&i| times[i].is_some()).collect();
    let (Some(&first), Some(&last)) = (timed.first(), timed.last()) else {
        return Err(0);
    };
    if first > 0 {
        return Err(0);
    }
    if last + 1 < times.len() {
        return Err(last + 1);
    }
    let mut out: Vec<f64> = times.iter().map(|t| t.unwrap_or(0.0)).collect();
    for w in timed.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (ta, tb) = (out[a], out[b]);
        for j in a + 1..b {
            let x = if s[b] > s[a] {
                (s[j] - s[a]) / (s[b] - s[a])
            } else {
                (j - a) as f64 / (b - a) as f64
            };
            out[j] = ta + (tb - ta) * x;
        }
    }
    Ok(out)
}

/// The Euclidean distance of two points of 2 or 3 coordinates.
pub(crate) fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The first index where `times` does not increase, with a sentence for the error.
pub fn not_increasing(times: &[f64]) -> Option<(usize, String)> {
    (1..times.len())
        .find(|&i| times[i] <= times[i - 1])
        .map(|i| {
            (
                i,
                format!(
                    "its time {} s is not after the previous point's {} s (times must increase \
                 along a curve; --no-times imports the geometry alone)",
                    times[i],
                    times[i - 1]
                ),
            )
        })
}

/// An [`ImportError::At`].
pub(crate) fn at(path: &str, place: impl Into<String>, why: impl Into<String>) -> Error {
    Error::Import(ImportError::At {
        path: path.to_string(),
        place: place.into(),
        why: why.into(),
    })
}
