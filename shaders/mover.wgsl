// Movers of `splinetess animate`, drawn over a frame's paths: discs, arrows and the butt-ended
// bands of their trails, each an instance placed in pixels (y down) by the CPU. Coverage comes
// from the signed distance `sd` to the shape, `clamp(0.5 − sd, 0, 1)`, as for strokes; the
// target is Rgba8Unorm holding sRGB values, premultiplied.

struct MoverView {
    // Image size in pixels.
    viewport: vec2<f32>,
    antialias: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> view: MoverView;

const DOT: u32 = 0u;
const ARROW: u32 = 1u;
const BAND: u32 = 2u;

struct ItemOut {
    @builtin(position) clip: vec4<f32>,
    // Dot: centre, unused. Arrow: centroid, unit direction. Band: from, to.
    @location(0) @interpolate(flat) ab: vec4<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
    // Size, shape, alpha at `a`, alpha at `b` (bands).
    @location(2) @interpolate(flat) shape: vec4<f32>,
    // Bands: normals of the lines through `a` and `b` that end the band.
    @location(3) @interpolate(flat) ends: vec4<f32>,
}

fn corner(i: u32) -> vec2<f32> {
    let c = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(0.0, 1.0),
        vec2<f32>(0.0, 1.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
    );
    return c[i];
}

@vertex
fn vs_item(
    @builtin(vertex_index) index: u32,
    @location(0) ab: vec4<f32>,
    @location(1) color: vec4<f32>,
    @location(2) shape: vec4<f32>,
    @location(3) ends: vec4<f32>,
) -> ItemOut {
    var out: ItemOut;
    let size = shape.x;
    let kind = u32(shape.y);
    // A box around the shape, one pixel wider for anti-aliasing.
    var lo = ab.xy - vec2<f32>(size + 1.0);
    var hi = ab.xy + vec2<f32>(size + 1.0);
    if kind == BAND {
        lo = min(ab.xy, ab.zw) - vec2<f32>(size + 1.0);
        hi = max(ab.xy, ab.zw) + vec2<f32>(size + 1.0);
    }
    let p = mix(lo, hi, corner(index));
    out.clip = vec4<f32>(p.x / view.viewport.x * 2.0 - 1.0, 1.0 - p.y / view.viewport.y * 2.0, 0.0, 1.0);
    out.ab = ab;
    out.color = color;
    out.shape = shape;
    out.ends = ends;
    return out;
}

// Signed distance to the triangle (p0, p1, p2) (Inigo Quilez's construction).
fn triangle(p: vec2<f32>, p0: vec2<f32>, p1: vec2<f32>, p2: vec2<f32>) -> f32 {
    let e0 = p1 - p0;
    let e1 = p2 - p1;
    let e2 = p0 - p2;
    let v0 = p - p0;
    let v1 = p - p1;
    let v2 = p - p2;
    let pq0 = v0 - e0 * clamp(dot(v0, e0) / dot(e0, e0), 0.0, 1.0);
    let pq1 = v1 - e1 * clamp(dot(v1, e1) / dot(e1, e1), 0.0, 1.0);
    let pq2 = v2 - e2 * clamp(dot(v2, e2) / dot(e2, e2), 0.0, 1.0);
    let s = sign(e0.x * e2.y - e0.y * e2.x);
    let d0 = vec2<f32>(dot(pq0, pq0), s * (v0.x * e0.y - v0.y * e0.x));
    let d1 = vec2<f32>(dot(pq1, pq1), s * (v1.x * e1.y - v1.y * e1.x));
    let d2 = vec2<f32>(dot(pq2, pq2), s * (v2.x * e2.y - v2.y * e2.x));
    let d = min(min(d0, d1), d2);
    return -sqrt(d.x) * sign(d.y);
}

@fragment
fn fs_item(in: ItemOut) -> @location(0) vec4<f32> {
    let x = in.clip.xy;
    let size = in.shape.x;
    let kind = u32(in.shape.y);
    var sd = 0.0;
    var alpha = in.shape.z;
    if kind == DOT {
        sd = length(x - in.ab.xy) - 0.5 * size;
    } else if kind == ARROW {
        // Tip 2/3 of the length ahead of the centroid, base 1/3 behind, 0.75 × length wide.
        let d = in.ab.zw;
        let n = vec2<f32>(-d.y, d.x);
        let c = in.ab.xy;
        let base = c - d * (size / 3.0);
        sd = triangle(x, c + d * (2.0 * size / 3.0), base + n * (0.375 * size), base - n * (0.375 * size));
    } else {
        let a = in.ab.xy;
        let b = in.ab.zw;
        let len = length(b - a);
        if len < 1e-6 {
            discard;
        }
        let t = (b - a) / len;
        let along = dot(x - a, t);
        let across = abs(dot(x - a, vec2<f32>(-t.y, t.x)));
        // Anti-aliased across only: lengthwise the band owns the pixels from the line through
        // `a` (included) to the line through `b` (excluded), the bisectors of its joints, which
        // its neighbours share, so the bands of a trail meet without seams, gaps or overlaps.
        if dot(x - a, in.ends.xy) < 0.0 || dot(x - b, in.ends.zw) >= 0.0 {
            discard;
        }
        sd = across - 0.5 * size;
        alpha = mix(in.shape.z, in.shape.w, clamp(along / len, 0.0, 1.0));
    }
    var cov = select(0.0, 1.0, sd <= 0.0);
    if view.antialias != 0u {
        cov = clamp(0.5 - sd, 0.0, 1.0);
    }
    let a = in.color.a * alpha * cov;
    if a <= 0.0 {
        discard;
    }
    return vec4<f32>(in.color.rgb * a, a);
}
