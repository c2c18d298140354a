// Batched evaluation at times (the crowd case): one invocation per (curve, time) query gives
// position, velocity and acceleration by the mover's rule of `src/anim/mod.rs`: the segment
// holding the keyframe time (or curve parameter), or with arc-length spacing the point at arc
// length `L·ease((t − t0)/T)` found by Newton's method on a 16-piece length table; clamped to
// the ends, where the mover holds still. Segments are given as power coefficients
// `f(u) = a0 + a1·u + a2·u² + a3·u³` (`a = B·G`, formed on the CPU in f64).

struct Header {
    first: u32,
    segments: u32,
    // 1: keyframe times (derivatives per time unit); 2: arc-length spacing; 4: ease in-out.
    flags: u32,
    _pad: u32,
    t0: f32,
    t1: f32,
    length: f32,
    _pad2: f32,
}

// a0.w: start time, a1.w: duration, a2.w: arc length at the segment's start.
struct Segment {
    a0: vec4<f32>,
    a1: vec4<f32>,
    a2: vec4<f32>,
    a3: vec4<f32>,
}

struct Query {
    curve: u32,
    t: f32,
}

struct Out {
    position: vec4<f32>,
    velocity: vec4<f32>,
    acceleration: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> headers: array<Header>;
@group(0) @binding(1) var<storage, read> segments: array<Segment>;
// Per segment, the arc length from its start to the end of each of its 16 pieces.
@group(0) @binding(2) var<storage, read> tables: array<f32>;
@group(0) @binding(3) var<storage, read> queries: array<Query>;
@group(0) @binding(4) var<storage, read_write> outs: array<Out>;

const TIMES: u32 = 1u;
const ARC: u32 = 2u;
const EASE: u32 = 4u;

fn speed(s: Segment, u: f32) -> f32 {
    return length(s.a1.xyz + u * (2.0 * s.a2.xyz + u * 3.0 * s.a3.xyz));
}

// ∫_a^b |f′| by 5-point Gauss-Legendre.
fn gauss(s: Segment, a: f32, b: f32) -> f32 {
    let m = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let x1 = 0.5384693101056831;
    let x2 = 0.9061798459386640;
    return h * (0.5688888888888889 * speed(s, m)
        + 0.4786286704993665 * (speed(s, m - h * x1) + speed(s, m + h * x1))
        + 0.2369268850561891 * (speed(s, m - h * x2) + speed(s, m + h * x2)));
}

// The curve's last segment whose start time (or, `by_length`, start arc length) is at or
// below `v`, by binary search.
fn last_start(h: Header, v: f32, by_length: bool) -> u32 {
    var lo = 0u;
    var hi = h.segments - 1u;
    while lo < hi {
        let mid = (lo + hi + 1u) / 2u;
        let s = segments[h.first + mid];
        if select(s.a0.w, s.a2.w, by_length) <= v {
            lo = mid;
        } else {
            hi = mid - 1u;
        }
    }
    return h.first + lo;
}

@compute @workgroup_size(64)
fn eval_at(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = id.x + id.y * groups.x * 64u;
    if i >= arrayLength(&queries) || i >= arrayLength(&outs) {
        return;
    }
    let q = queries[i];
    var out: Out;
    if q.curve >= arrayLength(&headers) {
        outs[i] = out;
        return;
    }
    let h = headers[q.curve];
    if h.segments == 0u {
        outs[i] = out;
        return;
    }
    let inside = q.t >= h.t0 && q.t <= h.t1;
    var t = clamp(q.t, h.t0, h.t1);
    if !(q.t >= h.t0) {
        // Before the span, and NaN: the start.
        t = h.t0;
    }
    var seg = h.first;
    var u = 0.0;
    // ṡ, s̈ with respect to time (arc-length spacing).
    var ds = 0.0;
    var dds = 0.0;
    if (h.flags & ARC) != 0u {
        let span = h.t1 - h.t0;
        let x = (t - h.t0) / span;
        var f = x;
        var df = 1.0;
        var ddf = 0.0;
        if (h.flags & EASE) != 0u {
            f = x * x * (3.0 - 2.0 * x);
            df = 6.0 * x * (1.0 - x);
            ddf = 6.0 - 12.0 * x;
        }
        ds = h.length * df / span;
        dds = h.length * ddf / (span * span);
        let target_s = h.length * f;
        seg = last_start(h, target_s, true);
        let s = segments[seg];
        let r = target_s - s.a2.w;
        var p = 0u;
        while p + 1u < PIECES && tables[seg * PIECES + p] <= r {
            p += 1u;
        }
        let a = f32(p) / f32(PIECES);
        var below = 0.0;
        if p > 0u {
            below = tables[seg * PIECES + p - 1u];
        }
        var ulo = a;
        var uhi = a + 1.0 / f32(PIECES);
        u = 0.5 * (ulo + uhi);
        // Newton safeguarded by bisection, done when the length is within f32's noise of the
        // target (checked before the bracket moves, so a converged u stays put).
        for (var k = 0; k < 32; k++) {
            // Two Gauss-Legendre halves, as the tessellator's tables.
            let m = 0.5 * (a + u);
            let g = below + gauss(s, a, m) + gauss(s, m, u) - r;
            if abs(g) <= 2e-7 * h.length {
                break;
            }
            if g > 0.0 {
                uhi = u;
            } else {
                ulo = u;
            }
            let v = speed(s, u);
            var next = 0.5 * (ulo + uhi);
            if v > 0.0 {
                let n = u - g / v;
                if n >= ulo && n <= uhi {
                    next = n;
                }
            }
            u = next;
            if uhi - ulo <= 1e-7 {
                break;
            }
        }
        if x <= 0.0 {
            u = 0.0;
        } else if x >= 1.0 {
            u = 1.0;
        }
    } else {
        seg = last_start(h, t, false);
        let s = segments[seg];
        u = clamp((t - s.a0.w) / s.a1.w, 0.0, 1.0);
    }
    let s = segments[seg];
    let pos = s.a0.xyz + u * (s.a1.xyz + u * (s.a2.xyz + u * s.a3.xyz));
    var d1 = s.a1.xyz + u * (2.0 * s.a2.xyz + u * 3.0 * s.a3.xyz);
    var d2 = 2.0 * s.a2.xyz + 6.0 * u * s.a3.xyz;
    if (h.flags & ARC) != 0u {
        let v2 = dot(d1, d1);
        var tangent = vec3<f32>(0.0);
        var bend = vec3<f32>(0.0);
        if v2 > 0.0 {
            tangent = d1 / sqrt(v2);
            bend = (d2 - tangent * dot(tangent, d2)) / v2;
        }
        d1 = tangent * ds;
        d2 = tangent * dds + bend * ds * ds;
    } else if (h.flags & TIMES) != 0u {
        d1 = d1 / s.a1.w;
        d2 = d2 / (s.a1.w * s.a1.w);
    }
    if !inside {
        d1 = vec3<f32>(0.0);
        d2 = vec3<f32>(0.0);
    }
    out.position = vec4<f32>(pos, 0.0);
    out.velocity = vec4<f32>(d1, 0.0);
    out.acceleration = vec4<f32>(d2, 0.0);
    outs[i] = out;
}
