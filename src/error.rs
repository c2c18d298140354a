//! Typed errors. [`SceneError`] is bad input (the CLI exits 2); [`Error::Gpu`] and friends are
//! runtime failures (exit 3).

use crate::display::Num;
use crate::kind::{Ends, KindName};
use thiserror::Error;

/// Something wrong with a scene or a curve: the user's input, never the machine.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SceneError {
    /// The JSON did not parse or did not match the format.
    #[error("scene JSON, line {line} column {column}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// serde's description (names unknown fields and lists valid kinds).
        message: String,
    },
    /// A scene file whose top level is not a JSON object.
    #[error("the scene must be a JSON object with a `curves` array, not {found}")]
    NotAnObject {
        /// What the top level is ("an array", "a string", …).
        found: &'static str,
    },
    /// A point or tangent with other than 2 or 3 coordinates.
    #[error("curve {curve}: {what} {index} has {len} coordinates; expected 2 or 3")]
    Dimension {
        /// Curve index.
        curve: usize,
        /// "point" or "tangent".
        what: &'static str,
        /// Index within the curve.
        index: usize,
        /// Coordinates given.
        len: usize,
    },
    /// NaN or infinity in a coordinate or parameter.
    #[error("curve {curve}: {} is not finite", place(.what, *.index))]
    NotFinite {
        /// Curve index.
        curve: usize,
        /// What holds the value.
        what: &'static str,
        /// Index within the curve.
        index: usize,
    },
    /// A value too large for the GPU's f32 arithmetic.
    #[error("curve {curve}: {} is {}, beyond ±{max:e} (the GPU computes in f32)", place(.what, *.index), Num(*.value))]
    OutOfRange {
        /// Curve index.
        curve: usize,
        /// What holds the value.
        what: &'static str,
        /// Index within the curve (of a list: points, tangents, times, tcb).
        index: usize,
        /// The value given.
        value: f64,
        /// Largest magnitude accepted.
        max: f64,
    },
    /// Fewer points than the kind needs for one segment.
    #[error("curve {curve}: {kind} with ends '{}' needs at least {need} points, got {points}", ends.as_str())]
    TooFewPoints {
        /// Curve index.
        curve: usize,
        /// Kind.
        kind: KindName,
        /// End condition.
        ends: Ends,
        /// Points given.
        points: usize,
        /// Points needed.
        need: usize,
    },
    /// A point count that does not fit the kind's chain (Bézier 3k+1, quadratic 2k+1, …).
    #[error("curve {curve}: {kind} needs {form} points, got {points}")]
    PointPattern {
        /// Curve index.
        curve: usize,
        /// Kind.
        kind: KindName,
        /// Points given.
        points: usize,
        /// The form of the count, e.g. "3k+1".
        form: &'static str,
    },
    /// More points than the kind accepts.
    #[error("curve {curve}: {kind} takes at most {max} points, got {points}")]
    TooManyPoints {
        /// Curve index.
        curve: usize,
        /// Kind.
        kind: KindName,
        /// Points given.
        points: usize,
        /// Most accepted.
        max: usize,
    },
    /// A per-point list of the wrong length.
    #[error("curve {curve}: `{field}` needs {need} entries, got {given}")]
    Count {
        /// Curve index.
        curve: usize,
        /// Field name.
        field: &'static str,
        /// Entries given.
        given: usize,
        /// Entries needed.
        need: usize,
    },
    /// Two fields that exclude each other.
    #[error("curve {curve}: `{a}` cannot be combined with {b}")]
    Conflict {
        /// Curve index.
        curve: usize,
        /// One field.
        a: &'static str,
        /// The other.
        b: &'static str,
    },
    /// Keyframe times that do not increase.
    #[error("curve {curve}: times must be strictly increasing, but times[{index}] = {} is not above times[{}] = {}", Num(*.value), index - 1, Num(*.previous))]
    TimesNotIncreasing {
        /// Curve index.
        curve: usize,
        /// First offending index.
        index: usize,
        /// Its time.
        value: f64,
        /// The time before it.
        previous: f64,
    },
    /// `ends: clamped` without both end tangents.
    #[error("curve {curve}: ends 'clamped' needs `start_tangent` and `end_tangent`")]
    MissingEndTangents {
        /// Curve index.
        curve: usize,
    },
    /// End tangents given without `ends: clamped`.
    #[error("curve {curve}: `start_tangent`/`end_tangent` need kind natural with ends 'clamped'")]
    EndTangentsNeedClamped {
        /// Curve index.
        curve: usize,
    },
    /// A `tolerance` that is not a number of at least the minimum.
    #[error("curve {curve}: tolerance must be a number of at least {min} pixels, got {}", Num(*.value))]
    Tolerance {
        /// Curve index.
        curve: usize,
        /// Value given.
        value: f64,
        /// Smallest accepted.
        min: f64,
    },
    /// A `frame_step` that is not a positive number.
    #[error("curve {curve}: frame_step must be a positive number, got {}", Num(*.value))]
    FrameStep {
        /// Curve index.
        curve: usize,
        /// Value given.
        value: f64,
    },
    /// A `frame_step` so small that the curve would produce too many vertices.
    #[error(
        "curve {curve}: frame_step gives {frames:.0} frames per {per}, more than the {max} allowed per {per}"
    )]
    TooManyFrames {
        /// Curve index.
        curve: usize,
        /// Frames it would produce (in its longest segment, or in all).
        frames: f64,
        /// Most allowed.
        max: f64,
        /// What the limit counts: `"segment"` or `"curve"`.
        per: &'static str,
    },
    /// Hermite tangents do not pair up with the points.
    #[error("curve {curve}: hermite needs one tangent per point: {tangents} tangents for {points} points")]
    TangentCount {
        /// Curve index.
        curve: usize,
        /// Tangents given.
        tangents: usize,
        /// Points given.
        points: usize,
    },
    /// Hermite without tangents.
    #[error("curve {curve}: hermite needs `tangents`, one per point")]
    MissingTangents {
        /// Curve index.
        curve: usize,
    },
    /// A field that the kind does not read (so it would be silently ignored).
    #[error("curve {curve}: `{field}` does not apply to kind {kind}")]
    FieldNotForKind {
        /// Curve index.
        curve: usize,
        /// Field name.
        field: &'static str,
        /// Kind.
        kind: KindName,
    },
    /// An `alpha` outside `[0, 1]` (or not a number).
    #[error("curve {curve}: alpha must be a number in [0, 1] (0 uniform, 0.5 centripetal, 1 chordal), got {}", Num(*.value))]
    Alpha {
        /// Curve index.
        curve: usize,
        /// Value given.
        value: f64,
    },
    /// `alpha` on a kind whose tangents do not come from knot spacings.
    #[error("curve {curve}: `alpha` does not apply to kind {kind}, which has no knot spacing (alpha sets the knot intervals |p_{{j+1}} − p_j|^α of catmull-rom, cardinal and kochanek-bartels)")]
    AlphaNotForKind {
        /// Curve index.
        curve: usize,
        /// Kind.
        kind: KindName,
    },
    /// A NURBS degree other than 1, 2 or 3.
    #[error("curve {curve}: degree must be 1, 2 or 3 (each knot span is evaluated as a cubic segment), got {value}")]
    Degree {
        /// Curve index.
        curve: usize,
        /// Value given.
        value: u32,
    },
    /// Fewer NURBS points than the degree needs.
    #[error("curve {curve}: a degree-{degree} nurbs curve needs at least {} points (degree + 1), got {points}", degree + 1)]
    PointsForDegree {
        /// Curve index.
        curve: usize,
        /// Degree.
        degree: usize,
        /// Points given.
        points: usize,
    },
    /// A knot vector of the wrong length for the points and degree.
    #[error("curve {curve}: a degree-{degree} nurbs curve of {points} points takes {need}, got {given} knots")]
    KnotCount {
        /// Curve index.
        curve: usize,
        /// Degree.
        degree: usize,
        /// Points.
        points: usize,
        /// Knots given.
        given: usize,
        /// The lengths accepted, in words.
        need: String,
    },
    /// A knot below the one before it.
    #[error("curve {curve}: knots must not decrease, but knots[{index}] = {value} is below knots[{}] = {previous}", index - 1)]
    KnotsDescending {
        /// Curve index.
        curve: usize,
        /// First offending index.
        index: usize,
        /// Its knot.
        value: f64,
        /// The knot before it.
        previous: f64,
    },
    /// A knot repeated more often than a curve of the degree allows.
    #[error("curve {curve}: knot {value} appears {times} times from knots[{index}]; a degree-{degree} curve allows a multiplicity of at most {max} (degree + 1 at the ends of its domain, degree inside it, where degree + 1 would break the curve in two)")]
    KnotMultiplicity {
        /// Curve index.
        curve: usize,
        /// Index of its first copy.
        index: usize,
        /// The knot.
        value: f64,
        /// How often it appears.
        times: usize,
        /// Degree.
        degree: usize,
        /// The most it may appear there.
        max: usize,
    },
    /// Knots whose domain `[τ_k, τ_m]` has no length.
    #[error("curve {curve}: the knots leave the curve no span: its domain runs from knots[{first}] to knots[{last}], both {value}")]
    EmptyDomain {
        /// Curve index.
        curve: usize,
        /// Index of the domain's first knot.
        first: usize,
        /// Index of its last.
        last: usize,
        /// The knot value.
        value: f64,
    },
    /// A weight that is not a finite number above zero.
    #[error("curve {curve}: weights must be finite and > 0, but weights[{index}] = {value}")]
    Weight {
        /// Curve index.
        curve: usize,
        /// Offending index.
        index: usize,
        /// Its weight.
        value: f64,
    },
    /// Weights too far apart for f32 evaluation.
    #[error("curve {curve}: the largest weight is {ratio:e} times the smallest; at most {max:e} is supported (the GPU divides by w in f32)")]
    WeightRatio {
        /// Curve index.
        curve: usize,
        /// Largest over smallest weight.
        ratio: f64,
        /// The limit.
        max: f64,
    },
    /// An end condition the kind does not have.
    #[error("curve {curve}: ends '{}' does not apply to kind {kind} (valid: {valid})", ends.as_str())]
    EndsNotForKind {
        /// Curve index.
        curve: usize,
        /// End condition.
        ends: Ends,
        /// Kind.
        kind: KindName,
        /// The kind's end conditions.
        valid: String,
    },
    /// `samples_per_segment` out of range.
    #[error("curve {curve}: samples_per_segment must be in 1..={max}, got {value}")]
    Samples {
        /// Curve index.
        curve: usize,
        /// Value given.
        value: u32,
        /// Largest accepted.
        max: u32,
    },
    /// More samples than one GPU invocation can write in this mode.
    #[error("curve {curve}: samples_per_segment must be at most {max} for {mode}, got {value}")]
    SamplesForMode {
        /// Curve index.
        curve: usize,
        /// Value given.
        value: u32,
        /// Largest accepted.
        max: u32,
        /// The mode that limits it.
        mode: &'static str,
    },
    /// A curve whose points lie farther from its own origin than f32 evaluation allows.
    #[error("curve {curve}: its points span {extent:e} around their centre, more than the {max:e} that f32 evaluation holds (coordinates may be anywhere; the curve's own size is what is bounded)")]
    TooWide {
        /// Curve index.
        curve: usize,
        /// Largest offset of a point coordinate from the curve's origin.
        extent: f64,
        /// Most allowed (`scene::MAX_COORDINATE`).
        max: f64,
    },
    /// A colour that does not parse.
    #[error("{place}: bad colour: {why}")]
    Color {
        /// Where the colour was.
        place: String,
        /// What is wrong.
        why: String,
    },
    /// Image width or height out of range.
    #[error("{name} must be in 1..={max}, got {value}")]
    ImageSize {
        /// "width" or "height".
        name: &'static str,
        /// Value given.
        value: u32,
        /// Largest accepted.
        max: u32,
    },
    /// A view rectangle that is empty or not finite.
    #[error("view must have finite min < max on both axes, got min [{}, {}] max [{}, {}]", Num(.min[0]), Num(.min[1]), Num(.max[0]), Num(.max[1]))]
    View {
        /// Given minimum.
        min: [f64; 2],
        /// Given maximum.
        max: [f64; 2],
    },
    /// A view whose extent on an axis maps to no finite, nonzero number of pixels per unit.
    #[error("view: the {axis} extent max − min = {} is too small or too large for the image (pixels per scene unit must be finite and above zero)", Num(*.size))]
    ViewScale {
        /// `x` or `y`.
        axis: &'static str,
        /// `max − min` on that axis.
        size: f64,
    },
    /// Consecutive times or knots closer than the curve's size allows: its derivatives per unit
    /// of them grow as `1/step` and `1/step²`.
    #[error("curve {curve}: {field}[{index}] − {field}[{}] = {} is too small a step for a curve {} across; steps must be at least {} (derivatives grow as 1/step²)", index - 1, Num(*.step), Num(*.extent), Num(*.min))]
    StepTooSmall {
        /// Curve index.
        curve: usize,
        /// `times` or `knots`.
        field: &'static str,
        /// Index of the later value.
        index: usize,
        /// The step.
        step: f64,
        /// The curve's extent (the largest side of its points' box).
        extent: f64,
        /// The smallest step accepted.
        min: f64,
    },
    /// A tension, bias or continuity outside Kochanek–Bartels' range.
    #[error("curve {curve}: {}{part} is {}, outside [-{max}, {max}] (the range of tension, bias and continuity)", place(.what, *.index), Num(*.value))]
    TcbRange {
        /// Curve index.
        curve: usize,
        /// `tension`, `bias`, `continuity` or `tcb`.
        what: &'static str,
        /// Of a `tcb` triple: ` tension`, ` bias` or ` continuity`; else empty.
        part: &'static str,
        /// Point index (of `tcb`).
        index: usize,
        /// The value given.
        value: f64,
        /// Largest magnitude accepted.
        max: f64,
    },
    /// A style number out of its range (width, miter limit, marker size, speed range).
    #[error("curve {curve}: {field} must be {range}, got {}", Num(*.value))]
    StyleRange {
        /// Curve index.
        curve: usize,
        /// The field.
        field: &'static str,
        /// The accepted range, in words.
        range: String,
        /// Value given.
        value: f64,
    },
    /// A title or label that cannot be drawn as one line.
    #[error("{place}: {why}")]
    Text {
        /// `title` or `curves[i].label`.
        place: String,
        /// What is wrong.
        why: String,
    },
    /// A mover's facing that cannot turn it.
    #[error("curve {curve}: mover.facing: {why}")]
    Facing {
        /// Curve index.
        curve: usize,
        /// What is wrong.
        why: String,
    },
    /// A camera that cannot form a view.
    #[error("camera: {0}")]
    Camera(String),
    /// An MSAA sample count other than 1 or 4.
    #[error("msaa must be 1 or 4, got {0}")]
    Msaa(u32),
    /// An in-place update with curves of another shape (`Batch::update_curves`).
    #[error("update in place: {0}")]
    Shape(String),
    /// One curve needs more memory than one GPU buffer binding holds.
    #[error("curve {curve} alone needs {bytes} bytes of GPU buffer, more than one binding holds ({max})")]
    CurveTooLarge {
        /// Curve index.
        curve: usize,
        /// Bytes it needs.
        bytes: u64,
        /// The device's binding limit.
        max: u64,
    },
    /// The picture's strips and coverage (every pixel each curve covers, overlaps counted)
    /// would exceed their memory budget (`picture::MAX_PICTURE_BYTES`).
    #[error(
        "the picture would take about {} MB of coverage ({drawn} of {curves} curves drawn took \
         {} MB), above the budget of {} MB: the curves cover the image too many times over \
         (fewer, thinner or shorter curves, or a smaller image)",
        .estimate / 1_000_000, .bytes / 1_000_000, .budget / 1_000_000
    )]
    PictureTooLarge {
        /// Bytes the whole picture would take, extrapolated from the curves drawn.
        estimate: u64,
        /// Curves drawn when the budget was reached.
        drawn: usize,
        /// Curves in the scene.
        curves: usize,
        /// Bytes those took.
        bytes: u64,
        /// The budget.
        budget: u64,
    },
    /// The batch's output would exceed the memory budget.
    #[error("the batch would produce {vertices} vertices ({bytes} bytes), above the budget of {budget} bytes")]
    TooLarge {
        /// Vertices the batch would produce.
        vertices: u64,
        /// Bytes of vertex output.
        bytes: u64,
        /// The budget.
        budget: u64,
    },
}

/// A file of another tool (GPX, glTF, CSV, GeoJSON) that cannot become a scene: the user's
/// input, exit code 2. `path` is the file as named.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ImportError {
    /// The file does not parse as its format.
    #[error("{path}: not a valid {format} file: {why}")]
    Syntax {
        /// The file.
        path: String,
        /// "GPX", "glTF", "CSV", "GeoJSON".
        format: &'static str,
        /// The parser's reason.
        why: String,
    },
    /// Nothing in the file becomes a curve.
    #[error("{path}: {what}")]
    Empty {
        /// The file.
        path: String,
        /// What is missing, in words ("no track or route with two or more points").
        what: String,
    },
    /// A column the table needs is not in its header.
    #[error(
        "{path}: no column `{name}` for {role} (the header has: {found}); name it with --{flag}"
    )]
    MissingColumn {
        /// The file.
        path: String,
        /// x, y, z, t or id.
        role: &'static str,
        /// The name looked for (or the names, `x`/`lon`/…).
        name: String,
        /// The header's names.
        found: String,
        /// The flag that names it.
        flag: &'static str,
    },
    /// A latitude or longitude out of range (or not a number).
    #[error("{path}: {place}: {what} {}° is outside [{min}, {max}]", Num(*.value))]
    Degrees {
        /// The file.
        path: String,
        /// Where (row, feature, point).
        place: String,
        /// "latitude" or "longitude".
        what: &'static str,
        /// The value.
        value: f64,
        /// Smallest accepted.
        min: f64,
        /// Largest accepted.
        max: f64,
    },
    /// A parser of another project failed on the file (a panic caught by the import's last
    /// guard): this file's one error, so that the other files are still read.
    #[error("{path}: the {format} reader failed on this file: {why}")]
    ReaderFailed {
        /// The file.
        path: String,
        /// "GPX", "glTF", "CSV", "GeoJSON", "SVG".
        format: &'static str,
        /// The reader's message.
        why: String,
    },
    /// Anything else wrong at one place of the file: a value that is not a number, times
    /// that go back, a glTF channel whose counts do not match.
    #[error("{path}: {place}: {why}")]
    At {
        /// The file.
        path: String,
        /// Where, in the format's terms (`row 12, column lat`, `animations[0].channels[1]`).
        place: String,
        /// What is wrong.
        why: String,
    },
    /// A table whose points would take more memory than an import may hold, refused before
    /// they are read.
    #[error(
        "{path}: {rows} rows in {curves} curves would take about {:.1} MB, beyond the {:.1} \
         MB an import holds; split the file",
        *.bytes as f64 / 1e6,
        *.max as f64 / 1e6
    )]
    TooLarge {
        /// The file.
        path: String,
        /// Rows below the header.
        rows: u64,
        /// Curves they make.
        curves: u64,
        /// The estimate in bytes.
        bytes: u64,
        /// The bound in bytes.
        max: u64,
    },
}

/// Any failure of the library.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad input.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A file of another tool that cannot become a scene.
    #[error(transparent)]
    Import(#[from] ImportError),
    /// No adapter could be created.
    #[error("no GPU adapter found (tried: {tried}); on Debian/Ubuntu install lavapipe with `apt-get install mesa-vulkan-drivers`")]
    NoAdapter {
        /// What was tried.
        tried: String,
    },
    /// The device request, a submission or a readback failed.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// The caller's device lacks a feature, limit or capability a pipeline needs.
    #[error("the device lacks {missing}, which {needed_by} needs (ask for `StrokeRenderer::required_limits(&adapter)` and the other `required_*` in `request_device`)")]
    DeviceLacks {
        /// What is missing, with the value needed and the device's.
        missing: String,
        /// The pipeline that needs it.
        needed_by: &'static str,
    },
    /// Reading an input file (exit code 2: the user named it).
    #[error("reading {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Writing an output file.
    #[error("writing {path}: {source}")]
    Write {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// An in-place update with a batch of another shape.
    #[error("{0}")]
    BatchShape(String),
    /// Encoding the PNG.
    #[error("PNG encoding: {0}")]
    Image(String),
    /// Command-line options that cannot be honoured as given (exit code 2).
    #[error("{0}")]
    Usage(String),
    /// An input file that is not an image the build decodes (exit code 2).
    #[error("reading {path}: not a PNG image: {why}")]
    Decode {
        /// The file.
        path: String,
        /// The decoder's reason.
        why: String,
    },
    /// Two images that cannot be compared pixel by pixel (exit code 2).
    #[error("cannot compare: {0}")]
    ImageMismatch(String),
}

impl Error {
    /// Whether the error is the user's input (exit code 2) rather than the machine (exit code 3).
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Error::Scene(_)
                | Error::Import(_)
                | Error::Read { .. }
                | Error::Usage(_)
                | Error::Decode { .. }
                | Error::ImageMismatch(_)
        )
    }
}

/// `what` of an [`SceneError::OutOfRange`] with its index where it is one of a list
/// (`tangent 3`), alone where it is a single value (`tension`).
fn place(what: &str, index: usize) -> String {
    match what {
        "point" | "tangent" | "time" | "tcb" => format!("{what} {index}"),
        _ => what.to_string(),
    }
}
