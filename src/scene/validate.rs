//! Validation of a scene's own fields into a [`Model`]; each curve's checks are in [`super::curve`].

use super::*;
use crate::camera::{self, Camera, CameraProjection};
use crate::error::SceneError;
use crate::style;
use glam::DVec3;

impl MoverSpec {
    /// Validates the mover of curve `curve`.
    pub fn validate(&self, curve: usize) -> Result<Mover, SceneError> {
        let range = |field: &'static str, value: f64, range: &str| SceneError::StyleRange {
            curve,
            field,
            range: range.into(),
            value,
        };
        let size = self.size.unwrap_or(DEFAULT_MOVER_SIZE);
        if !(size > 0.0 && size <= style::MAX_MARKER_SIZE) {
            let max = style::MAX_MARKER_SIZE;
            return Err(range("mover.size", size, &format!("in (0, {max}] pixels")));
        }
        let trail = self.trail.unwrap_or(0.0);
        if !(0.0..=MAX_COORDINATE).contains(&trail) {
            let why = format!("a finite time span in [0, {MAX_COORDINATE:e}]");
            return Err(range("mover.trail", trail, &why));
        }
        let color = match &self.color {
            Some(c) => parse_color(c).map_err(|why| SceneError::Color {
                place: format!("curve {curve} mover"),
                why,
            })?,
            None => DEFAULT_MOVER_COLOR,
        };
        let shape = self.shape.unwrap_or_default();
        let facing = match &self.facing {
            Some(_) if shape == MoverShape::Dot => {
                return Err(SceneError::Facing {
                    curve,
                    why: "turns an arrow; a dot has no direction (give `shape: arrow`)".into(),
                })
            }
            Some(f) => Some(std::sync::Arc::new(f.validate(curve)?)),
            None => None,
        };
        Ok(Mover {
            curve,
            shape,
            size,
            color,
            trail,
            ghosts: self.ghosts.unwrap_or(false),
            facing,
        })
    }
}

impl FacingSpec {
    /// Validates the facing of curve `curve`'s mover: times finite and increasing, a rotation
    /// per key (three for `cubic`), finite, the keys' not zero (they are normalised), a
    /// finite axis not zero.
    pub fn validate(&self, curve: usize) -> Result<Facing, SceneError> {
        let bad = |why: String| SceneError::Facing { curve, why };
        let interpolation = self.interpolation.unwrap_or_default();
        let cubic = interpolation == FacingInterpolation::Cubic;
        let n = self.times.len();
        if n == 0 {
            return Err(bad("`times` needs at least one key".into()));
        }
        for (i, t) in self.times.iter().enumerate() {
            if !t.is_finite() || t.abs() > MAX_COORDINATE {
                return Err(bad(format!(
                    "times[{i}] = {t} is not a finite time within ±{MAX_COORDINATE:e}"
                )));
            }
            if i > 0 && *t <= self.times[i - 1] {
                return Err(bad(format!(
                    "times[{i}] = {t} is not above times[{}] = {} (times must increase)",
                    i - 1,
                    self.times[i - 1]
                )));
            }
        }
        let need = if cubic { 3 * n } else { n };
        if self.rotations.len() != need {
            let per = if cubic {
                " (cubic: in-tangent, rotation, out-tangent per key)"
            } else {
                ""
            };
            return Err(bad(format!(
                "{n} keys need {need} rotations{per}, got {}",
                self.rotations.len()
            )));
        }
        let mut rotations = Vec::with_capacity(need);
        for (i, r) in self.rotations.iter().enumerate() {
            if !r.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
                return Err(bad(format!("rotations[{i}] is not four finite numbers")));
            }
            let q = glam::DQuat::from_array(*r);
            let value = !cubic || i % 3 == 1;
            if value && q.length() < 1e-9 {
                return Err(bad(format!(
                    "rotations[{i}] is zero, not a rotation (a unit quaternion [x, y, z, w])"
                )));
            }
            rotations.push(if value { q.normalize() } else { q });
        }
        let axis = DVec3::from(self.axis.unwrap_or([1.0, 0.0, 0.0]));
        if !axis.is_finite() || axis.length() < 1e-12 || axis.abs().max_element() > MAX_COORDINATE {
            return Err(bad("axis must be a finite direction, not zero".into()));
        }
        Ok(Facing {
            times: self.times.clone(),
            rotations,
            interpolation,
            axis: axis.normalize(),
        })
    }
}

/// Fewest curves a validating thread takes: below that a thread costs more than it saves.
const VALIDATE_RUN: usize = 4096;

impl Scene {
    /// Parses a scene from JSON text; errors carry line and column.
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        check::parse(text).map_err(|partial| {
            partial
                .problems
                .into_iter()
                .next()
                .map(|p| p.error)
                .or_else(|| super::json::parse_scene_json::<Scene>(text).err())
                .unwrap_or(SceneError::NotAnObject { found: "invalid" })
        })
    }

    /// Checks every field into a [`Model`], with every problem: each scene field's, and each
    /// curve's first error of its geometry, its colour and its style (see [`check`](fn@check)). The view
    /// is as given and tolerances are in pixels; `Scene::validate` (`crate::view`) fits the view
    /// and converts them.
    pub fn to_model(&self) -> Result<Model, Vec<Problem>> {
        let indices: Vec<usize> = (0..self.curves.len()).collect();
        self.to_model_indexed(&indices)
    }

    /// Validation of a scene whose curve `k` is curve `indices[k]` of the file (the curves that
    /// parsed of one with errors).
    pub(crate) fn to_model_indexed(&self, indices: &[usize]) -> Result<Model, Vec<Problem>> {
        let mut errors: Vec<SceneError> = Vec::new();
        let width = self.width.unwrap_or(DEFAULT_WIDTH);
        let height = self.height.unwrap_or(DEFAULT_HEIGHT);
        for (name, v) in [("width", width), ("height", height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                errors.push(SceneError::ImageSize {
                    name,
                    value: v,
                    max: MAX_IMAGE_SIDE,
                });
            }
        }
        let background = match &self.background {
            Some(c) => parse_color(c).unwrap_or_else(|why| {
                errors.push(SceneError::Color {
                    place: "background".into(),
                    why,
                });
                DEFAULT_BACKGROUND
            }),
            None => DEFAULT_BACKGROUND,
        };
        if let Some(t) = &self.title {
            if let Err(why) = check_text(t) {
                errors.push(SceneError::Text {
                    place: "title".into(),
                    why,
                });
            }
        }
        // Runs of curves checked on every thread, their results joined in order.
        let check = |(specs, indices): (&[CurveSpec], &[usize])| {
            let (mut curves, mut errors) = (Vec::with_capacity(specs.len()), Vec::new());
            for (c, &i) in specs.iter().zip(indices) {
                match c.validate_all(i) {
                    Ok(curve) => curves.push(curve),
                    Err(e) => errors.extend(e),
                }
                if let Some(why) = c.label.as_deref().and_then(|l| check_text(l).err()) {
                    errors.push(SceneError::Text {
                        place: format!("curves[{i}].label"),
                        why,
                    });
                }
            }
            (curves, errors)
        };
        let threads = crate::parallel::threads();
        let per = self.curves.len().div_ceil(threads).max(VALIDATE_RUN);
        let runs = self.curves.chunks(per).zip(indices.chunks(per)).collect();
        let mut curves = Vec::with_capacity(self.curves.len());
        for (run, run_errors) in crate::parallel::run_jobs(runs, check) {
            curves.extend(run);
            errors.extend(run_errors);
        }
        errors.extend(fill_group_conflicts(&self.curves, indices));
        let msaa = self.msaa.unwrap_or(1);
        if msaa != 1 && msaa != 4 {
            errors.push(SceneError::Msaa(msaa));
        }
        if let Some(cam) = &self.camera {
            if let Err(e) = check_camera(cam, self.view.is_some()) {
                errors.push(e);
            }
        }
        if let Some(v) = self.view {
            let ok = v.min.iter().chain(&v.max).all(|x| x.is_finite())
                && v.max[0] > v.min[0]
                && v.max[1] > v.min[1];
            if !ok {
                errors.push(SceneError::View {
                    min: v.min,
                    max: v.max,
                });
            } else {
                // Pixels per unit `side / (max − min)` finite and nonzero: no overflow to
                // infinity (a subnormal extent) and no extent beyond f64 (±1e308 corners).
                for (i, (axis, side)) in [("x", width), ("y", height)].into_iter().enumerate() {
                    let size = v.max[i] - v.min[i];
                    let scale = f64::from(side.max(1)) / size;
                    if !(size.is_finite() && scale.is_finite() && scale > 0.0) {
                        errors.push(SceneError::ViewScale { axis, size });
                        break;
                    }
                }
            }
        }
        let mut movers = Vec::new();
        for (c, &i) in self.curves.iter().zip(indices) {
            match c.mover.as_ref().map(|m| m.validate(i)) {
                Some(Ok(m)) => movers.push(m),
                Some(Err(e)) => errors.push(e),
                None => {}
            }
        }
        if !errors.is_empty() {
            return Err(errors
                .into_iter()
                .map(|error| Problem {
                    path: check::path_of(&error),
                    error,
                })
                .collect());
        }
        for (c, spec) in curves.iter_mut().zip(&self.curves) {
            if spec.default_sampling() {
                c.sampling = Sampling::Tolerance(DEFAULT_TOLERANCE_PX);
            }
        }
        Ok(Model {
            width,
            height,
            background,
            view: self.view.map(|v| (v.min, v.max)),
            curves,
            camera: self.camera,
            msaa,
            antialias: self.antialias.unwrap_or(true),
            movers,
            title: self.title.clone(),
            labels: self.curves.iter().map(|c| c.label.clone()).collect(),
        })
    }
}

/// A fill group is filled once, with its first filled member's colour and rule: a group in
/// which no curve gives a `fill` (nothing would be filled) and a member naming another rule
/// (it would be ignored) are refused, at the first member concerned.
fn fill_group_conflicts(specs: &[CurveSpec], indices: &[usize]) -> Vec<SceneError> {
    let mut groups: Vec<(i64, Vec<usize>)> = Vec::new();
    for (k, c) in specs.iter().enumerate() {
        if let Some(g) = c.fill_group {
            match groups.iter_mut().find(|(h, _)| *h == g) {
                Some((_, members)) => members.push(k),
                None => groups.push((g, vec![k])),
            }
        }
    }
    let mut errors = Vec::new();
    for (_, members) in &groups {
        let Some(&filled) = members.iter().find(|&&k| specs[k].fill.is_some()) else {
            errors.push(SceneError::Conflict {
                curve: indices[members[0]],
                a: "fill_group",
                b: "a group in which no curve gives a `fill` (nothing would be filled)",
            });
            continue;
        };
        let rule = specs[filled].fill_rule.unwrap_or_default();
        if let Some(&k) = members
            .iter()
            .find(|&&k| specs[k].fill_rule.is_some_and(|r| r != rule))
        {
            errors.push(SceneError::Conflict {
                curve: indices[k],
                a: "fill_rule",
                b: "the rule of its `fill_group` (its first filled curve's `fill_rule`)",
            });
        }
    }
    errors
}

/// Most characters of a title or label (one line of the image).
pub const MAX_TEXT: usize = 200;

/// A title or label is one line of at most [`MAX_TEXT`] characters that the bundled font draws
/// (no invisible format characters, combining marks or right-to-left scripts: text is drawn a
/// glyph per character without shaping).
fn check_text(t: &str) -> Result<(), String> {
    if t.chars().any(char::is_control) {
        Err("must be one line without control characters".into())
    } else if let Some(why) = crate::text::undrawable(t) {
        Err(format!("cannot be drawn: {why}"))
    } else if t.chars().count() > MAX_TEXT {
        Err(format!(
            "must be at most {MAX_TEXT} characters, got {}",
            t.chars().count()
        ))
    } else {
        Ok(())
    }
}

/// A camera needs finite vectors, an eye away from its target, an up direction not along the
/// view direction, and no `view` beside it; a perspective one a field of view in `(0°, 180°)`
/// (no `height`), an orthographic one a finite `height > 0` (no `fov_y`).
fn check_camera(cam: &Camera, has_view: bool) -> Result<(), SceneError> {
    let err = |why: &str| Err(SceneError::Camera(why.into()));
    if has_view {
        return err("`view` and `camera` exclude each other (the camera frames the image)");
    }
    let all = cam.eye.iter().chain(&cam.target).chain(&cam.up);
    if !all.clone().all(|x| x.is_finite()) {
        return err("eye, target and up must be finite");
    }
    if all.clone().any(|x| x.abs() > MAX_COORDINATE) {
        return err(&format!("coordinates must be within ±{MAX_COORDINATE:e}"));
    }
    let dir = DVec3::from(cam.target) - DVec3::from(cam.eye);
    let up = DVec3::from(cam.up);
    if dir.length() == 0.0 {
        return err("eye and target are the same point");
    }
    if up.length() == 0.0 {
        return err("up must not be zero or parallel to the view direction; it is zero");
    }
    if dir.normalize().cross(up.normalize()).length() < 1e-6 {
        let given = if cam.up == camera::DEFAULT_UP {
            " (`up` defaults to [0, 0, 1], so a camera looking straight along z needs one)"
        } else {
            ""
        };
        return err(&format!(
            "up must not be zero or parallel to the view direction; up [{}, {}, {}] is parallel to it{given}: give an `up` across the view, e.g. [0, 1, 0]",
            cam.up[0], cam.up[1], cam.up[2]
        ));
    }
    match (cam.projection, cam.fov_y, cam.height) {
        (CameraProjection::Perspective, _, Some(_)) => err(
            "height is for an orthographic camera (\"projection\": \"orthographic\"); a perspective one's view is set by fov_y",
        ),
        (CameraProjection::Perspective, Some(f), None) if !(f > 0.0 && f < 180.0) => {
            err(&format!("fov_y must be in (0, 180) degrees, got {f}"))
        }
        (CameraProjection::Perspective, _, None) => Ok(()),
        (CameraProjection::Orthographic, Some(_), _) => err(
            "fov_y is for a perspective camera; an orthographic one's view is set by height (scene units)",
        ),
        (CameraProjection::Orthographic, None, None) => err(
            "an orthographic camera needs `height`: the height of the view in scene units",
        ),
        (CameraProjection::Orthographic, None, Some(h)) => {
            if h.is_finite() && h > 0.0 && h <= 2.0 * MAX_COORDINATE {
                Ok(())
            } else {
                err(&format!(
                    "height must be a finite number of scene units above 0 and at most {:e}, got {h}",
                    2.0 * MAX_COORDINATE
                ))
            }
        }
    }
}

/// serde_json appends " at line L column C"; the error type carries those separately.
pub(super) fn vec3(
    curve: usize,
    what: &'static str,
    index: usize,
    v: &[f64],
) -> Result<DVec3, SceneError> {
    let p = match v {
        [x, y] => DVec3::new(*x, *y, 0.0),
        [x, y, z] => DVec3::new(*x, *y, *z),
        _ => {
            return Err(SceneError::Dimension {
                curve,
                what,
                index,
                len: v.len(),
            })
        }
    };
    for x in p.to_array() {
        if what == "point" {
            // World coordinates: only the curve's extent is bounded (see `MAX_COORDINATE`).
            within(curve, what, index, x, MAX_WORLD_COORDINATE)?;
        } else {
            finite(curve, what, index, x)?;
        }
    }
    Ok(p)
}

pub(super) fn finite(
    curve: usize,
    what: &'static str,
    index: usize,
    x: f64,
) -> Result<f64, SceneError> {
    within(curve, what, index, x, MAX_COORDINATE)
}

pub(super) fn within(
    curve: usize,
    what: &'static str,
    index: usize,
    x: f64,
    max: f64,
) -> Result<f64, SceneError> {
    if !x.is_finite() {
        Err(SceneError::NotFinite { curve, what, index })
    } else if x.abs() > max {
        Err(SceneError::OutOfRange {
            curve,
            what,
            index,
            value: x,
            max,
        })
    } else {
        Ok(x)
    }
}
