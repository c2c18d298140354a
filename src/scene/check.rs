//! Every problem of a scene file at once, each with its place as a JSON path
//! (`curves[2].points[3][1]`): what `splinetess check` prints, and what [`Scene::from_json`] and
//! `Scene::validate` take their first error from (one code path).
//!
//! serde stops at the first error of a document, so the parser here reads the document into
//! borrowed raw values first and deserialises each top-level field and each curve on its own:
//! a bad curve does not hide the next. Within a curve each field is tried alone (beside
//! placeholders for the required `kind` and `points`), and within an array field each element,
//! so every field's first error is found. The curves that parse are then validated, each
//! reporting its geometry's first error, its colour's and its style's.
//!
//! ```
//! let text = r#"{"width": "big", "curves": [
//!     {"kind": "linear", "points": [[0, 0], [1, "a"]]},
//!     {"kind": "bspline", "points": [[0, 0], [1, 1]], "width": -1}]}"#;
//! let problems = splinetess::scene::check(text);
//! let paths: Vec<&str> = problems.iter().map(|p| p.path.as_str()).collect();
//! assert_eq!(paths, ["width", "curves[0].points[1][1]", "curves[1].points", "curves[1].width"]);
//! ```

use super::{CurveSpec, Scene};
use crate::error::SceneError;
use crate::scene::json::{json_error, parse_scene_json};
use serde::de::{DeserializeOwned, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use serde_json::value::RawValue;

/// Most problems reported for one field's array elements (each costs a parse of the array).
const MAX_PER_FIELD: usize = 16;

/// One problem of a scene: where it is and what it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// JSON path of the value at fault (`curves[2].points[3][1]`); empty for the whole file.
    pub path: String,
    /// The error, as [`Scene::from_json`] or `Scene::validate` would return it.
    pub error: SceneError,
}

impl std::fmt::Display for Problem {
    /// `PATH: message`, the message without the `curve N:` its path already says; syntax and
    /// type errors end with their line and column.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let SceneError::Json {
            line,
            column,
            message,
        } = &self.error
        {
            return write!(f, "{message} (line {line}, column {column})");
        }
        let text = self.error.to_string();
        let said = match &self.error {
            SceneError::Color { place, .. } if place.starts_with("curve ") => Some(place.clone()),
            e => curve_of(e).map(|c| format!("curve {c}")),
        };
        let text = match said {
            Some(s) => text
                .strip_prefix(&format!("{s}: "))
                .map(str::to_string)
                .unwrap_or(text),
            None => text,
        };
        match self.path.as_str() {
            "" => write!(f, "{text}"),
            p => {
                let text = text.strip_prefix(&format!("{p}: ")).unwrap_or(&text);
                // `curves[i].mover.facing: mover.facing: …` says its field once.
                let tail = p.split_once('.').map_or("", |(_, t)| t);
                let text = text.strip_prefix(&format!("{tail}: ")).unwrap_or(text);
                write!(f, "{p}: {text}")
            }
        }
    }
}

/// Every problem of the scene `text`, in the file's order for syntax and type errors, then in
/// validation order; empty for a valid scene.
pub fn check(text: &str) -> Vec<Problem> {
    match parse(text) {
        Ok(scene) => scene.to_model().err().unwrap_or_default(),
        Err(partial) => {
            let Partial {
                scene,
                indices,
                mut problems,
            } = *partial;
            if let Some(scene) = scene {
                if let Err(more) = scene.to_model_indexed(&indices) {
                    problems.extend(more);
                }
            }
            problems
        }
    }
}

/// What parsed of a scene with errors: the top-level fields and curves that parsed (`indices`
/// holds each parsed curve's index in the file), and the problems.
#[derive(Debug)]
pub(crate) struct Partial {
    pub scene: Option<Scene>,
    pub indices: Vec<usize>,
    pub problems: Vec<Problem>,
}

/// Parses `text`: the scene, or what parsed of it and every syntax and type error.
pub(crate) fn parse(text: &str) -> Result<Scene, Box<Partial>> {
    // A byte-order mark, as editors on Windows write: JSON allows a parser to ignore it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // The fast parse first; the field-by-field one only to explain a failure.
    let whole = match serde_json::from_str::<Scene>(text) {
        Ok(s) => return Ok(s),
        Err(e) => e,
    };
    let failed = |error: SceneError| {
        Box::new(Partial {
            scene: None,
            indices: vec![],
            problems: vec![Problem {
                path: String::new(),
                error,
            }],
        })
    };
    let src = Source::new(text);
    let fields = match serde_json::from_str::<Fields>(text) {
        Ok(f) => f.0,
        // Not an object, or not JSON: one error, the old way.
        Err(_) => return Err(failed(first_error::<Scene>(text, whole))),
    };
    let mut problems = Vec::new();
    let mut scene = Scene::default();
    let (mut indices, mut have_curves) = (Vec::new(), false);
    let mut top = Vec::new();
    for (key, raw) in &fields {
        if key != "curves" {
            top.push((key.as_str(), *raw));
            continue;
        }
        let Ok(curves) = serde_json::from_str::<Vec<&RawValue>>(raw.get()) else {
            // Not an array: the field's own type error below.
            top.push((key.as_str(), *raw));
            continue;
        };
        have_curves = true;
        for (i, c) in curves.iter().enumerate() {
            match parse_curve(&src, c, &format!("curves[{i}]")) {
                Ok(spec) => {
                    scene.curves.push(spec);
                    indices.push(i);
                }
                Err(p) => problems.extend(p),
            }
        }
    }
    // Each other top-level field alone, beside an empty `curves`.
    for (key, raw) in top {
        let mut doc = Doc::default();
        doc.lit(if key == "curves" {
            "{"
        } else {
            r#"{"curves":[],"#
        });
        doc.field(text, key, raw);
        doc.lit("}");
        match doc.parse::<Scene>(&src, "") {
            Ok(one) => merge_top(&mut scene, one),
            Err(p) => problems.push(p),
        }
    }
    if problems.is_empty() && have_curves {
        // Something only the whole object shows (a duplicate field): serde's error.
        problems.push(Problem {
            path: String::new(),
            error: first_error::<Scene>(text, whole),
        });
    } else if !fields.iter().any(|(k, _)| k == "curves") {
        // serde places a missing field at the end of its object.
        let missing = serde_json::from_str::<Scene>("{}").err();
        let mut error = missing.map_or_else(
            || first_error::<Scene>(text, whole),
            |e| json_error(&e, String::new()),
        );
        if let SceneError::Json { line, column, .. } = &mut error {
            (*line, *column) = src.line_column(text.trim_end().len());
        }
        problems.push(Problem {
            path: String::new(),
            error,
        });
    }
    sort(&mut problems);
    Err(Box::new(Partial {
        scene: Some(scene),
        indices,
        problems,
    }))
}

/// serde's error for the whole document, explained by [`parse_scene_json`].
fn first_error<T: DeserializeOwned>(text: &str, e: serde_json::Error) -> SceneError {
    let (line, column) = (e.line(), e.column());
    let error = match parse_scene_json::<T>(text) {
        Err(e) => e,
        Ok(_) => json_error(&e, String::new()),
    };
    name_expected(error, text, line, column)
}

/// serde_json says only "expected value" when a field whose value is a name (`kind`, `ends`,
/// `join`, …) holds a number, an array, a boolean or null. In a document that is valid JSON
/// that is what it means: say what the field holds, and that a name is expected.
fn name_expected(mut error: SceneError, doc: &str, line: usize, column: usize) -> SceneError {
    if let SceneError::Json { message, .. } = &mut error {
        let Some(head) = message.strip_suffix("expected value") else {
            return error;
        };
        if serde_json::from_str::<serde::de::IgnoredAny>(doc).is_err() {
            return error;
        }
        let at = offset_of(doc, line, column).saturating_sub(1);
        let found = doc[at..].trim_start_matches(|c: char| c.is_whitespace() || c == ':');
        let found = match found.chars().next() {
            Some('[') => "an array",
            Some('t' | 'f') => "a boolean",
            Some('n') => "null",
            Some('{') => "an object",
            _ => "a number",
        };
        *message = format!("{head}invalid type: {found}, expected a name (a string)");
    }
    error
}

/// Copies the top-level fields that `one` sets into `scene`.
fn merge_top(scene: &mut Scene, one: Scene) {
    let Scene {
        schema,
        width,
        height,
        background,
        view,
        camera,
        msaa,
        antialias,
        title,
        curves: _,
    } = one;
    scene.schema = schema.or(scene.schema.take());
    scene.width = width.or(scene.width);
    scene.height = height.or(scene.height);
    scene.background = background.or(scene.background.take());
    scene.view = view.or(scene.view);
    scene.camera = camera.or(scene.camera);
    scene.msaa = msaa.or(scene.msaa);
    scene.antialias = antialias.or(scene.antialias);
    scene.title = title.or(scene.title.take());
}

/// Syntax and type errors by their place in the file.
fn sort(problems: &mut [Problem]) {
    problems.sort_by_key(|p| match p.error {
        SceneError::Json { line, column, .. } => (line, column),
        _ => (usize::MAX, 0),
    });
}

/// One curve, or its first error of each field.
fn parse_curve(src: &Source, raw: &RawValue, path: &str) -> Result<CurveSpec, Vec<Problem>> {
    let whole = {
        let mut doc = Doc::default();
        doc.raw(src.text, raw);
        doc.parse::<CurveSpec>(src, path)
    };
    let whole = match whole {
        Ok(c) => return Ok(c),
        Err(p) => p,
    };
    let Ok(fields) = serde_json::from_str::<Fields>(raw.get()) else {
        return Err(vec![whole]);
    };
    let mut problems = Vec::new();
    for (key, value) in &fields.0 {
        problems.extend(field_problems(src, path, key, value));
    }
    if problems.is_empty() {
        // A missing `kind` or `points`, a duplicate field.
        problems.push(whole);
    }
    Err(problems)
}

/// The errors of one field of a curve: tried alone beside placeholder `kind` and `points`; an
/// array field element by element, dropping each bad element and trying again.
fn field_problems(src: &Source, path: &str, key: &str, value: &RawValue) -> Vec<Problem> {
    let build = |elements: Option<&[&RawValue]>| {
        let mut doc = Doc::default();
        doc.lit("{");
        if key != "kind" {
            doc.lit(r#""kind":"linear","#);
        }
        if key != "points" {
            doc.lit(r#""points":[],"#);
        }
        match elements {
            None => doc.field(src.text, key, value),
            Some(list) => {
                doc.lit(&serde_json::to_string(key).unwrap_or_default());
                doc.lit(":[");
                for (i, e) in list.iter().enumerate() {
                    if i > 0 {
                        doc.lit(",");
                    }
                    doc.raw(src.text, e);
                }
                doc.lit("]");
            }
        }
        doc.lit("}");
        doc
    };
    let first = match build(None).parse::<CurveSpec>(src, path) {
        Ok(_) => return vec![],
        Err(p) => p,
    };
    let Ok(mut elements) = serde_json::from_str::<Vec<&RawValue>>(value.get()) else {
        return vec![first];
    };
    let mut index: Vec<usize> = (0..elements.len()).collect();
    let mut found = Vec::new();
    let prefix = format!("{}[", join(path, key));
    while found.len() < MAX_PER_FIELD {
        let p = match build(Some(&elements)).parse::<CurveSpec>(src, path) {
            Ok(_) => break,
            Err(p) => p,
        };
        // `key[j]…`: element j of what is left, element index[j] of the file.
        let at = p.path.strip_prefix(&prefix).and_then(|rest| {
            let (j, tail) = rest.split_once(']')?;
            let j: usize = j.parse().ok()?;
            (j < elements.len()).then(|| (j, tail.to_string()))
        });
        let Some((j, tail)) = at else {
            // About the array itself (its length): only when no element was at fault.
            if found.is_empty() {
                found.push(first.clone());
            }
            break;
        };
        found.push(renumber(p, &prefix, j, index[j], &tail));
        elements.remove(j);
        index.remove(j);
    }
    if found.is_empty() {
        found.push(first);
    }
    found
}

/// A problem found at element `j` of a shortened array, named by its index `file` in the file.
fn renumber(mut p: Problem, prefix: &str, j: usize, file: usize, tail: &str) -> Problem {
    let (from, to) = (format!("{prefix}{j}]"), format!("{prefix}{file}]"));
    p.path = format!("{to}{tail}");
    if let SceneError::Json { message, .. } = &mut p.error {
        if let Some(rest) = message.strip_prefix(&from) {
            *message = format!("{to}{rest}");
        }
    }
    p
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// A JSON document assembled from literal text and pieces of the scene file, which maps an
/// error's position back into the file.
#[derive(Default)]
struct Doc {
    text: String,
    /// (offset here, offset in the file, length) of each piece of the file.
    pieces: Vec<(usize, usize, usize)>,
}

impl Doc {
    fn lit(&mut self, s: &str) {
        self.text.push_str(s);
    }

    /// A value of the file (a slice of `file`, as every raw value here is).
    fn raw(&mut self, file: &str, value: &RawValue) {
        let s = value.get();
        let at = (s.as_ptr() as usize).saturating_sub(file.as_ptr() as usize);
        self.pieces.push((self.text.len(), at, s.len()));
        self.text.push_str(s);
    }

    fn field(&mut self, file: &str, key: &str, value: &RawValue) {
        self.lit(&serde_json::to_string(key).unwrap_or_default());
        self.lit(":");
        self.raw(file, value);
    }

    /// Deserialises the document; an error carries its path below `path` and its line and
    /// column in the file.
    fn parse<T: DeserializeOwned>(&self, file: &Source, path: &str) -> Result<T, Problem> {
        let mut de = serde_json::Deserializer::from_str(&self.text);
        let (inner, e) = match serde_path_to_error::deserialize::<_, T>(&mut de) {
            Ok(v) => return Ok(v),
            Err(pe) => (pe.path().to_string(), pe.into_inner()),
        };
        let inner = if inner == "." { String::new() } else { inner };
        let full = match (path.is_empty(), inner.is_empty()) {
            (_, true) => path.to_string(),
            (true, false) => inner,
            (false, false) if inner.starts_with('[') => format!("{path}{inner}"),
            (false, false) => format!("{path}.{inner}"),
        };
        let mut error = name_expected(
            json_error(&e, full.clone()),
            &self.text,
            e.line(),
            e.column(),
        );
        if let SceneError::Json { line, column, .. } = &mut error {
            let at = self.file_offset(offset_of(&self.text, e.line(), e.column()));
            (*line, *column) = file.line_column(at);
        }
        Err(Problem { path: full, error })
    }

    /// The file's offset of offset `at` here: inside a piece, its place there; elsewhere the
    /// start of the nearest piece before it (the value the literal text stands around).
    fn file_offset(&self, at: usize) -> usize {
        let mut best = self.pieces.first().map_or(0, |p| p.1);
        for &(here, there, len) in &self.pieces {
            if at >= here && at <= here + len {
                return there + (at - here);
            }
            if at > here + len {
                best = there + len;
            }
        }
        best
    }
}

/// The byte offset of 1-based `line` and `column` (serde_json's position) in `text`.
fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    (start + column.saturating_sub(1)).min(text.len())
}

/// The scene file with the byte offset of each line's start, found once: every problem's line
/// and column is then a binary search, so a file of many bad curves is checked in linear time.
struct Source<'a> {
    text: &'a str,
    line_starts: Vec<usize>,
}

impl<'a> Source<'a> {
    fn new(text: &'a str) -> Source<'a> {
        let breaks = text.bytes().enumerate().filter(|&(_, b)| b == b'\n');
        let line_starts = std::iter::once(0)
            .chain(breaks.map(|(i, _)| i + 1))
            .collect();
        Source { text, line_starts }
    }

    /// The 1-based line and column of byte offset `at`, as serde_json counts them.
    fn line_column(&self, at: usize) -> (usize, usize) {
        let at = at.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= at);
        (line, at - self.line_starts[line - 1] + 1)
    }
}

/// An object's fields in the file's order, each value a slice of the file.
struct Fields<'a>(Vec<(String, &'a RawValue)>);

impl<'de: 'a, 'a> Deserialize<'de> for Fields<'a> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<'a>(std::marker::PhantomData<&'a ()>);
        impl<'de: 'a, 'a> Visitor<'de> for V<'a> {
            type Value = Fields<'a>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Fields<'a>, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = map.next_entry::<String, &'a RawValue>()? {
                    out.push(entry);
                }
                Ok(Fields(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

/// The curve an error names, if any.
fn curve_of(e: &SceneError) -> Option<usize> {
    use SceneError::*;
    match e {
        Dimension { curve, .. }
        | NotFinite { curve, .. }
        | OutOfRange { curve, .. }
        | TooFewPoints { curve, .. }
        | PointPattern { curve, .. }
        | TooManyPoints { curve, .. }
        | Count { curve, .. }
        | Conflict { curve, .. }
        | TimesNotIncreasing { curve, .. }
        | MissingEndTangents { curve }
        | EndTangentsNeedClamped { curve }
        | Tolerance { curve, .. }
        | FrameStep { curve, .. }
        | TooManyFrames { curve, .. }
        | TangentCount { curve, .. }
        | MissingTangents { curve }
        | FieldNotForKind { curve, .. }
        | Alpha { curve, .. }
        | AlphaNotForKind { curve, .. }
        | Degree { curve, .. }
        | PointsForDegree { curve, .. }
        | KnotCount { curve, .. }
        | KnotsDescending { curve, .. }
        | KnotMultiplicity { curve, .. }
        | EmptyDomain { curve, .. }
        | Weight { curve, .. }
        | WeightRatio { curve, .. }
        | EndsNotForKind { curve, .. }
        | Samples { curve, .. }
        | SamplesForMode { curve, .. }
        | TooWide { curve, .. }
        | StyleRange { curve, .. }
        | StepTooSmall { curve, .. }
        | TcbRange { curve, .. }
        | Facing { curve, .. }
        | CurveTooLarge { curve, .. } => Some(*curve),
        _ => None,
    }
}

/// The JSON path of what a validation error is about.
pub fn path_of(e: &SceneError) -> String {
    use SceneError::*;
    let field = |name: &str| {
        // "spacing \"arc-length\"" names the field `spacing`.
        let name = name.split([' ', '/']).next().unwrap_or(name);
        curve_of(e).map_or(name.to_string(), |c| format!("curves[{c}].{name}"))
    };
    fn plural(what: &str) -> &str {
        match what {
            "point" => "points",
            "tangent" => "tangents",
            "time" => "times",
            "knot" => "knots",
            "weight" => "weights",
            other => other,
        }
    }
    match e {
        Dimension { what, index, .. }
        | NotFinite { what, index, .. }
        | OutOfRange { what, index, .. }
        | TcbRange { what, index, .. } => match *what {
            "point" | "tangent" | "time" | "tcb" | "knot" | "weight" => {
                format!("{}[{index}]", field(plural(what)))
            }
            other => field(other),
        },
        TooFewPoints { .. } | PointPattern { .. } | TooManyPoints { .. } => field("points"),
        TooWide { .. } => field("points"),
        Count { field: f, .. } => field(f),
        Conflict { a, .. } => field(a),
        TimesNotIncreasing { index, .. } => format!("{}[{index}]", field("times")),
        MissingEndTangents { .. } => field("ends"),
        EndTangentsNeedClamped { .. } => field("start_tangent"),
        Tolerance { .. } => field("tolerance"),
        FrameStep { .. } | TooManyFrames { .. } => field("frame_step"),
        TangentCount { .. } => field("tangents"),
        MissingTangents { curve } => format!("curves[{curve}]"),
        FieldNotForKind { field: f, .. } => field(f),
        Alpha { .. } | AlphaNotForKind { .. } => field("alpha"),
        Degree { .. } => field("degree"),
        PointsForDegree { .. } => field("points"),
        KnotCount { .. } => field("knots"),
        KnotsDescending { index, .. } | KnotMultiplicity { index, .. } => {
            format!("{}[{index}]", field("knots"))
        }
        EmptyDomain { first, .. } => format!("{}[{first}]", field("knots")),
        Weight { index, .. } => format!("{}[{index}]", field("weights")),
        WeightRatio { .. } => field("weights"),
        EndsNotForKind { .. } => field("ends"),
        Samples { .. } | SamplesForMode { .. } => field("samples_per_segment"),
        StyleRange { field: f, .. } => field(f),
        CurveTooLarge { curve, .. } => format!("curves[{curve}]"),
        Color { place, .. } => match place.strip_prefix("curve ") {
            Some(rest) => match rest.split_once(' ') {
                Some((c, f)) => format!("curves[{c}].{f}"),
                None => format!("curves[{rest}].color"),
            },
            None => place.clone(),
        },
        ImageSize { name, .. } => name.to_string(),
        View { .. } | ViewScale { .. } => "view".into(),
        StepTooSmall {
            field: f, index, ..
        } => format!("{}[{index}]", field(f)),
        Camera(_) => "camera".into(),
        Facing { curve, .. } => format!("curves[{curve}].mover.facing"),
        Msaa(_) => "msaa".into(),
        Text { place, .. } => place.clone(),
        _ => String::new(),
    }
}
