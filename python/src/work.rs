//! The work, with the GIL released: tessellation into the `.npy` records the CLI writes,
//! evaluation at times (the batched GPU kernel animation uses, or the f64 reference), images,
//! animations, and a curve's power form.

use crate::model::{model_of, CurveData, SceneData};
use crate::{bad, gpu, py_err};
use numpy::{IntoPyArray, PyArray1, PyArray3, PyArray4, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use splinetess::anim::{self, Container, GpuMotions};
use splinetess::io::{self, Column, VertexWriter};
use splinetess::layout::Query;
use splinetess::lower::{coefficients, Form, Plan};
use splinetess::output::{self, Destination, Format};
use splinetess::vertex::Options;
use splinetess::{cpu, Curve, Error};
use std::path::PathBuf;

/// Which path does the work.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Backend {
    Gpu,
    Cpu,
}

fn backend(name: &str) -> PyResult<Backend> {
    match name {
        "gpu" => Ok(Backend::Gpu),
        "cpu" => Ok(Backend::Cpu),
        other => Err(bad(format!(
            "backend must be \"gpu\" or \"cpu\", got {other:?}"
        ))),
    }
}

/// Bytes of one `.npy` record of `columns`: the coordinates `<f8`, the rest 4 bytes
/// ([`io::write_npy`]'s layout).
fn record_bytes(columns: &[Column]) -> usize {
    columns
        .iter()
        .map(|c| if c.is_position() { 8 } else { 4 })
        .sum()
}

/// Tessellates the scene's curves and returns the `.npy` header of the vertex file that
/// `splinetess tessellate -o v.npy --columns …` would write, and its records as bytes (the
/// Python layer views them as the header's structured dtype, with no copy). `columns`: a
/// comma-separated list; none: `curve,vertex,t,x,y,z`, and every column with `derivatives`.
#[pyfunction]
#[pyo3(signature = (scene, backend_name, columns, derivatives))]
pub fn tessellate<'py>(
    py: Python<'py>,
    scene: &Bound<'py, SceneData>,
    backend_name: &str,
    columns: Option<&str>,
    derivatives: bool,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyArray1<u8>>)> {
    let backend = backend(backend_name)?;
    let columns = match columns {
        Some(list) => Column::parse_list(list).map_err(py_err)?,
        None if derivatives => Column::ALL.to_vec(),
        None => Column::ALL[..6].to_vec(),
    };
    let scene = scene.get();
    let (header, body) = py
        .detach(|| records(&scene.valid.curves, backend, &columns))
        .map_err(py_err)?;
    Ok((PyBytes::new(py, &header), body.into_pyarray(py)))
}

/// The `.npy` header and records of `curves`' vertices, as the CLI's `tessellate` computes
/// them on `backend`.
fn records(
    curves: &[Curve],
    backend: Backend,
    columns: &[Column],
) -> Result<(Vec<u8>, Vec<u8>), Error> {
    let options = Options {
        extras: columns.iter().any(|c| c.is_extra()),
    };
    let record = record_bytes(columns);
    let mut body = Vec::new();
    let rows = match backend {
        Backend::Cpu => {
            let prepared = cpu::try_prepare(curves, options)?;
            let rows = prepared.vertex_count();
            body.reserve_exact(rows * record);
            let mut out = VertexWriter::npy_records(&mut body, columns, rows);
            out.write_prepared(&prepared).map_err(output::failed)?;
            out.finish().map_err(output::failed)?;
            rows
        }
        Backend::Gpu => {
            let (gpu, _work) = gpu()?;
            let mut batches = gpu.prepare(curves, options)?;
            gpu.submit_checked(|enc| {
                for b in &batches {
                    gpu.tessellator.encode(enc, b);
                }
            })?;
            let rows = gpu.vertex_total(&mut batches)?;
            body.reserve_exact(rows * record);
            let mut out = VertexWriter::npy_records(&mut body, columns, rows);
            gpu.read_back_with(batches, |part| out.write(part).map_err(output::failed))?;
            out.finish().map_err(output::failed)?;
            rows
        }
    };
    Ok((io::npy_header(columns, rows), body))
}

/// Most queries of one GPU dispatch (48 bytes of answers each: 96 MiB, inside lavapipe's
/// 128 MiB binding).
const GPU_QUERIES: usize = 1 << 21;

/// Evaluates the scene's curves at times `t`: query `i` on curve `curve[i]` (curve 0 for
/// every query without `curve`), by the mover's rule (`splinetess::anim`). Returns
/// `(derivatives + 1, len(t), 3)` float64: position, then velocity, then acceleration.
/// `backend`: "gpu" (f32, one dispatch per two million queries), "cpu" (f64), or none: the GPU
/// where one opens and every curve is cubic, else the CPU.
#[pyfunction]
#[pyo3(signature = (scene, t, curve, derivatives, backend_name))]
pub fn evaluate<'py>(
    py: Python<'py>,
    scene: &Bound<'py, SceneData>,
    t: PyReadonlyArray1<'py, f64>,
    curve: Option<PyReadonlyArray1<'py, i64>>,
    derivatives: usize,
    backend_name: Option<&str>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let chosen = backend_name.map(backend).transpose()?;
    if derivatives > 2 {
        return Err(bad(format!(
            "derivatives must be 0, 1 or 2 (position, velocity, acceleration), got {derivatives}"
        )));
    }
    let scene = scene.get();
    let count = scene.valid.curves.len();
    let t = t
        .as_slice()
        .map_err(|_| bad("t: the array is not C-contiguous"))?;
    if let Some(i) = t.iter().position(|x| !x.is_finite()) {
        return Err(bad(format!("t[{i}] is not finite")));
    }
    let indices = match &curve {
        Some(c) => {
            let c = c
                .as_slice()
                .map_err(|_| bad("curve: the array is not C-contiguous"))?;
            if c.len() != t.len() {
                return Err(bad(format!(
                    "curve has {} entries and t {}: one curve index per time",
                    c.len(),
                    t.len()
                )));
            }
            if let Some(i) = c.iter().position(|&k| k < 0 || k as u64 >= count as u64) {
                return Err(bad(format!(
                    "curve[{i}] = {} names no curve (there are {count})",
                    c[i]
                )));
            }
            Some(c)
        }
        None if count != 1 => {
            return Err(bad(format!(
                "{count} curves and no `curve`: pass curve= (one index per time) to say which \
                 curve each time is on"
            )))
        }
        None => None,
    };
    let n = t.len();
    let out = py
        .detach(|| {
            let use_gpu = match chosen {
                Some(b) => b == Backend::Gpu,
                None => {
                    scene
                        .valid
                        .curves
                        .iter()
                        .all(|c| c.kind != splinetess::KindName::Lagrange)
                        && gpu().is_ok()
                }
            };
            if use_gpu {
                evaluate_gpu(scene, t, indices, derivatives)
            } else {
                Ok(evaluate_cpu(scene, t, indices, derivatives))
            }
        })
        .map_err(py_err)?;
    out.into_pyarray(py).reshape([derivatives + 1, n, 3])
}

/// Answers laid out as `[derivative][query][xyz]`.
fn evaluate_cpu(scene: &SceneData, t: &[f64], curve: Option<&[i64]>, k: usize) -> Vec<f64> {
    let motions = scene.motions();
    let n = t.len();
    let threads = splinetess::parallel::threads();
    let runs = splinetess::parallel::runs(n, threads, 4096);
    let parts = splinetess::parallel::run_jobs(runs, |r| {
        let mut part = vec![0.0; (k + 1) * r.len() * 3];
        let len = r.len();
        for (j, i) in r.enumerate() {
            let c = curve.map_or(0, |c| c[i] as usize);
            let s = motions[c].at(t[i]);
            for (d, v) in [s.position, s.velocity, s.acceleration]
                .iter()
                .take(k + 1)
                .enumerate()
            {
                part[(d * len + j) * 3..][..3].copy_from_slice(&v.to_array());
            }
        }
        (len, part)
    });
    let mut out = vec![0.0; (k + 1) * n * 3];
    let mut start = 0;
    for (len, part) in parts {
        for d in 0..=k {
            out[(d * n + start) * 3..][..len * 3].copy_from_slice(&part[d * len * 3..][..len * 3]);
        }
        start += len;
    }
    out
}

fn evaluate_gpu(
    scene: &SceneData,
    t: &[f64],
    curve: Option<&[i64]>,
    k: usize,
) -> Result<Vec<f64>, Error> {
    let (gpu, _work) = gpu()?;
    let motions = scene
        .gpu_motions
        .get_or_init(|| GpuMotions::new(gpu, &scene.valid.curves).map_err(|e| e.to_string()))
        .as_ref()
        .map_err(|m| Error::Gpu(m.clone()))?;
    let n = t.len();
    let mut out = vec![0.0; (k + 1) * n * 3];
    for first in (0..n).step_by(GPU_QUERIES) {
        let end = (first + GPU_QUERIES).min(n);
        let queries: Vec<Query> = (first..end)
            .map(|i| Query {
                curve: curve.map_or(0, |c| c[i] as u32),
                t: t[i] as f32,
            })
            .collect();
        let answers = motions.evaluate(gpu, &queries)?;
        for (j, a) in answers.iter().enumerate() {
            let i = first + j;
            for (d, v) in [a.position, a.velocity, a.acceleration]
                .iter()
                .take(k + 1)
                .enumerate()
            {
                for x in 0..3 {
                    out[(d * n + i) * 3 + x] = f64::from(v[x]);
                }
            }
        }
    }
    Ok(out)
}

/// The scene's image, `(height, width, 4)` straight-alpha RGBA8, with its title and legend:
/// the pixels of `splinetess render`'s PNG.
#[pyfunction]
pub fn render<'py>(
    py: Python<'py>,
    scene: &Bound<'py, SceneData>,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let scene = scene.get();
    let (w, h) = (scene.valid.width as usize, scene.valid.height as usize);
    let pixels = py
        .detach(|| {
            let (gpu, _work) = gpu()?;
            let mut pixels = Vec::with_capacity(w * h * 4);
            splinetess::legend::render_rows(gpu, &scene.valid, &[], &mut |rows| {
                pixels.extend_from_slice(rows);
                Ok(())
            })?;
            Ok::<_, Error>(pixels)
        })
        .map_err(py_err)?;
    pixels.into_pyarray(py).reshape([h, w, 4])
}

/// The animation of the scene's movers at `fps` over `duration` seconds (default: to the last
/// key): written to `path` (`.gif` or `.png`, as `splinetess animate -o` writes it), or, with
/// none, returned as `(frames, height, width, 4)` RGBA8.
#[pyfunction]
#[pyo3(signature = (scene, fps, duration, path))]
pub fn animate<'py>(
    py: Python<'py>,
    scene: &Bound<'py, SceneData>,
    fps: u32,
    duration: Option<f64>,
    path: Option<PathBuf>,
) -> PyResult<Option<Bound<'py, PyArray4<u8>>>> {
    let scene = scene.get();
    let (w, h) = (scene.valid.width as usize, scene.valid.height as usize);
    let frames = py
        .detach(|| {
            let times = anim::frame_times(&scene.valid, fps, duration)?;
            if let Some(path) = path {
                let dest = Destination::new(&path);
                let container = match Format::choose(&dest, None, &[Format::Gif, Format::Png])? {
                    Format::Gif => Container::Gif,
                    _ => Container::Apng,
                };
                let (gpu, _work) = gpu()?;
                let request = anim::Request {
                    fps,
                    times,
                    output: dest,
                    container,
                    frames_dir: None,
                };
                anim::write_animation(gpu, &scene.valid, &request)?;
                return Ok(None);
            }
            let (gpu, _work) = gpu()?;
            let mut all = Vec::with_capacity(times.len() * w * h * 4);
            anim::render_frames(gpu, &scene.valid, &times, &mut |frame| {
                all.extend_from_slice(&frame);
                Ok(())
            })?;
            Ok::<_, Error>(Some((times.len(), all)))
        })
        .map_err(py_err)?;
    match frames {
        None => Ok(None),
        Some((count, all)) => Ok(Some(all.into_pyarray(py).reshape([count, h, w, 4])?)),
    }
}

/// The curve's segments in scipy's local power basis: breakpoints `x` (`m + 1`: each segment's
/// start time, or its index without `times`, and the last one's end) and coefficients
/// `c[3 − k][i][xyz] = a_k / h_iᵏ`, so that segment `i` is `Σ_k c[3−k][i]·(t − x_i)ᵏ` with
/// `a_k` the power coefficients of `[1 u u² u³]·B·G_i` (the origin added to `a_0`) and `h_i`
/// the segment's duration (`u = (t − x_i)/h_i`).
#[pyfunction]
pub fn ppoly(curve: &Bound<'_, CurveData>) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let model = model_of(&curve.get().spec).map_err(py_err)?;
    let c = &model.curves[0];
    let plan = Plan::new(c);
    let (basis, stride) = match &plan.form {
        Form::Cubic { basis, stride } => (basis, stride),
        Form::Rational { .. } => {
            return Err(bad(format!(
                "to_ppoly: a {} curve with unequal weights is rational (N(t)/w(t)), not \
                 polynomial segments",
                c.kind
            )))
        }
        Form::Lagrange { .. } => {
            return Err(bad(format!(
                "to_ppoly: a {} curve is one polynomial of degree n − 1, not cubic segments",
                c.kind
            )))
        }
    };
    let m = plan.segments;
    let mut breaks = Vec::with_capacity(m + 1);
    let mut coeffs = vec![0.0; 4 * m * 3];
    for seg in 0..m {
        let [start, h] = plan.segment_time(seg);
        breaks.push(start);
        if seg + 1 == m {
            breaks.push(start + h);
        }
        let mut a = coefficients(basis, *stride, &plan.control, seg);
        a[0] += plan.origin;
        for (k, ak) in a.iter().enumerate() {
            let scaled = *ak / h.powi(k as i32);
            coeffs[((3 - k) * m + seg) * 3..][..3].copy_from_slice(&scaled.to_array());
        }
    }
    Ok((breaks, coeffs))
}
