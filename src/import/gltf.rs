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
//! - `CUBICSPLINE`: on `[t_k, t_{k+1}]`, `Δt = t_{k+1} − t_k`, `u = (t − t_k)/Δt`, the spec's
//!   `p = h00(u)·v_k + h10(u)·Δt·b_k + h01(u)·v_{k+1} + h11(u)·Δt·a_{k+1}` (`b_k` the out-,
//!   `a_k` the in-tangent, units per second) is exactly the cubic Bézier
//!   `v_k, v_k + Δt·b_k/3, v_{k+1} − Δt·a_{k+1}/3, v_{k+1}`: one `bezier` curve keyed at its
//!   joints by the sampler's times, so in- and out-tangents may differ at a key.
//!
//! - `rotation` channels turn the mover of the same node's translation channel of the same
//!   animation into an arrow along the node's +Z (glTF's forward) turned by the keyed
//!   rotation (`mover.facing`: `LINEAR` slerp, `STEP`, `CUBICSPLINE` the normalised Hermite of
//!   the components), in world space by the parents' rest rotation.
//!
//! With `--camera NAME` the scene is framed by that glTF camera at its node's rest pose
//! ([`camera`]'s rules).
//!
//! Scale and weight channels, rotations of nodes without a translation channel and
//! translation channels of one key are left out, named in one warning line, as are channels of
//! paths other than the four of the core spec (`KHR_animation_pointer`'s `pointer`). Buffers
//! are the GLB's binary chunk, `data:` URIs (base64) or regular files inside the `.gltf`'s own
//! folder ([`reference`](mod@super::reference)'s rule: names as written, without
//! percent-decoding, read up to the declared `byteLength`). Accessors must be the spec's (float
//! keys, float VEC3 values), not sparse.

pub mod camera;

use super::{at, reference, Options};
use crate::error::{Error, ImportError};
use crate::kind::KindName;
use crate::scene::{Coords, CurveSpec, FacingInterpolation, FacingSpec, MoverShape, Scene};
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::animation::{Interpolation, Property};
use base64::Engine;
use glam::{DMat4, DQuat, DVec3};
use std::path::Path;

/// Reads a `.gltf` (with its buffers) or `.glb` file.
pub fn read(path: &Path, options: &Options) -> Result<(Scene, Option<String>), Error> {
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
    // A GLB's header length below the header's own 12 bytes: the gltf crate subtracts first.
    if let Some(length) = bytes
        .strip_prefix(b"glTF")
        .and_then(|rest| rest.get(4..8))
        .map(|l| u32::from_le_bytes([l[0], l[1], l[2], l[3]]))
        .filter(|&l| l < 12)
    {
        return Err(ImportError::Syntax {
            path: name,
            format: "glTF",
            why: format!("its GLB header declares {length} bytes, less than the header's 12"),
        }
        .into());
    }
    // A byte-order mark before a .gltf's JSON, as editors on Windows write it.
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    let gltf = ::gltf::Gltf::from_slice(text).map_err(|e| ImportError::Syntax {
        path: name.clone(),
        format: "glTF",
        why: e.to_string(),
    })?;
    let doc = &gltf.document;
    let (properties, pointed) = channel_properties(doc, &name)?;
    let property = |anim: &::gltf::Animation, ch: &::gltf::animation::Channel| {
        properties[anim.index()][ch.index()]
    };
    let buffers = load_buffers(doc, gltf.blob.as_deref(), path, &name)?;
    let parents = parent_worlds(doc, &name)?;
    let view = match &options.camera {
        Some(wanted) => Some(camera::camera(doc, &parents, wanted, &name)?),
        None => None,
    };
    let mut curves = Vec::new();
    let several = doc.animations().len() > 1;
    let mut moved = vec![false; doc.nodes().len()];
    let mut left = Vec::new();
    let mut labels = super::Labels::default();
    if pointed > 0 {
        left.push(format!(
            "{pointed} path{} other than translation, rotation, scale and weights",
            if pointed == 1 { "" } else { "s" }
        ));
    }
    for anim in doc.animations() {
        for ch in anim.channels() {
            let node = ch.target().node();
            match property(&anim, &ch) {
                Some(Property::Translation) => moved[node.index()] = true,
                Some(Property::Rotation) | None => {}
                Some(Property::Scale) => left.push(format!("scale of {}", node_name(&node))),
                Some(Property::MorphTargetWeights) => {
                    left.push(format!("weights of {}", node_name(&node)))
                }
            }
        }
    }
    for anim in doc.animations() {
        // Each node's first rotation channel in this animation, found once (not per channel).
        let mut rotation_of = std::collections::HashMap::new();
        for ch in anim.channels() {
            if property(&anim, &ch) == Some(Property::Rotation) {
                rotation_of
                    .entry(ch.target().node().index())
                    .or_insert(ch.index());
            }
        }
        for ch in anim.channels() {
            if property(&anim, &ch) != Some(Property::Translation) {
                let node = ch.target().node();
                if property(&anim, &ch) == Some(Property::Rotation) && !moved[node.index()] {
                    left.push(format!("rotation of {} (no translation)", node_name(&node)));
                }
                continue;
            }
            let place = format!("animations[{}].channels[{}]", anim.index(), ch.index());
            let node = ch.target().node();
            let sampler = ch.sampler();
            let keys = key_times(&ch, &buffers, Dimensions::Vec3, &name, &place)?;
            let reader = ch.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
            let values: Vec<DVec3> = match reader.read_outputs() {
                Some(::gltf::animation::util::ReadOutputs::Translations(t)) => {
                    t.map(|v| DVec3::from(v.map(f64::from))).collect()
                }
                _ => vec![],
            };
            if values.len() != sampler.output().count() {
                return Err(beyond(&name, &place));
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
            if keys.len() < 2 {
                left.push(format!("translation of {} (one key)", node_name(&node)));
                continue;
            }
            let w = parents[node.index()];
            let raw = match (node.name(), several) {
                (Some(n), false) => n.to_string(),
                (Some(n), true) => format!("{n} ({})", anim.name().unwrap_or("animation")),
                (None, _) => format!("node {}", node.index()),
            };
            let label = labels.label(|| format!("node {}", node.index()), &raw);
            let facing = rotation_of
                .get(&node.index())
                .and_then(|&r| anim.channels().nth(r))
                .map(|r| facing(&r, &buffers, w, &name, anim.index()))
                .transpose()?;
            for mut c in channel_curves(mode, &keys, &values, w) {
                options.finish(&mut c);
                c.label = label.clone();
                if let (Some(m), Some(f)) = (c.mover.as_mut(), &facing) {
                    let mut f = f.clone();
                    if let Some(s) = options.speedup {
                        f.times.iter_mut().for_each(|t| *t /= s);
                    }
                    m.shape = Some(MoverShape::Arrow);
                    m.facing = Some(f);
                }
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
    let channels = (!left.is_empty()).then(|| {
        left.dedup();
        let shown = left.len().min(8);
        let more = if left.len() > shown {
            format!(" and {} more", left.len() - shown)
        } else {
            String::new()
        };
        format!("the channels of {}{more}", left[..shown].join(", "))
    });
    let parts: Vec<String> = channels.into_iter().chain(labels.note()).collect();
    let warning = (!parts.is_empty()).then(|| format!("{name}: not drawn: {}", parts.join("; ")));
    let size = view.and_then(|(_, size)| size);
    Ok((
        Scene {
            curves,
            camera: view.map(|(c, _)| c),
            width: size.map(|s| s[0]),
            height: size.map(|s| s[1]),
            ..Scene::default()
        },
        warning,
    ))
}

/// A node as the warning names it: its name, else `node i`.
fn node_name(node: &::gltf::Node) -> String {
    node.name()
        .map_or_else(|| format!("node {}", node.index()), str::to_string)
}

/// The facing of a rotation channel: its keys and rotations turned into world space by the
/// node's parents' rotation `R_W` (`q ↦ R_W·q`, exact where they rotate and scale uniformly),
/// the arrow along the node's +Z (glTF's forward).
fn facing(
    ch: &::gltf::animation::Channel,
    buffers: &[Vec<u8>],
    w: DMat4,
    name: &str,
    anim: usize,
) -> Result<FacingSpec, Error> {
    let place = format!("animations[{anim}].channels[{}]", ch.index());
    let sampler = ch.sampler();
    let times = key_times(ch, buffers, Dimensions::Vec4, name, &place)?;
    let reader = ch.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let values: Vec<DQuat> = match reader.read_outputs() {
        Some(::gltf::animation::util::ReadOutputs::Rotations(r)) => r
            .into_f32()
            .map(|q| DQuat::from_array(q.map(f64::from)))
            .collect(),
        _ => vec![],
    };
    if values.len() != sampler.output().count() {
        return Err(beyond(name, &place));
    }
    let (interpolation, per_key) = match sampler.interpolation() {
        Interpolation::Linear => (FacingInterpolation::Linear, 1),
        Interpolation::Step => (FacingInterpolation::Step, 1),
        Interpolation::CubicSpline => (FacingInterpolation::Cubic, 3),
    };
    if values.len() != times.len() * per_key {
        return Err(at(
            name,
            &place,
            format!(
                "{} keys but {} rotations ({per_key} per key)",
                times.len(),
                values.len()
            ),
        ));
    }
    let (_, parent, _) = w.to_scale_rotation_translation();
    Ok(FacingSpec {
        times,
        rotations: values.iter().map(|q| (parent * *q).to_array()).collect(),
        interpolation: Some(interpolation),
        axis: Some([0.0, 0.0, 1.0]),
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
            let mut points = vec![point(v(0))];
            for k in 0..n - 1 {
                let dt = keys[k + 1] - keys[k];
                points.extend([
                    point(v(k) + b(k) * (dt / 3.0)),
                    point(v(k + 1) - a(k + 1) * (dt / 3.0)),
                    point(v(k + 1)),
                ]);
            }
            let mut c = CurveSpec::new(KindName::Bezier, points);
            c.times = Some(keys.to_vec());
            vec![c]
        }
    }
}

/// A node's own transform, `matrix` or `T·R·S`, in f64 from the file's values (the crate
/// composes TRS in f32).
pub(crate) fn local(node: &::gltf::Node) -> DMat4 {
    match node.transform() {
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
    }
}

/// Each node's parent's world transform (rest poses), identity for roots: one walk down from
/// the roots, so time is linear in the number of nodes whatever their depth.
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
    let local: Vec<DMat4> = doc.nodes().map(|n| local(&n)).collect();
    // `world[i]`: the node's own world transform, once its parent's is known.
    let mut world: Vec<Option<DMat4>> = vec![None; count];
    let mut out = vec![DMat4::IDENTITY; count];
    let mut stack: Vec<usize> = (0..count).filter(|&i| parent[i].is_none()).collect();
    for &r in &stack {
        world[r] = Some(local[r]);
    }
    while let Some(j) = stack.pop() {
        let w = world[j].unwrap_or(DMat4::IDENTITY);
        for c in doc.nodes().nth(j).into_iter().flat_map(|n| n.children()) {
            out[c.index()] = w;
            world[c.index()] = Some(w * local[c.index()]);
            stack.push(c.index());
        }
    }
    // A node that no root reaches has an ancestor that is its own descendant.
    match (0..count).find(|&i| world[i].is_none()) {
        Some(i) => Err(at(name, format!("nodes[{i}]"), "its ancestors form a loop")),
        None => Ok(out),
    }
}

/// Per animation, per channel: the target's property, `None` for a path not known here.
type Properties = Vec<Vec<Option<Property>>>;

/// Each channel's target property (`None`: a path this importer does not know, such as
/// `pointer` of `KHR_animation_pointer`) with the count of those, the targets checked first:
/// the gltf crate unwraps a channel's node and path when asked for them.
fn channel_properties(doc: &::gltf::Document, name: &str) -> Result<(Properties, usize), Error> {
    use ::gltf::json::validation::Checked;
    let nodes = doc.nodes().len();
    let mut unknown = 0;
    let mut out = Vec::new();
    for (a, anim) in doc.as_json().animations.iter().enumerate() {
        let mut props = Vec::with_capacity(anim.channels.len());
        for (c, ch) in anim.channels.iter().enumerate() {
            let node = ch.target.node.value();
            if node >= nodes {
                return Err(at(
                    name,
                    format!("animations[{a}].channels[{c}].target.node"),
                    format!("node {node} does not exist (the file has {nodes})"),
                ));
            }
            props.push(match ch.target.path {
                Checked::Valid(p) => Some(p),
                Checked::Invalid => {
                    unknown += 1;
                    None
                }
            });
        }
        out.push(props);
    }
    Ok((out, unknown))
}

/// A channel's key times, its sampler's accessors checked (the output's values of `dims`):
/// all read, finite and increasing.
fn key_times(
    ch: &::gltf::animation::Channel,
    buffers: &[Vec<u8>],
    dims: Dimensions,
    name: &str,
    place: &str,
) -> Result<Vec<f64>, Error> {
    let sampler = ch.sampler();
    check_accessor(&sampler.input(), Dimensions::Scalar, name, place, "input")?;
    check_accessor(&sampler.output(), dims, name, place, "output")?;
    let keys: Vec<f64> = ch
        .reader(|b| buffers.get(b.index()).map(Vec::as_slice))
        .read_inputs()
        .map(|i| i.map(f64::from).collect())
        .unwrap_or_default();
    if keys.len() != sampler.input().count() {
        return Err(beyond(name, place));
    }
    match (0..keys.len()).find(|&i| !keys[i].is_finite() || (i > 0 && keys[i] <= keys[i - 1])) {
        Some(i) => Err(at(
            name,
            place,
            format!("key time {i} ({}) is not after the one before", keys[i]),
        )),
        None => Ok(keys),
    }
}

/// An accessor that promises more values than its buffer holds.
fn beyond(name: &str, place: &str) -> Error {
    at(name, place, "an accessor reaches beyond its buffer")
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
    let size = match dims {
        Dimensions::Vec4 => 16,
        Dimensions::Vec3 => 12,
        _ => 4,
    };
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
            ::gltf::buffer::Source::Uri(uri) => reference::read(path, uri, b.length())
                .map_err(|why| reference::refused(name, &place, uri, why))?,
        };
        if data.len() < b.length() {
            return Err(at(
                name,
                &place,
                format!("holds {} bytes but declares {}", data.len(), b.length()),
            ));
        }
        // The declared bytes and no more: accessors reach only what the file declares.
        let mut data = data;
        data.truncate(b.length());
        out.push(data);
    }
    Ok(out)
}
