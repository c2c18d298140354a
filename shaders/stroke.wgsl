// Wide, anti-aliased strokes and markers, read straight from the compute output.
//
// Stroke: one screen-space quad per polyline segment (6 vertices, instance = curve). The quad
// covers the segment's capsule of radius `reach`; the fragment shader keeps a pixel only when
// this segment is the nearest of the curve's segments within WINDOW segments on either side
// (ties to the higher segment index, a total order, so each pixel of a curve is drawn once even
// where pieces that are not neighbours overlap: tight bends, dense sampling, closed contours),
// then computes the signed distance `sd` (pixels, negative inside) to the stroke made of the
// segment's butt-ended band, the joins with its two neighbours and the caps, and the coverage
// `clamp(0.5 − sd, 0, 1)`. Closed curves wrap: their seam is a join like every other joint, with
// no caps. Output is premultiplied alpha.

struct Frame {
    view_proj: mat4x4<f32>,
    // Image size in pixels.
    viewport: vec2<f32>,
    antialias: u32,
    _pad: u32,
    // Colour maps: 4 maps × 9 stops (rgb in linear light, a unused).
    maps: array<vec4<f32>, 36>,
}

struct Style {
    first: u32,
    count: u32,
    flags: u32,
    width: f32,
    miter_limit: f32,
    speed_lo: f32,
    speed_hi: f32,
    _pad: f32,
    color0: vec4<f32>,
    color1: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var<storage, read> vertices: array<vec4<f32>>;
// Two vec4 per vertex: velocity.xyz and s, acceleration.xyz and padding.
@group(1) @binding(1) var<storage, read> extras: array<vec4<f32>>;
@group(1) @binding(2) var<storage, read> styles: array<Style>;
// Per curve: its origin minus the camera origin (vertices are relative to the curve's origin,
// `view_proj` maps positions relative to the camera origin; both stay small near the camera).
@group(1) @binding(3) var<storage, read> placements: array<vec4<f32>>;

// The placement of the curve being drawn (zero for markers, which are placed on the CPU).
var<private> placement: vec3<f32>;

const JOIN_MITER: u32 = 0u;
const JOIN_BEVEL: u32 = 1u;
const JOIN_ROUND: u32 = 2u;
const CAP_SQUARE: u32 = 1u;
const CAP_ROUND: u32 = 2u;
const PAINT_GRADIENT: u32 = 1u;
const PAINT_SPEED: u32 = 2u;
const HAS_PREV: u32 = 256u;
const HAS_NEXT: u32 = 512u;
// Style flag: the curve is closed (its last vertex repeats the first).
const CLOSED: u32 = 1024u;
// Segments on either side of a segment that compete for its pixels (bounds the fragment cost)...
const WINDOW: u32 = 255u;
// ... and within this many reaches of polyline: a U-turn tighter than the width overlaps
// itself over about π reaches.
const ARC: f32 = 8.0;
// Whether the colour target stores linear light (see `output`); set by the renderer.
override LINEAR_TARGET: bool = false;
// Whether flat values come from a triangle's last vertex (GL) instead of its first (Vulkan,
// Metal, DX12, WebGPU); set by the renderer.
override PROVOKING_LAST: bool = false;
// Lengths below this (pixels) have no direction.
const TINY: f32 = 1e-6;
const FAR: f32 = 1e9;

// Clip position of a vertex of the current curve.
fn project(p: vec3<f32>) -> vec4<f32> {
    return frame.view_proj * vec4<f32>(p + placement, 1.0);
}

// Framebuffer pixels (y down, as @builtin(position) in the fragment stage) and depth.
fn to_pixels(c: vec4<f32>) -> vec3<f32> {
    let ndc = c.xyz / c.w;
    return vec3<f32>((ndc.x + 1.0) * 0.5 * frame.viewport.x, (1.0 - ndc.y) * 0.5 * frame.viewport.y, ndc.z);
}

fn to_clip(p: vec2<f32>, z: f32) -> vec4<f32> {
    return vec4<f32>(p.x / frame.viewport.x * 2.0 - 1.0, 1.0 - p.y / frame.viewport.y * 2.0, z, 1.0);
}

// Corner `i` of a quad drawn as two triangles: (along, across) signs in {0, 1}.
fn corner(i: u32) -> vec2<f32> {
    let along = select(0.0, 1.0, i == 1u || i == 4u || i == 5u);
    let across = select(0.0, 1.0, i == 2u || i == 3u || i == 5u);
    return vec2<f32>(along, across);
}

fn colormap(map: u32, x: f32) -> vec3<f32> {
    let f = clamp(x, 0.0, 1.0) * 8.0;
    let i = min(u32(floor(f)), 7u);
    let t = f - f32(i);
    return mix(frame.maps[map * 9u + i].rgb, frame.maps[map * 9u + i + 1u].rgb, t);
}

fn linear(c: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(to_linear(c.rgb), c.a);
}

// Premultiplied output of a colour in linear light, for the target: linear where it stores
// linear light (an *Srgb format encodes on write, a float format is linear), sRGB-encoded for
// a unorm target (which then blends the encoded values, as image editors do).
fn output(rgb: vec3<f32>, alpha: f32) -> vec4<f32> {
    let c = select(to_srgb(rgb), rgb, LINEAR_TARGET);
    return vec4<f32>(c * alpha, alpha);
}

// Straight RGBA of the curve at vertex `v`, in linear light: style colours are sRGB (CSS's
// hex colours); gradients and colour maps interpolate in linear light.
fn paint(st: Style, v: u32) -> vec4<f32> {
    let mode = (st.flags >> 4u) & 3u;
    if mode == PAINT_GRADIENT {
        let p0 = vertices[st.first].w;
        let p1 = vertices[st.first + st.count - 1u].w;
        var f = 0.0;
        if p1 != p0 {
            f = (vertices[v].w - p0) / (p1 - p0);
        }
        return mix(linear(st.color0), linear(st.color1), clamp(f, 0.0, 1.0));
    }
    if mode == PAINT_SPEED {
        let speed = length(extras[2u * v].xyz);
        let f = (speed - st.speed_lo) / max(st.speed_hi - st.speed_lo, 1e-30);
        return vec4<f32>(colormap((st.flags >> 6u) & 3u, f), st.color0.a);
    }
    return linear(st.color0);
}

struct StrokeOut {
    @builtin(position) clip: vec4<f32>,
    // Segment ends a, b in pixels.
    @location(0) @interpolate(flat) seg: vec4<f32>,
    // The previous vertex and the next one beyond b, in pixels (valid per HAS_PREV / HAS_NEXT).
    @location(1) @interpolate(flat) nbr: vec4<f32>,
    @location(2) @interpolate(flat) color_a: vec4<f32>,
    @location(3) @interpolate(flat) color_b: vec4<f32>,
    // Half width, miter limit, alpha scale of strokes thinner than a pixel, reach.
    @location(4) @interpolate(flat) shape: vec4<f32>,
    @location(5) @interpolate(flat) flags: u32,
    // The curve's first vertex, this segment's index, the segment count, and closed (bit 0),
    // the competitors ahead (bits 8–15) and behind (16–23).
    @location(6) @interpolate(flat) curve: vec4<u32>,
    // The curve's placement (xyz).
    @location(7) @interpolate(flat) placement: vec4<f32>,
}

@vertex
fn vs_stroke(@builtin(vertex_index) index: u32, @builtin(instance_index) curve: u32) -> StrokeOut {
    let st = styles[curve];
    let k = index / 6u;
    placement = placements[curve].xyz;
    var out: StrokeOut;
    out.placement = vec4<f32>(placement, 0.0);
    // Outside the clip volume: the triangle is dropped.
    out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    let i = st.first + k;
    let m = st.count - 1u;
    let closed = (st.flags & CLOSED) != 0u && m >= 3u;
    var ca = project(vertices[i].xyz);
    var cb = project(vertices[st.first + wrap(k + 1u, m, closed)].xyz);
    // Clip the segment against the near plane (clip z = 0).
    if ca.z < 0.0 && cb.z < 0.0 {
        return out;
    }
    if ca.z < 0.0 {
        ca = mix(ca, cb, ca.z / (ca.z - cb.z));
    }
    if cb.z < 0.0 {
        cb = mix(cb, ca, cb.z / (cb.z - ca.z));
    }
    var flags = st.flags;
    var nbr = vec4<f32>(0.0);
    // The vertex before a and the one after b; a closed curve wraps past its seam (its last
    // vertex repeats the first, so the one before vertex 0 is vertex m − 1).
    if k > 0u || closed {
        let c = project(vertices[st.first + select(m - 1u, k - 1u, k > 0u)].xyz);
        if c.z >= 0.0 {
            nbr = vec4<f32>(to_pixels(c).xy, nbr.zw);
            flags |= HAS_PREV;
        }
    }
    if k + 1u < m || closed {
        let c = project(vertices[st.first + wrap(k + 2u, m, closed)].xyz);
        if c.z >= 0.0 {
            nbr = vec4<f32>(nbr.xy, to_pixels(c).xy);
            flags |= HAS_NEXT;
        }
    }
    let a = to_pixels(ca);
    let b = to_pixels(cb);
    let hw = max(st.width, 1.0) * 0.5;
    // Coverage is positive where d < ½: within hw + ½ of the polyline, or √2 times that at a
    // square cap's corners, or `limit` times that at a miter's tip.
    var ext = 1.0;
    if ((st.flags >> 2u) & 3u) == CAP_SQUARE {
        ext = 1.4143;
    }
    if (st.flags & 3u) == JOIN_MITER {
        ext = max(ext, st.miter_limit);
    }
    let reach = ext * (hw + 0.5);
    // Flat values come from one vertex of each triangle, the provoking one: only it walks.
    var n = vec2<u32>(0u);
    if index % 3u == select(0u, 2u, PROVOKING_LAST) {
        n = competitors(st.first, k, m, closed, a.xy, b.xy, reach, hw + 0.5);
    }
    out.curve = vec4<u32>(st.first, k, m, select(0u, 1u, closed) | n.x << 8u | n.y << 16u);
    let d = b.xy - a.xy;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if len > TINY {
        dir = d / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    let c = corner(index % 6u);
    let along = mix(-reach, len + reach, c.x);
    let p = a.xy + dir * along + nrm * mix(-reach, reach, c.y);
    let z = mix(a.z, b.z, clamp(along / max(len, TINY), 0.0, 1.0));
    out.clip = to_clip(p, z);
    out.seg = vec4<f32>(a.xy, b.xy);
    out.nbr = nbr;
    out.color_a = paint(st, i);
    out.color_b = paint(st, i + 1u);
    out.shape = vec4<f32>(hw, st.miter_limit, min(st.width, 1.0), reach);
    out.flags = flags;
    return out;
}

// Distance from x to the segment ab (used for ownership: the same expression in every quad
// that evaluates this segment, so neighbours agree on ties).
fn segment_distance(x: vec2<f32>, a: vec2<f32>, b: vec2<f32>) -> f32 {
    let d = b - a;
    let l2 = dot(d, d);
    var t = 0.0;
    if l2 > 0.0 {
        t = clamp(dot(x - a, d) / l2, 0.0, 1.0);
    }
    return length(x - (a + d * t));
}

// Signed distance to a miter or bevel join at joint j, for x in its outer wedge (past the end
// of the incoming segment and before the start of the outgoing one): inside both infinite
// bands of half width hw, which is the miter; cut at hw·cos(θ/2) along the outer bisector for
// a bevel, or when the miter ratio 1/cos(θ/2) exceeds the limit (θ: the turning angle).
fn join(r: vec2<f32>, t_in: vec2<f32>, t_out: vec2<f32>, hw: f32, kind: u32, limit: f32) -> f32 {
    let n_in = vec2<f32>(-t_in.y, t_in.x);
    let n_out = vec2<f32>(-t_out.y, t_out.x);
    var sd = max(abs(dot(r, n_in)), abs(dot(r, n_out))) - hw;
    let m = t_in - t_out;
    let ml = length(m);
    let cos_half = length(t_in + t_out) * 0.5;
    if ml > TINY && (kind == JOIN_BEVEL || cos_half * limit < 1.0) {
        sd = max(sd, dot(r, m / ml) - hw * cos_half);
    }
    return sd;
}

// Signed distance to the end at e of a curve running along t (pointing out of the stroke), for
// x beyond it: a square cut at e (butt) or half a width further (square).
fn cap_distance(r: vec2<f32>, t: vec2<f32>, hw: f32, cap: u32) -> f32 {
    let along = dot(r, t);
    let across = abs(t.x * r.y - t.y * r.x);
    return max(across - hw, along - select(0.0, hw, cap == CAP_SQUARE));
}

fn coverage(sd: f32) -> f32 {
    if frame.antialias != 0u {
        return clamp(0.5 - sd, 0.0, 1.0);
    }
    return select(0.0, 1.0, sd <= 0.0);
}

fn direction(d: vec2<f32>) -> vec2<f32> {
    let l = length(d);
    return select(vec2<f32>(0.0), d / l, l > TINY);
}

// Whether segment j at distance dj takes the pixel from segment k at distance dk: nearer, or as
// near and later (the same decision seen from either segment).
fn nearer(dj: f32, dk: f32, j: u32, k: u32) -> bool {
    return dj < dk || (dj == dk && j > k);
}

// A clip-space segment clipped at the near plane as the vertex stage clips it, in pixels;
// `ok` false when it lies wholly behind.
struct PixelSegment {
    a: vec2<f32>,
    b: vec2<f32>,
    ok: bool,
}

fn pixel_segment(c0: vec4<f32>, c1: vec4<f32>) -> PixelSegment {
    var out: PixelSegment;
    out.ok = !(c0.z < 0.0 && c1.z < 0.0);
    var a = c0;
    var b = c1;
    if a.z < 0.0 {
        a = mix(a, b, a.z / (a.z - b.z));
    }
    if b.z < 0.0 {
        b = mix(b, a, b.z / (b.z - a.z));
    }
    out.a = to_pixels(a).xy;
    out.b = to_pixels(b).xy;
    return out;
}

// Vertex (or segment) v < 2m of a curve of m segments. A closed curve's vertex m repeats vertex
// 0, but evaluated at the end of the last segment it may differ from it in the last bits:
// vertex 0 is read in its place, so that every segment sees the same seam.
fn wrap(v: u32, m: u32, closed: bool) -> u32 {
    return select(v, v - m, closed && v >= m);
}

// Turning angle between unit directions u and v, in [0, π].
fn turn(u: vec2<f32>, v: vec2<f32>) -> f32 {
    return atan2(abs(u.x * v.y - u.y * v.x), dot(u, v));
}

// Whether segments pq and ab come closer than r: they cross, or an end of one is within r
// of the other.
fn close_to(p: vec2<f32>, q: vec2<f32>, a: vec2<f32>, b: vec2<f32>, r: f32) -> bool {
    let d = min(
        min(segment_distance(p, a, b), segment_distance(q, a, b)),
        min(segment_distance(a, p, q), segment_distance(b, p, q)),
    );
    let pq = q - p;
    let ab = b - a;
    let cross = (pq.x * (a - p).y - pq.y * (a - p).x) * (pq.x * (b - p).y - pq.y * (b - p).x) < 0.0
        && (ab.x * (p - a).y - ab.y * (p - a).x) * (ab.x * (q - a).y - ab.y * (q - a).x) < 0.0;
    return cross || d < r;
}

// How many places ahead and behind segment k the fragment stage must look for a nearer segment
// (0: none beyond the neighbours). A segment j two or more places away can take a pixel from
// k only where the polyline between them bends back towards it: where it turns faster than a
// circle of the stroke's reach (inside such a bend the stroke overlaps itself, and a pixel
// near one leg of a corner is nearer to the other leg than to the pieces between), and where j
// comes within two reaches of k. j is looked at when the polyline from k to j, `walked` pixels
// long, turns by `turned` ≥ walked / (4·reach) (a factor 4 of margin: a corner turning by θ
// makes pieces 2·reach·tan(θ/2) apart compete), within WINDOW places and ARC reaches. The walk
// from j back to k crosses the same joints and lengths, so both make the same decision.
// Overlapping pieces farther apart (a loop that crosses itself, long legs closer than the
// width) blend twice.
fn competitors(first: u32, k: u32, m: u32, closed: bool, a: vec2<f32>, b: vec2<f32>, reach: f32, round_reach: f32) -> vec2<u32> {
    let arc = ARC * round_reach;
    var ahead = min(WINDOW, m - 1u - k);
    var behind = min(WINDOW, k);
    if closed {
        ahead = min(WINDOW, (m - 1u) / 2u);
        behind = ahead;
    }
    let own = direction(b - a);
    var n = vec2<u32>(0u);
    // Forward: segment k + o runs from vertex k + o (p0) to k + o + 1 (p1); `walked` is the
    // polyline's length from b to p0, `turned` the turning at the joints from b to p0.
    var p0 = b;
    var dir = own;
    var turned = 0.0;
    var walked = 0.0;
    for (var o = 1u; o <= ahead; o++) {
        let c = project(vertices[first + wrap(k + o + 1u, m, closed)].xyz);
        if c.z < 0.0 || walked > arc {
            break;
        }
        let p1 = to_pixels(c).xy;
        let d = direction(p1 - p0);
        if any(d != vec2<f32>(0.0)) {
            if any(dir != vec2<f32>(0.0)) {
                turned += turn(dir, d);
            }
            dir = d;
        }
        if o >= 2u && 4.0 * turned * round_reach >= walked {
            if close_to(p0, p1, a, b, 2.0 * reach) {
                n.x = o;
            }
        }
        walked += length(p1 - p0);
        p0 = p1;
    }
    // Backward: segment k − o runs from vertex k − o (p0) to k − o + 1 (p1).
    var p1 = a;
    dir = own;
    turned = 0.0;
    walked = 0.0;
    for (var o = 1u; o <= behind; o++) {
        let c = project(vertices[first + back(k, o, m)].xyz);
        if c.z < 0.0 || walked > arc {
            break;
        }
        let q = to_pixels(c).xy;
        let d = direction(p1 - q);
        if any(d != vec2<f32>(0.0)) {
            if any(dir != vec2<f32>(0.0)) {
                turned += turn(d, dir);
            }
            dir = d;
        }
        if o >= 2u && 4.0 * turned * round_reach >= walked {
            if close_to(q, p1, a, b, 2.0 * reach) {
                n.y = o;
            }
        }
        walked += length(p1 - q);
        p1 = q;
    }
    return n;
}

// The index `o ≤ m` places before k among m, wrapping (no integer division: lavapipe does not
// vectorise it).
fn back(k: u32, o: u32, m: u32) -> u32 {
    return select(k - o, k + m - o, o > k);
}

// Whether segment k (at distance `own` from x) keeps x against the segments 2 ..= `ahead`
// places after it and 2 ..= `behind` places before it (see `competitors`; the neighbours are
// checked by the caller).
fn owns(x: vec2<f32>, own: f32, first: u32, k: u32, m: u32, closed: bool, ahead: u32, behind: u32) -> bool {
    if ahead >= 2u {
        var c0 = project(vertices[first + wrap(k + 2u, m, closed)].xyz);
        for (var o = 2u; o <= ahead; o++) {
            let c1 = project(vertices[first + wrap(k + o + 1u, m, closed)].xyz);
            let s = pixel_segment(c0, c1);
            if s.ok && nearer(segment_distance(x, s.a, s.b), own, wrap(k + o, m, true), k) {
                return false;
            }
            c0 = c1;
        }
    }
    if behind >= 2u {
        var c1 = project(vertices[first + back(k, 1u, m)].xyz);
        for (var o = 2u; o <= behind; o++) {
            let j = back(k, o, m);
            let c0 = project(vertices[first + j].xyz);
            let s = pixel_segment(c0, c1);
            if s.ok && nearer(segment_distance(x, s.a, s.b), own, j, k) {
                return false;
            }
            c1 = c0;
        }
    }
    return true;
}

@fragment
fn fs_stroke(in: StrokeOut) -> @location(0) vec4<f32> {
    return shade_stroke(in);
}

// Multisampled targets: reading the sample index makes the shader run once per sample, at the
// sample's position, so coverage (and hard edges without anti-aliasing) is resolved per sample.
@fragment
fn fs_stroke_samples(in: StrokeOut, @builtin(sample_index) sample: u32) -> @location(0) vec4<f32> {
    if sample >= 64u {
        discard;
    }
    return shade_stroke(in);
}

fn shade_stroke(in: StrokeOut) -> vec4<f32> {
    placement = in.placement.xyz;
    let x = in.clip.xy;
    let a = in.seg.xy;
    let b = in.seg.zw;
    let p = in.nbr.xy;
    let n = in.nbr.zw;
    let has_prev = (in.flags & HAS_PREV) != 0u;
    let has_next = (in.flags & HAS_NEXT) != 0u;
    let own = segment_distance(x, a, b);
    // Beyond the reach nothing is covered: skip the neighbours.
    if own >= in.shape.w {
        discard;
    }
    let k = in.curve.y;
    let m = in.curve.z;
    let closed = (in.curve.w & 1u) != 0u;
    let ahead = (in.curve.w >> 8u) & 255u;
    let behind = in.curve.w >> 16u;
    if has_prev && nearer(segment_distance(x, p, a), own, back(k, 1u, m), k) {
        discard;
    }
    if has_next && nearer(segment_distance(x, b, n), own, wrap(k + 1u, m, true), k) {
        discard;
    }
    if (ahead >= 2u || behind >= 2u) && !owns(x, own, in.curve.x, k, m, closed, ahead, behind) {
        discard;
    }
    // This segment is the nearest: `own` is the distance to the polyline, so the round-joined,
    // round-capped stroke has signed distance own − hw. Joins and caps change it only beyond
    // the segment's ends.
    let hw = in.shape.x;
    let limit = in.shape.y;
    let kind = in.flags & 3u;
    let cap = (in.flags >> 2u) & 3u;
    let t_prev = select(vec2<f32>(0.0), direction(a - p), has_prev);
    let t_next = select(vec2<f32>(0.0), direction(n - b), has_next);
    var t_own = direction(b - a);
    let len = length(b - a);
    if len <= TINY {
        t_own = select(t_next, t_prev, any(t_prev != vec2<f32>(0.0)));
    }
    let pointless = all(t_own == vec2<f32>(0.0));
    var sd = own - hw;
    if pointless {
        // A point (and its neighbours too), as SVG draws zero-length paths: a disc with round
        // caps, a square aligned with the x axis with square caps, nothing with butt caps.
        if cap == CAP_SQUARE {
            let d = abs(x - a);
            sd = max(d.x, d.y) - hw;
        } else if cap != CAP_ROUND {
            discard;
        }
    } else {
        let ra = x - a;
        if dot(ra, t_own) < 0.0 {
            if !has_prev {
                if cap != CAP_ROUND {
                    sd = cap_distance(ra, -t_own, hw, cap);
                }
            } else if kind != JOIN_ROUND && dot(ra, t_prev) > 0.0 && any(t_prev != vec2<f32>(0.0)) {
                sd = join(ra, t_prev, t_own, hw, kind, limit);
            }
        }
        let rb = x - b;
        if dot(rb, t_own) > 0.0 {
            if !has_next {
                if cap != CAP_ROUND {
                    sd = cap_distance(rb, t_own, hw, cap);
                }
            } else if kind != JOIN_ROUND && dot(rb, t_next) < 0.0 && any(t_next != vec2<f32>(0.0)) {
                sd = join(rb, t_own, t_next, hw, kind, limit);
            }
        }
    }
    let cov = coverage(sd);
    if cov <= 0.0 {
        discard;
    }
    let t = clamp(dot(x - a, t_own) / max(len, TINY), 0.0, 1.0);
    let color = mix(in.color_a, in.color_b, t);
    return output(color.rgb, color.a * cov * in.shape.z);
}

struct MarkerOut {
    @builtin(position) clip: vec4<f32>,
    // Centre in pixels, outer radius, ring thickness (0: filled).
    @location(0) @interpolate(flat) disc: vec4<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
}

@vertex
fn vs_marker(
    @builtin(vertex_index) index: u32,
    @location(0) position_radius: vec4<f32>,
    @location(1) color: vec4<f32>,
    @location(2) ring: vec4<f32>,
) -> MarkerOut {
    var out: MarkerOut;
    out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    let c = project(position_radius.xyz);
    if c.z < 0.0 {
        return out;
    }
    let centre = to_pixels(c);
    let r = position_radius.w;
    let reach = r + 1.0;
    let k = corner(index);
    out.clip = to_clip(centre.xy + mix(vec2<f32>(-reach), vec2<f32>(reach), k), centre.z);
    out.disc = vec4<f32>(centre.xy, r, ring.x);
    out.color = color;
    return out;
}

@fragment
fn fs_marker(in: MarkerOut) -> @location(0) vec4<f32> {
    return shade_marker(in);
}

@fragment
fn fs_marker_samples(in: MarkerOut, @builtin(sample_index) sample: u32) -> @location(0) vec4<f32> {
    if sample >= 64u {
        discard;
    }
    return shade_marker(in);
}

fn shade_marker(in: MarkerOut) -> vec4<f32> {
    let d = length(in.clip.xy - in.disc.xy);
    var sd = d - in.disc.z;
    if in.disc.w > 0.0 {
        sd = max(sd, in.disc.z - in.disc.w - d);
    }
    let cov = coverage(sd);
    if cov <= 0.0 {
        discard;
    }
    return output(to_linear(in.color.rgb), in.color.a * cov);
}
