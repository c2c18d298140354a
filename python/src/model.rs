//! Curves and scenes as the library holds them: a curve's scene-format fields ([`CurveData`]),
//! a validated scene ([`SceneData`]), scene JSON in and out, and the importers' files.

use crate::{bad, py_err};
use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use splinetess::anim::{GpuMotions, Motion};
use splinetess::import::{self, Columns, Options};
use splinetess::scene::{Coords, CurveSpec, Model};
use splinetess::{Error, KindName, Scene, SceneError, ValidScene};
use std::path::PathBuf;
use std::sync::OnceLock;

/// One curve as a scene file writes it, checked: every field valid on its own (points finite,
/// counts that fit the kind, …) as it would be in a scene.
#[pyclass(frozen, module = "splinetess._native")]
pub struct CurveData {
    pub spec: CurveSpec,
}

#[pymethods]
impl CurveData {
    /// The kind's name.
    #[getter]
    fn kind(&self) -> &'static str {
        self.spec.kind.as_str()
    }

    /// Coordinates per point: 2 or 3.
    #[getter]
    fn dim(&self) -> usize {
        spec_dim(&self.spec)
    }

    /// The control points as an `(n, dim)` float64 array (a copy).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        coords_array(py, &self.spec.points)
    }

    /// The curve as the scene format's JSON object.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.spec).map_err(|e| bad(e.to_string()))
    }
}

/// Coordinates per point of a curve (its first point's; 2 for none).
fn spec_dim(spec: &CurveSpec) -> usize {
    spec.points.first().map_or(2, |p| p.len())
}

fn coords_array<'py>(py: Python<'py>, coords: &[Coords]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = coords.iter().map(|c| c.to_vec()).collect();
    if rows.is_empty() {
        return Ok(PyArray2::zeros(py, [0, 2], false));
    }
    PyArray2::from_vec2(py, &rows).map_err(|e| bad(e.to_string()))
}

/// `(n, d)` rows as the scene format's coordinates.
fn rows_of(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Coords>> {
    let [_, d] = [a.shape()[0], a.shape()[1]];
    let flat = a
        .as_slice()
        .map_err(|_| bad(format!("{name}: the array is not C-contiguous")))?;
    if d == 0 {
        return Ok(vec![Coords::from(&[][..]); a.shape()[0]]);
    }
    Ok(flat.chunks_exact(d).map(Coords::from).collect())
}

/// The message of a scene-format error without the position in a JSON text the caller never
/// wrote (the Python layer writes it from keyword arguments).
fn field_error(e: SceneError) -> PyErr {
    match e {
        SceneError::Json { message, .. } => bad(message),
        other => py_err(Error::Scene(other)),
    }
}

/// A JSON object's fields.
fn object_of(fields: &str) -> PyResult<serde_json::Map<String, serde_json::Value>> {
    serde_json::from_str(fields).map_err(|e| bad(e.to_string()))
}

/// A curve of `kind` with no points and the scene-format fields of the JSON object `fields`,
/// parsed as a scene file's curve is (unknown fields refused, with the nearest known name).
fn curve_of_fields(kind: &str, fields: &str) -> PyResult<CurveSpec> {
    let mut object = object_of(fields)?;
    object.insert("kind".into(), kind.into());
    object.insert("points".into(), serde_json::Value::Array(vec![]));
    let text = serde_json::json!({ "curves": [object] }).to_string();
    let mut scene = Scene::from_json(&text).map_err(field_error)?;
    Ok(scene.curves.remove(0))
}

/// A scene of no curves with the scene fields of the JSON object `fields`.
fn scene_of_fields(fields: &str) -> PyResult<Scene> {
    let mut object = object_of(fields)?;
    object.insert("curves".into(), serde_json::Value::Array(vec![]));
    Scene::from_json(&serde_json::Value::Object(object).to_string()).map_err(field_error)
}

/// The curve of `kind` through `points` with `tangents`, `times`, NURBS `knots` and `weights`,
/// and the other scene-format fields of the JSON object `fields`; checked as the scene's only
/// curve. The arrays are read as they lie, bit for bit (`serde_json`'s default number parsing
/// may round a 17-digit decimal to a neighbour of the float it came from).
#[pyfunction]
#[pyo3(signature = (kind, points, tangents, times, fields, knots=None, weights=None))]
pub fn curve_new(
    kind: &str,
    points: PyReadonlyArray2<'_, f64>,
    tangents: Option<PyReadonlyArray2<'_, f64>>,
    times: Option<PyReadonlyArray1<'_, f64>>,
    fields: &str,
    knots: Option<PyReadonlyArray1<'_, f64>>,
    weights: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<CurveData> {
    let mut spec = curve_of_fields(kind, fields)?;
    spec.points = rows_of("points", &points)?;
    if let Some(t) = tangents {
        spec.tangents = Some(rows_of("tangents", &t)?);
    }
    let vector = |name: &str, a: PyReadonlyArray1<'_, f64>| {
        a.as_slice()
            .map(<[f64]>::to_vec)
            .map_err(|_| bad(format!("{name}: the array is not C-contiguous")))
    };
    if let Some(t) = times {
        spec.times = Some(vector("times", t)?);
    }
    if let Some(k) = knots {
        spec.knots = Some(vector("knots", k)?);
    }
    if let Some(w) = weights {
        spec.weights = Some(vector("weights", w)?);
    }
    model_of(&spec).map_err(py_err)?;
    Ok(CurveData { spec })
}

/// The scene of many tracks: one curve of `kind` per run `starts[i]..starts[i + 1]` of the rows
/// of `points` (and `times`), each with the curve fields of the JSON object `curve_fields`; the
/// scene fields of `scene_fields` around them.
#[pyfunction]
#[pyo3(signature = (kind, points, starts, times, curve_fields, scene_fields))]
pub fn scene_from_tracks(
    py: Python<'_>,
    kind: &str,
    points: PyReadonlyArray2<'_, f64>,
    starts: PyReadonlyArray1<'_, i64>,
    times: Option<PyReadonlyArray1<'_, f64>>,
    curve_fields: &str,
    scene_fields: &str,
) -> PyResult<SceneData> {
    let template = curve_of_fields(kind, curve_fields)?;
    let rows = rows_of("points", &points)?;
    let times = times
        .as_ref()
        .map(|t| {
            t.as_slice()
                .map_err(|_| bad("times: the array is not C-contiguous"))
        })
        .transpose()?;
    let starts = starts
        .as_slice()
        .map_err(|_| bad("starts: the array is not C-contiguous"))?;
    let n = rows.len() as i64;
    if starts.first() != Some(&0)
        || starts.last() != Some(&n)
        || starts.windows(2).any(|w| w[0] > w[1])
    {
        return Err(bad(format!(
            "starts: expected increasing row indices from 0 to {n}"
        )));
    }
    if let Some(t) = times {
        if t.len() != rows.len() {
            return Err(bad(format!(
                "times has {} entries and points {}: one time per point",
                t.len(),
                rows.len()
            )));
        }
    }
    let mut spec = scene_of_fields(scene_fields)?;
    py.detach(|| {
        spec.curves = starts
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0] as usize, w[1] as usize);
                let mut c = template.clone();
                c.points = rows[a..b].to_vec();
                c.times = times.map(|t| t[a..b].to_vec());
                c
            })
            .collect();
        SceneData::new(spec)
    })
    .map_err(py_err)
}

/// A validated scene, with what evaluation at times builds from it, made once on first use.
#[pyclass(frozen, module = "splinetess._native")]
pub struct SceneData {
    pub spec: Scene,
    pub valid: ValidScene,
    /// The curves planned for evaluation on the CPU.
    pub motions: OnceLock<Vec<Motion>>,
    /// The curves uploaded for evaluation on the GPU (or why they cannot be).
    pub gpu_motions: OnceLock<Result<GpuMotions, String>>,
}

impl SceneData {
    /// Validates `spec` (the CLI's checks and messages) into a scene.
    pub fn new(spec: Scene) -> Result<SceneData, Error> {
        let valid = spec.validate()?;
        Ok(SceneData {
            spec,
            valid,
            motions: OnceLock::new(),
            gpu_motions: OnceLock::new(),
        })
    }

    /// The curves planned for evaluation on the CPU, on all threads the first time.
    pub fn motions(&self) -> &[Motion] {
        self.motions.get_or_init(|| {
            let curves = &self.valid.curves;
            let threads = splinetess::parallel::threads();
            let runs = splinetess::parallel::runs(curves.len(), threads, 256);
            splinetess::parallel::run_jobs(runs, |r| {
                curves[r].iter().map(Motion::new).collect::<Vec<_>>()
            })
            .concat()
        })
    }
}

#[pymethods]
impl SceneData {
    /// Image width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.valid.width
    }

    /// Image height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.valid.height
    }

    /// The view rectangle `((xmin, ymin), (xmax, ymax))` (fitted when the scene gives none).
    #[getter]
    fn view(&self) -> ([f64; 2], [f64; 2]) {
        self.valid.view
    }

    /// Number of curves.
    fn __len__(&self) -> usize {
        self.spec.curves.len()
    }

    /// Coordinates per point of every curve.
    #[getter]
    fn dims(&self) -> Vec<usize> {
        self.spec.curves.iter().map(spec_dim).collect()
    }

    /// The curves' scene-format fields (copies).
    fn curves(&self) -> Vec<CurveData> {
        self.spec
            .curves
            .iter()
            .map(|c| CurveData { spec: c.clone() })
            .collect()
    }

    /// The scene as JSON (what `splinetess import` writes).
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        py.detach(|| serde_json::to_string(&self.spec))
            .map_err(|e| bad(e.to_string()))
    }
}

/// The scene of `curves` and the other scene-format fields of the JSON object `fields`.
#[pyfunction]
pub fn scene_new(
    py: Python<'_>,
    curves: Vec<Bound<'_, CurveData>>,
    fields: &str,
) -> PyResult<SceneData> {
    let mut spec = scene_of_fields(fields)?;
    spec.curves = curves.iter().map(|c| c.get().spec.clone()).collect();
    py.detach(|| SceneData::new(spec)).map_err(py_err)
}

/// The scene of a scene JSON text.
#[pyfunction]
pub fn scene_from_json(py: Python<'_>, text: &str) -> PyResult<SceneData> {
    py.detach(|| SceneData::new(Scene::from_json(text)?))
        .map_err(py_err)
}

/// The scene of a file: a scene JSON, or a file `splinetess import` reads (by `from_` or its
/// extension), made with the import options as the CLI's flags make it.
#[pyfunction]
#[pyo3(signature = (path, from_=None, kind=None, alpha=None, samples=None, line_width=None,
    origin=None, flat=false, speedup=None, no_times=false, no_mover=false, no_waypoints=false,
    id=None, x=None, y=None, z=None, t=None, geo=false, camera=None))]
#[allow(clippy::too_many_arguments)]
pub fn load(
    py: Python<'_>,
    path: PathBuf,
    from_: Option<&str>,
    kind: Option<&str>,
    alpha: Option<f64>,
    samples: Option<u32>,
    line_width: Option<f64>,
    origin: Option<[f64; 2]>,
    flat: bool,
    speedup: Option<f64>,
    no_times: bool,
    no_mover: bool,
    no_waypoints: bool,
    id: Option<String>,
    x: Option<String>,
    y: Option<String>,
    z: Option<String>,
    t: Option<String>,
    geo: bool,
    camera: Option<String>,
) -> PyResult<SceneData> {
    let from = from_
        .map(|f| f.parse::<import::Format>())
        .transpose()
        .map_err(|e| bad(format!("from_: {e}")))?;
    let kind = kind
        .map(|k| k.parse::<KindName>())
        .transpose()
        .map_err(|e| bad(format!("kind: {e}")))?;
    let options = Options {
        kind,
        alpha,
        samples,
        line_width,
        origin,
        flat,
        speedup,
        no_times,
        no_mover,
        no_waypoints,
        columns: Columns { id, x, y, z, t },
        geographic: geo,
        camera,
        delimiter: None,
    };
    py.detach(|| {
        let spec = if from.is_some() || import::Format::of_path(&path).is_some() {
            import::import(&path, from, &options)?
        } else if options != Options::default() {
            return Err(Error::Usage(format!(
                "{}: the import options (from_, kind, origin, …) apply to the files import \
                 reads (.gpx, .gltf, .glb, .csv, .geojson), not to a scene JSON",
                path.display()
            )));
        } else {
            let text = std::fs::read_to_string(&path).map_err(|source| Error::Read {
                path: path.display().to_string(),
                source,
            })?;
            Scene::from_json(&text)?
        };
        SceneData::new(spec)
    })
    .map_err(py_err)
}

/// The validated model of one curve (no view fitted: evaluation and the power form need none).
pub fn model_of(spec: &CurveSpec) -> Result<Model, Error> {
    let one = Scene {
        curves: vec![spec.clone()],
        ..Scene::default()
    };
    one.to_model()
        .map_err(|mut problems| Error::Scene(problems.swap_remove(0).error))
}
