//! glTF 2.0 animation channels (the `gltf` crate, without its image loading): every channel
//! that targets a node's `translation` becomes a curve of the node's origin in world space,
//! keyed by the sampler's times (seconds of the file's timeline, as written).
//!
//! - World space: the node's origin is `W·t` with `t` the animated translation and `W` the
//!   product of its ancestors' **rest** transforms (their `matrix` or TRS as written); an
//!   animated ancestor contributes its rest pose, not its animation. The node's own rotation
//!   and scale do not move its origin.
//! - `LINEAR`: a `linear` curve through the keys with their times (constant velocity between).
//! - `STEP`: held values as a `linear` curve: `v_k` at `t_k` and again at `t_{k+1} − ε_k`, then
//!   `v_{k+1}` at `t_{k+1}`, with `ε_k = 10⁻³·(t_{k+1} − t_k)` (times must increase, so the
//!   jump takes the last thousandth of each interval).
//! - `CUBICSPLINE`: `hermite` with times, the tangents the glTF out/in tangents `b_k`, `a_k` in
//!   units per second: on `[t_k, t_{k+1}]`, `Δt = t_{k+1} − t_k`, `u = (t − t_k)/Δt`,
//!   `p = h00(u)·v_k + h10(u)·Δt·b_k + h01(u)·v_{k+1} + h11(u)·Δt·a_{k+1}`, which is the scene's
//!   Hermite segment with velocities as tangents. A scene curve has one tangent per point, so
//!   the curve is split into several at every key whose in- and out-tangents differ.
//!
//! With `--camera NAME` the scene is framed by that glTF camera at its node's rest pose
//! ([`camera`]'s rules).
//!
//! Rotation, scale and weight channels are left out, as are channels of one key. Buffers are
//! the GLB's binary chunk, `data:` URIs (base64) or files beside the `.gltf` (names as written,
//! without percent-decoding). Accessors must be the spec's (float keys, float VEC3 values), not
//! sparse.

pub mod camera;

use super::{at, Options};
use crate::error::{Error, ImportError};
use crate::kind::KindName;
use crate::scene::{Coords, CurveSpec, Scene};
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::animation::{Interpolation, Property};
use base64::Engine;
use glam::{DMat4, DQuat, DVec3};
use std::path::Path;

/// Reads a `.gltf` (with its buffers) or `.glb` file.
pub fn read(path: &Path, options: &Options) -> Result<Scene, Error> {
    let name = path.display().to_string();
    if options.kind.is_some() || options.alpha.is_some() {
        return Err(Error::Usage(
            "--kind and --alpha apply to point data (GPX, CSV, GeoJSON): a glTF channel keeps \
             its own interpolation"
                .into(),
        ));
    }
    let bytes = std::fs::read(path).map_err(|source| Error::Read {
        path: name.clone(),
        source,
    })?;
    let gltf = ::gltf::Gltf::from_slice(&bytes).map_err(|e| ImportError::Syntax {
        path: name.clone(),
        format: "glTF",
        why: e.to_string(),
    })?;
    let doc = &gltf.document;
    let buffers = load_buffers(doc, gltf.blob.as_deref(), path, &name)?;
    let parents = parent_worlds(doc, &name)?;
    let view = match &options.camera {
        Some(wanted) => Some(camera::camera(doc, &parents, wanted, &name)?),
        None => None,
    };
    let mut curves = Vec::new();
    let several = doc.animations().len() > 1;
    for anim in doc.animations() {
        for ch in anim.channels() {
            if ch.target().property() != Property::Translation {
                continue;
            }
            let place = format!("animations[{}].channels[{}]", anim.index(), ch.index());
            let node = ch.target().node();
            let sampler = ch.sampler();
            check_accessor(&sampler.input(), Dimensions::Scalar, &name, &place, "input")?;
            check_accessor(&sampler.output(), Dimensions::Vec3, &name, &place, "output")?;
            let reader = ch.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
            let keys: Vec<f64> = reader
                .read_inputs()
                .map(|i| i.map(f64::from).collect())
                .unwrap_or_default();
            let values: Vec<DVec3> = match reader.read_outputs() {
                Some(::gltf::animation::util::ReadOutputs::Translations(t)) => {
                    t.map(|v| DVec3::from(v.map(f64::from))).collect()
                }
                _ => vec![],
            };
            if keys.len() != sampler.input().count() || values.len() != sampler.output().count() {
                return Err(at(&name, &place, "an accessor reaches beyond its buffer"));
            }
            let mode = sampler.interpolation();
            let per_key = if mode == Interpolation::CubicSpline {
                3
            } else {
                1
            };
            if values.len() != keys.len() * per_key {
                return Err(at(
                    &name,
                    &place,
                    format!(
                        "{} keys but {} output values ({} needs {per_key} per key{})",
                        keys.len(),
                        values.len(),
                        match mode {
                            Interpolation::Linear => "LINEAR",
                            Interpolation::Step => "STEP",
                            Interpolation::CubicSpline => "CUBICSPLINE",
                        },
                        if per_key == 3 {
                            ": in-tangent, value, out-tangent"
                        } else {
                            ""
                        }
                    ),
                ));
            }
            if let Some(i) =
                (0..keys.len()).find(|&i| !keys[i].is_finite() || (i > 0 && keys[i] <= keys[i - 1]))
            {
                return Err(at(
                    &name,
                    &place,
                    format!("key time {i} ({}) is not after the one before", keys[i]),
                ));
            }
            if keys.len() < 2 {
                continue;
            }
            let w = parents[node.index()];
            let label = match (node.name(), several) {
                (Some(n), false) => n.to_string(),
                (Some(n), true) => format!("{n} ({})", anim.name().unwrap_or("animation")),
                (None, _) => format!("node {}", node.index()),
            };
            for mut c in channel_curves(mode, &keys, &values, w) {
                options.finish(&mut c);
                c.label = Some(label.clone());
                curves.push(c);
            }
        }
    }
    if curves.is_empty() {
        return Err(ImportError::Empty {
            path: name,
            what: "no animation channel of a node's translation with two or more keys".into(),
        }
        .into());
    }
    let size = view.and_then(|(_, size)| size);
    Ok(Scene {
        curves,
        camera: view.map(|(c, _)| c),
        width: size.map(|s| s[0]),
        height: size.map(|s| s[1]),
        ..Scene::default()
    })
}

/// The curves of one channel, positions through `w` (see the module's rules).
fn channel_curves(mode: Interpolation, keys: &[f64], values: &[DVec3], w: DMat4) -> Vec<CurveSpec> {
    let point = |v: DVec3| Coords::from(&w.transform_point3(v).to_array()[..]);
    let n = keys.len();
    match mode {
        Interpolation::Linear => {
            let mut c = CurveSpec::new(KindName::Linear, values.iter().map(|v| point(*v)));
            c.times = Some(keys.to_vec());
            vec![c]
        }
        Interpolation::Step => {
            let (mut points, mut times) = (Vec::new(), Vec::new());
            for k in 0..n {
                points.push(point(values[k]));
                times.push(keys[k]);
                if k + 1 < n {
                    points.push(point(values[k]));
                    times.push(keys[k + 1] - 1e-3 * (keys[k + 1] - keys[k]));
                }
            }
            let mut c = CurveSpec::new(KindName::Linear, points);
            c.times = Some(times);
            vec![c]
        }
        Interpolation::CubicSpline => {
            // Per key: in-tangent a_k, value v_k, out-tangent b_k.
            let (a, v, b) = (
                |k: usize| values[3 * k],
                |k: usize| values[3 * k + 1],
                |k: usize| values[3 * k + 2],
            );
            let tangent = |t: DVec3| Coords::from(&w.transform_vector3(t).to_array()[..]);
            let mut out = Vec::new();
            let mut start = 0;
            for k in 1..n {
                if k + 1 < n && a(k) == b(k) {
                    continue;
                }
                // A run from key `start` to key `k`.
                let mut c = CurveSpec::new(KindName::Hermite, (start..=k).map(|j| point(v(j))));
                c.tangents = Some(
                    (start..=k)
                        .map(|j| tangent(if j == k { a(j) } else { b(j) }))
                        .collect(),
                );
                c.times = Some(keys[start..=k].to_vec());
                out.push(c);
                start = k;
            }
            out
        }
    }
}

/// Each node's parent's world transform (rest poses), identity for roots.
fn parent_worlds(doc: &::gltf::Document, name: &str) -> Result<Vec<DMat4>, Error> {
    let count = doc.nodes().len();
    let mut parent = vec![None; count];
    for n in doc.nodes() {
        for c in n.children() {
            if parent[c.index()].is_some() {
                return Err(at(name, format!("nodes[{}]", c.index()), "has two parents"));
            }
            parent[c.index()] = Some(n.index());
        }
    }
    let local: Vec<DMat4> = doc
        .nodes()
        .map(|n| match n.transform() {
            // In f64 from the file's values (the crate composes TRS in f32).
            ::gltf::scene::Transform::Matrix { matrix } => {
                DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
            }
            ::gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => DMat4::from_scale_rotation_translation(
                DVec3::from(scale.map(f64::from)),
                DQuat::from_array(rotation.map(f64::from)),
                DVec3::from(translation.map(f64::from)),
            ),
        })
        .collect();
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let mut w = DMat4::IDENTITY;
        let mut p = parent[i];
        let mut steps = 0;
        while let Some(j) = p {
            steps += 1;
            if steps > count {
                return Err(at(name, format!("nodes[{i}]"), "its ancestors form a loop"));
            }
            w = local[j] * w;
            p = parent[j];
        }
        out.push(w);
    }
    Ok(out)
}

/// The spec's accessor for an animation input (float scalars) or translation output (float
/// VEC3): anything else would be read as other bytes than it holds.
fn check_accessor(
    a: &::gltf::Accessor,
    dims: Dimensions,
    name: &str,
    place: &str,
    what: &str,
) -> Result<(), Error> {
    let bad = |why: String| {
        at(
            name,
            place,
            format!("sampler {what} accessor {}: {why}", a.index()),
        )
    };
    if a.data_type() != DataType::F32 || a.dimensions() != dims {
        return Err(bad(format!(
            "must be float {dims:?}, is {:?} {:?}",
            a.data_type(),
            a.dimensions()
        )));
    }
    if a.sparse().is_some() || a.view().is_none() {
        return Err(bad(
            "sparse accessors and accessors without a buffer view are not read".into(),
        ));
    }
    let size = if dims == Dimensions::Vec3 { 12 } else { 4 };
    if a.view().and_then(|v| v.stride()).is_some_and(|s| s < size) {
        return Err(bad(format!(
            "its byte stride is below the {size} bytes of a value"
        )));
    }
    if a.count() == 0 {
        return Err(bad("has no values".into()));
    }
    Ok(())
}

/// The bytes of every buffer, each at least as long as it declares.
fn load_buffers(
    doc: &::gltf::Document,
    blob: Option<&[u8]>,
    path: &Path,
    name: &str,
) -> Result<Vec<Vec<u8>>, Error> {
    let mut out = Vec::new();
    for b in doc.buffers() {
        let place = format!("buffers[{}]", b.index());
        let data = match b.source() {
            ::gltf::buffer::Source::Bin => blob
                .ok_or_else(|| at(name, &place, "refers to a GLB binary chunk the file lacks"))?
                .to_vec(),
            ::gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let Some((_, data)) = uri.split_once(";base64,") else {
                    return Err(at(name, &place, "a data: URI must be base64"));
                };
                base64::engine::general_purpose::STANDARD
                    .decode(data)
                    .map_err(|e| at(name, &place, format!("bad base64: {e}")))?
            }
            ::gltf::buffer::Source::Uri(uri) => {
                let file = path.parent().unwrap_or(Path::new(".")).join(uri);
                std::fs::read(&file).map_err(|source| Error::Read {
                    path: file.display().to_string(),
                    source,
                })?
            }
        };
        if data.len() < b.length() {
            return Err(at(
                name,
                &place,
                format!("holds {} bytes but declares {}", data.len(), b.length()),
            ));
        }
        out.push(data);
    }
    Ok(out)
}
