// Evaluates every segment of a batch of curves: f(u) = [1 u u² u³] · B · G (or a Lagrange
// span's Chebyshev series, or for a rational curve N(u)/w(u) with [N; w] = [1 u u² u³]·B·G over
// homogeneous control values (w·P, w)), with optional derivatives and arc length.
//
// Entry points, in dispatch order:
//   measure     one invocation per segment: arc-length table (16 cumulative GL pieces);
//   accumulate  one invocation per curve: arc length at the start of each segment;
//   tessellate  one invocation per segment: its vertices (and derivatives, arc length).
// `measure` and `accumulate` run only when the batch needs arc lengths.
// One invocation per segment: the coefficients a_k = B·G are formed once, then each of the
// segment's samples costs one Horner evaluation (no integer division per vertex).

struct CurveHeader {
    control_base: u32,
    stride: u32,
    segments: u32,
    samples: u32,
    vertex_base: u32,
    basis: u32,
    segment_base: u32,
    flags: u32,
    sampling_base: u32,
    points: u32,
    vertex_count: u32,
    tolerance: f32,
}

struct Params {
    curve_count: u32,
    segment_count: u32,
    flags: u32,
    // Control values per curve (uniform-shape batches).
    control_step: u32,
    // Every curve's header but for its bases (uniform-shape batches).
    shape: CurveHeader,
}

// bases[i].rows[k] is row k of basis matrix i: the coefficients of u^k for the geometry entries.
struct Basis {
    rows: array<vec4<f32>, 4>,
}

// Explicit sample positions of one segment (frame sampling).
struct Sampling {
    first: u32,
    count: u32,
    u0: f32,
    du: f32,
}

// Derivatives of a vertex: velocity (w: arc length from the curve's start), acceleration.
struct Extra {
    velocity: vec4<f32>,
    acceleration: vec4<f32>,
}

const LAGRANGE: u32 = 1u;
const TIMED: u32 = 2u;
const FRAMES: u32 = 4u;
const ARC_LENGTH: u32 = 8u;
const EASE_IN_OUT: u32 = 16u;
const ADAPTIVE: u32 = 32u;
// Control values (w·P, w); each segment's fifth value holds its (start, duration).
const RATIONAL: u32 = 64u;
const RATIONAL_STRIDE: u32 = 5u;

const WANT_EXTRAS: u32 = 1u;
const SCAN: u32 = 2u;
const MAX_SAMPLES: u32 = 4096u;

// Pipeline specialisation (`Tessellator` picks one per batch): the header flags any curve of the
// batch has, and the params flags it may set. Branches of features a batch lacks become
// constant-false and the driver drops them; on lavapipe the untaken branches of a shared entry
// point cost 3–5×. Defaults: everything possible (the general pipeline).
override CURVE_FLAGS: u32 = 0xffffffffu;
override BATCH_FLAGS: u32 = 0xffffffffu;
// Every curve has the header `params.shape` (bases aside): a segment's curve is one division
// away, and no header is read from memory.
override UNIFORM_SHAPE: bool = false;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> headers: array<CurveHeader>;
@group(0) @binding(2) var<storage, read> control: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> bases: array<Basis>;
@group(0) @binding(4) var<storage, read> sampling: array<Sampling>;
@group(0) @binding(5) var<storage, read_write> vertices: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> extras: array<Extra>;
// [0, 16·segments): cumulative length of each segment at u = (q+1)/16;
// [16·segments, 17·segments): arc length of the curve at the segment's start.
@group(0) @binding(7) var<storage, read_write> lengths: array<f32>;
// Variable-length output (batches with adaptive curves): per-segment counts, then offsets.
@group(0) @binding(8) var<storage, read_write> offsets: array<u32>;

struct Eval {
    p: vec3<f32>,
    d1: vec3<f32>,
    d2: vec3<f32>,
}

// Power-basis coefficients a_k = Σ_j B[k][j] G_j of one segment.
struct Coeffs {
    a0: vec3<f32>,
    a1: vec3<f32>,
    a2: vec3<f32>,
    a3: vec3<f32>,
    // Rational segments: a0..a3 are the numerator's, w the denominator's coefficients.
    w: vec4<f32>,
    rational: bool,
}

// Whether the segment of `c` is rational (constant false when no curve of the batch is).
fn is_rational(c: Coeffs) -> bool {
    return (CURVE_FLAGS & RATIONAL) != 0u && c.rational;
}

// Whether curve header `h` has flag `f` (constant false when no curve of the batch has it).
fn has(h: CurveHeader, f: u32) -> bool {
    return (CURVE_FLAGS & f) != 0u && (h.flags & f) != 0u;
}

// Whether the dispatch has params flag `f`.
fn batch_has(f: u32) -> bool {
    return (BATCH_FLAGS & f) != 0u && (params.flags & f) != 0u;
}

// Header of curve c.
fn header(c: u32) -> CurveHeader {
    if UNIFORM_SHAPE {
        var h = params.shape;
        h.control_base = c * params.control_step;
        h.vertex_base = c * h.vertex_count;
        h.segment_base = c * h.segments;
        return h;
    }
    return headers[c];
}

// The curve owning global segment g.
fn find_curve(g: u32) -> u32 {
    if UNIFORM_SHAPE {
        return g / params.shape.segments;
    }
    // The last header with segment_base <= g.
    var lo = 0u;
    var hi = params.curve_count;
    while hi - lo > 1u {
        let mid = (lo + hi) / 2u;
        if headers[mid].segment_base <= g {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

fn coeffs(h: CurveHeader, seg: u32) -> Coeffs {
    let at = h.control_base + seg * h.stride;
    let geometry = mat4x3<f32>(control[at].xyz, control[at + 1u].xyz,
                               control[at + 2u].xyz, control[at + 3u].xyz);
    // Row by row: copying the whole array out of the buffer becomes a loop on lavapipe, and
    // every loop iteration counts against its per-invocation budget.
    let i = h.basis;
    var w = vec4<f32>(0.0);
    let rational = has(h, RATIONAL);
    if rational {
        let weights = vec4<f32>(control[at].w, control[at + 1u].w, control[at + 2u].w,
                                control[at + 3u].w);
        w = vec4<f32>(dot(weights, bases[i].rows[0]), dot(weights, bases[i].rows[1]),
                      dot(weights, bases[i].rows[2]), dot(weights, bases[i].rows[3]));
    }
    return Coeffs(geometry * bases[i].rows[0], geometry * bases[i].rows[1],
                  geometry * bases[i].rows[2], geometry * bases[i].rows[3], w, rational);
}

fn horner(c: Coeffs, u: f32) -> Eval {
    let p = c.a0 + u * (c.a1 + u * (c.a2 + u * c.a3));
    let d1 = c.a1 + u * (2.0 * c.a2 + 3.0 * u * c.a3);
    let d2 = 2.0 * c.a2 + 6.0 * u * c.a3;
    if is_rational(c) {
        // The quotient rule on f = N/w: f′ = (N′ − w′f)/w, f″ = (N″ − 2w′f′ − w″f)/w.
        let w = c.w.x + u * (c.w.y + u * (c.w.z + u * c.w.w));
        let dw = c.w.y + u * (2.0 * c.w.z + 3.0 * u * c.w.w);
        let ddw = 2.0 * c.w.z + 6.0 * u * c.w.w;
        let f = p / w;
        let f1 = (d1 - dw * f) / w;
        return Eval(f, f1, (d2 - 2.0 * dw * f1 - ddw * f) / w);
    }
    return Eval(p, d1, d2);
}

// f′(u) of a rational segment: (N′ − w′·N/w)/w.
fn rational_velocity(c: Coeffs, u: f32) -> vec3<f32> {
    let p = c.a0 + u * (c.a1 + u * (c.a2 + u * c.a3));
    let d1 = c.a1 + u * (2.0 * c.a2 + 3.0 * u * c.a3);
    let w = c.w.x + u * (c.w.y + u * (c.w.z + u * c.w.w));
    let dw = c.w.y + u * (2.0 * c.w.z + 3.0 * u * c.w.w);
    return (d1 - dw * (p / w)) / w;
}

// Lagrange span `span` at u from its n Chebyshev coefficients (at control_base + span·(2n − 1),
// prepared on the CPU in f64; its derivative's n − 1 follow them): q(u) = Σ c_k T_k(t),
// t = 2u − 1, by Clenshaw's recurrence
// b_k = c_k + 2t·b_{k+1} − b_{k+2}, q = c_0 + t·b_1 − b_2, differentiated twice alongside:
// b′_k = 2b_{k+1} + 2t·b′_{k+1} − b′_{k+2}, q′ = b_1 + t·b′_1 − b′_2 (d/dt; d/du = 2·d/dt),
// b″_k = 4b′_{k+1} + 2t·b″_{k+1} − b″_{k+2}, q″ = 2b′_1 + t·b″_1 − b″_2. One pass, no division.
fn lagrange(h: CurveHeader, span: u32, u: f32) -> Eval {
    let n = h.points;
    let base = h.control_base + span * (2u * n - 1u);
    let t = 2.0 * u - 1.0;
    let t2 = 2.0 * t;
    var b1 = vec3<f32>(0.0);
    var b2 = vec3<f32>(0.0);
    var d1 = vec3<f32>(0.0);
    var d2 = vec3<f32>(0.0);
    var e1 = vec3<f32>(0.0);
    var e2 = vec3<f32>(0.0);
    for (var k = n - 1u; k >= 1u; k--) {
        let c = control[base + k].xyz;
        let b = c + t2 * b1 - b2;
        let d = 2.0 * b1 + t2 * d1 - d2;
        let e = 4.0 * d1 + t2 * e1 - e2;
        b2 = b1;
        b1 = b;
        d2 = d1;
        d1 = d;
        e2 = e1;
        e1 = e;
    }
    let p = control[base].xyz + t * b1 - b2;
    let dp = b1 + t * d1 - d2;
    let ddp = 2.0 * d1 + t * e1 - e2;
    return Eval(p, 2.0 * dp, 4.0 * ddp);
}

fn eval_at(h: CurveHeader, seg: u32, u: f32) -> Eval {
    if has(h, LAGRANGE) {
        return lagrange(h, seg, u);
    }
    return horner(coeffs(h, seg), u);
}

// f′(u) = k·(b₁ + u·(b₂ + u·b₃)) of one cubic segment, with b₁ = a₁/k, b₂ = 2a₂/k, b₃ = 3a₃/k
// and k the largest |component| of a₁, 2a₂, 3a₃: formed once per segment, so that |f′| needs no
// per-node rescaling (coordinates may be as small as 1e-30 or as large as 1e18, whose squares
// would underflow or overflow f32).
struct Tangent {
    b1: vec3<f32>,
    b2: vec3<f32>,
    b3: vec3<f32>,
    k: f32,
    // The segment (rational ones take their speed from it).
    c: Coeffs,
}

fn max_abs(v: vec3<f32>) -> f32 {
    return max(abs(v.x), max(abs(v.y), abs(v.z)));
}

fn tangent(c: Coeffs) -> Tangent {
    let k = max(max_abs(c.a1), max(max_abs(2.0 * c.a2), max_abs(3.0 * c.a3)));
    if k == 0.0 {
        return Tangent(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), 0.0, c);
    }
    let r = 1.0 / k;
    return Tangent(c.a1 * r, 2.0 * c.a2 * r, 3.0 * c.a3 * r, k, c);
}

// |v| without overflow or underflow of the squares: scale by the largest component first.
fn safe_length(v: vec3<f32>) -> f32 {
    let s = max_abs(v);
    if s == 0.0 {
        return 0.0;
    }
    return s * length(v / s);
}

// |f′| of Lagrange span `span` at four parameters (quadrature nodes) at once: Clenshaw's
// recurrence on the derivative's n − 1 coefficients (dq/du, after the span's n), one lane per
// node, each coefficient read once for the four. On lavapipe the cost of a loop is in its
// iterations, not in their width.
fn lagrange_speeds(h: CurveHeader, span: u32, u: vec4<f32>) -> vec4<f32> {
    let n = h.points;
    let base = h.control_base + span * (2u * n - 1u) + n;
    let t = 2.0 * u - 1.0;
    let t2 = 2.0 * t;
    var x1 = vec4<f32>(0.0);
    var x2 = vec4<f32>(0.0);
    var y1 = vec4<f32>(0.0);
    var y2 = vec4<f32>(0.0);
    var z1 = vec4<f32>(0.0);
    var z2 = vec4<f32>(0.0);
    for (var k = n - 2u; k >= 1u; k--) {
        let c = control[base + k];
        let x = c.x + t2 * x1 - x2;
        let y = c.y + t2 * y1 - y2;
        let z = c.z + t2 * z1 - z2;
        x2 = x1;
        x1 = x;
        y2 = y1;
        y1 = y;
        z2 = z1;
        z1 = z;
    }
    let c0 = control[base];
    let qx = c0.x + t * x1 - x2;
    let qy = c0.y + t * y1 - y2;
    let qz = c0.z + t * z1 - z2;
    return vec4<f32>(safe_length(vec3<f32>(qx.x, qy.x, qz.x)),
                     safe_length(vec3<f32>(qx.y, qy.y, qz.y)),
                     safe_length(vec3<f32>(qx.z, qy.z, qz.z)),
                     safe_length(vec3<f32>(qx.w, qy.w, qz.w)));
}

// |f′(u)| of a cubic segment whose derivative form is `t`.
fn speed(t: Tangent, u: f32) -> f32 {
    if is_rational(t.c) {
        return safe_length(rational_velocity(t.c, u));
    }
    return t.k * length(t.b1 + u * (t.b2 + u * t.b3));
}

// ∫_a^b |f′(u)| du of a cubic segment by 5-point Gauss-Legendre. Unrolled: lavapipe ends any
// loop after 65535 iterations per invocation, and this one runs for every quadrature of every
// vertex.
fn gauss5(t: Tangent, a: f32, b: f32) -> f32 {
    let mid = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let x1 = 0.5384693101056831 * half;
    let x2 = 0.9061798459386640 * half;
    let sum = 0.5688888888888889 * speed(t, mid)
        + 0.4786286704993665 * (speed(t, mid + x1) + speed(t, mid - x1))
        + 0.2369268850561891 * (speed(t, mid + x2) + speed(t, mid - x2));
    return sum * half;
}

// ∫_a^b |f′(u)| du as two 5-point Gauss-Legendre halves: halving the step near a cusp (where
// |f′| has a kink) cuts the error fourfold. Lagrange curves evaluate the ten nodes four at a time.
fn integrate(h: CurveHeader, seg: u32, t: Tangent, a: f32, b: f32) -> f32 {
    let mid = 0.5 * (a + b);
    if !has(h, LAGRANGE) {
        return gauss5(t, a, mid) + gauss5(t, mid, b);
    }
    let q = 0.25 * (b - a);
    let m1 = a + q;
    let m2 = b - q;
    let x1 = 0.5384693101056831 * q;
    let x2 = 0.9061798459386640 * q;
    let w0 = 0.5688888888888889;
    let w1 = 0.4786286704993665;
    let w2 = 0.2369268850561891;
    // The ten nodes in three groups of four (the last two slots repeat a node, weight 0).
    let v0 = lagrange_speeds(h, seg, vec4<f32>(m1 - x2, m1 - x1, m1, m1 + x1));
    let v1 = lagrange_speeds(h, seg, vec4<f32>(m1 + x2, m2 - x2, m2 - x1, m2));
    let v2 = lagrange_speeds(h, seg, vec4<f32>(m2 + x1, m2 + x2, m2, m2));
    let sum = dot(v0, vec4<f32>(w2, w1, w0, w1)) + dot(v1, vec4<f32>(w2, w2, w1, w0))
        + dot(v2, vec4<f32>(w1, w2, 0.0, 0.0));
    return sum * q;
}

// Arc length of segment g (global index) from u = 0 to u.
// At the table's nodes (every sample when S divides 16) it is a lookup.
fn local_length(h: CurveHeader, seg: u32, t: Tangent, g: u32, u: f32) -> f32 {
    if u >= 1.0 {
        return lengths[g * PIECES + PIECES - 1u];
    }
    let q = min(u32(u * f32(PIECES)), PIECES - 1u);
    var s = 0.0;
    if q > 0u {
        s = lengths[g * PIECES + q - 1u];
    }
    let node = f32(q) / f32(PIECES);
    if u <= node {
        return s;
    }
    return s + integrate(h, seg, t, node, u);
}

@compute @workgroup_size(64)
fn measure(@builtin(global_invocation_id) gid: vec3<u32>,
           @builtin(num_workgroups) groups: vec3<u32>) {
    let g = global_index(gid, groups);
    if g >= params.segment_count {
        return;
    }
    let h = header(find_curve(g));
    let seg = g - h.segment_base;
    let t = tangent(coeffs(h, seg));
    var s = 0.0;
    // A bound the compiler cannot see: unrolled, the 16 pieces would inline 160 copies of
    // |f′| (a loop of its own for Lagrange curves), and lavapipe runs that code slower.
    let pieces = select(PIECES, 0u, params.segment_count == 0u);
    for (var q = 0u; q < pieces; q++) {
        s += integrate(h, seg, t, f32(q) / f32(PIECES), f32(q + 1u) / f32(PIECES));
        lengths[g * PIECES + q] = s;
    }
    // Flags the curves' first segments for `accumulate` (which overwrites the slot).
    lengths[params.segment_count * PIECES + g] = select(0.0, 1.0, seg == 0u);
}

// --- Arc length at each segment's start: a segmented exclusive scan of the segments' lengths,
// restarting at every curve's first segment (flagged by `measure`). Reduce-then-scan like the
// vertex offsets: blocks of SCAN_BLOCK segments scan themselves, one workgroup then scans the
// blocks' carries; no invocation walks a curve's segments, so a curve may have any number of
// segments. Slot layout after the tables: per segment the length from its curve's start, or
// (for segments whose curve began in an earlier block) from the block's start; then per block
// the carry into it (`length_before` adds it).

var<workgroup> seg_flags: array<u32, 256>;
var<workgroup> seg_sums: array<f32, 256>;

struct Run {
    // Whether a curve starts within the run, and the length since the last start (or since the
    // run's start when none does).
    restarts: u32,
    sum: f32,
}

// The run `a` followed by the run `b`.
fn join(a: Run, b: Run) -> Run {
    return Run(a.restarts | b.restarts, select(a.sum + b.sum, b.sum, b.restarts != 0u));
}

// Exclusive segmented scan of the lanes' runs (Hillis-Steele in workgroup memory); returns the
// run of the lanes before this one and the workgroup's whole run. Uniform control flow only.
fn workgroup_runs(lid: u32, run: Run) -> array<Run, 2> {
    seg_flags[lid] = run.restarts;
    seg_sums[lid] = run.sum;
    workgroupBarrier();
    for (var d = 1u; d < SCAN_LANES; d = d * 2u) {
        var before = Run(0u, 0.0);
        if lid >= d {
            before = Run(seg_flags[lid - d], seg_sums[lid - d]);
        }
        workgroupBarrier();
        let joined = join(before, Run(seg_flags[lid], seg_sums[lid]));
        seg_flags[lid] = joined.restarts;
        seg_sums[lid] = joined.sum;
        workgroupBarrier();
    }
    var before = Run(0u, 0.0);
    if lid > 0u {
        before = Run(seg_flags[lid - 1u], seg_sums[lid - 1u]);
    }
    let total = Run(seg_flags[SCAN_LANES - 1u], seg_sums[SCAN_LANES - 1u]);
    workgroupBarrier();
    return array<Run, 2>(before, total);
}

@compute @workgroup_size(256)
fn accumulate(@builtin(workgroup_id) wid: vec3<u32>,
              @builtin(local_invocation_index) lid: u32,
              @builtin(num_workgroups) groups: vec3<u32>) {
    let block = wid.x + wid.y * groups.x;
    let n = params.segment_count;
    let starts_at = n * PIECES;
    var lens: array<f32, 4>;
    var starts: array<bool, 4>;
    var run = Run(0u, 0.0);
    for (var i = 0u; i < SCAN_ITEMS; i++) {
        let g = block * SCAN_BLOCK + lid * SCAN_ITEMS + i;
        lens[i] = 0.0;
        starts[i] = false;
        if g < n {
            lens[i] = lengths[g * PIECES + PIECES - 1u];
            starts[i] = lengths[starts_at + g] > 0.5;
        }
        run = join(run, Run(select(0u, 1u, starts[i]), lens[i]));
    }
    let r = workgroup_runs(lid, run);
    if block >= block_count() {
        return;
    }
    var s = r[0].sum;
    for (var i = 0u; i < SCAN_ITEMS; i++) {
        let g = block * SCAN_BLOCK + lid * SCAN_ITEMS + i;
        if starts[i] {
            s = 0.0;
        }
        if g < n {
            lengths[starts_at + g] = s;
        }
        s += lens[i];
    }
    if lid == 0u {
        lengths[starts_at + n + 2u * block] = r[1].sum;
        lengths[starts_at + n + 2u * block + 1u] = f32(r[1].restarts);
    }
}

@compute @workgroup_size(256)
fn accumulate_blocks(@builtin(local_invocation_index) lid: u32) {
    let blocks = block_count();
    let at = params.segment_count * (PIECES + 1u);
    var carry = Run(0u, 0.0);
    for (var start = 0u; start < blocks; start += SCAN_LANES) {
        let i = start + lid;
        var run = Run(0u, 0.0);
        if i < blocks {
            run = Run(select(0u, 1u, lengths[at + 2u * i + 1u] > 0.5), lengths[at + 2u * i]);
        }
        let r = workgroup_runs(lid, run);
        if i < blocks {
            // What flows into block i from the blocks before it.
            lengths[at + 2u * i] = join(carry, r[0]).sum;
        }
        carry = join(carry, r[1]);
    }
}

// Arc length of curve h from its start to the start of its segment g (global index).
fn length_before(h: CurveHeader, g: u32) -> f32 {
    let block = g / SCAN_BLOCK;
    let at = params.segment_count * PIECES;
    var s = lengths[at + g];
    if h.segment_base < block * SCAN_BLOCK {
        s += lengths[at + params.segment_count + 2u * block];
    }
    return s;
}

// (start, duration) of a timed segment: per-segment Hermite data carries them in the w of its
// first two control values, rational segments in their fifth value.
fn segment_time(h: CurveHeader, seg: u32) -> vec2<f32> {
    let at = h.control_base + seg * h.stride;
    if has(h, RATIONAL) {
        return control[at + RATIONAL_STRIDE - 1u].xy;
    }
    return vec2<f32>(control[at].w, control[at + 1u].w);
}

// Writes vertex `index` (absolute) of curve `h` from the evaluation of segment `seg` at u.
fn emit(h: CurveHeader, seg: u32, u: f32, index: u32, e: Eval, s: f32) {
    var param = f32(seg) + u;
    var d1 = e.d1;
    var d2 = e.d2;
    if has(h, TIMED) {
        // Per-segment Hermite data carries (start time, duration) in the w of its first two
        // control values; derivatives become d/dt = (d/du) / duration.
        let time = segment_time(h, seg);
        let start = time.x;
        let duration = time.y;
        param = start + u * duration;
        d1 = d1 / duration;
        d2 = d2 / (duration * duration);
    }
    vertices[index] = vec4<f32>(e.p, param);
    if batch_has(WANT_EXTRAS) {
        extras[index] = Extra(vec4<f32>(d1, s), vec4<f32>(d2, 0.0));
    }
}

// The segment of curve h holding arc length `wanted`, and u there (Newton on the table piece).
fn invert(h: CurveHeader, wanted: f32) -> vec2<f32> {
    var lo = 0u;
    var hi = h.segments;
    while hi - lo > 1u {
        let mid = (lo + hi) / 2u;
        if length_before(h, h.segment_base + mid) <= wanted {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let seg = lo;
    let g = h.segment_base + seg;
    let t = tangent(coeffs(h, seg));
    let r = wanted - length_before(h, g);
    // The first table piece whose end reaches r (binary search: 4 steps).
    var q = 0u;
    var q_hi = PIECES - 1u;
    while q < q_hi {
        let mid = (q + q_hi) / 2u;
        if lengths[g * PIECES + mid] < r {
            q = mid + 1u;
        } else {
            q_hi = mid;
        }
    }
    var s_lo = 0.0;
    if q > 0u {
        s_lo = lengths[g * PIECES + q - 1u];
    }
    let s_hi = lengths[g * PIECES + q];
    let u_lo = f32(q) / f32(PIECES);
    let u_hi = f32(q + 1u) / f32(PIECES);
    var u = u_lo;
    if s_hi > s_lo {
        u = u_lo + clamp((r - s_lo) / (s_hi - s_lo), 0.0, 1.0) / f32(PIECES);
    }
    // Newton's method safeguarded by bisection: the bracket [a, b] always holds the root.
    var a = u_lo;
    var b = u_hi;
    for (var it = 0u; it < 6u; it++) {
        let f = s_lo + integrate(h, seg, t, u_lo, u) - r;
        if f == 0.0 {
            break;
        }
        if f > 0.0 {
            b = u;
        } else {
            a = u;
        }
        var v = speed(t, u);
        if has(h, LAGRANGE) {
            v = safe_length(lagrange(h, seg, u).d1);
        }
        let newton = u - f / v;
        if v > 0.0 && newton >= a && newton <= b {
            u = newton;
        } else {
            u = 0.5 * (a + b);
        }
    }
    return vec2<f32>(f32(seg), u);
}

// Samples of segment `seg`: S, or Wang's formula for an adaptive curve:
// n = ⌈√(0.75·M/tol)⌉ with M = max(|a₂/3|, |a₂/3 + a₃|), the Bézier second differences.
fn samples_of(h: CurveHeader, seg: u32) -> u32 {
    if !has(h, ADAPTIVE) {
        return h.samples;
    }
    let c = coeffs(h, seg);
    var n = 0.0;
    if is_rational(c) {
        n = ceil(sqrt(rational_bound(c) / (8.0 * h.tolerance)));
    } else {
        let m = max(safe_length(c.a2 / 3.0), safe_length(c.a2 / 3.0 + c.a3));
        n = ceil(sqrt(0.75 * m / h.tolerance));
    }
    // NaN-safe clamp to 1 ..= MAX_SAMPLES.
    return u32(select(1.0, min(n, f32(MAX_SAMPLES)), n >= 1.0));
}

// Bézier points of the cubic with power coefficients (a0, a1, a2, a3).
fn bezier4(a0: vec4<f32>, a1: vec4<f32>, a2: vec4<f32>, a3: vec4<f32>) -> array<vec4<f32>, 4> {
    return array<vec4<f32>, 4>(a0, a0 + a1 / 3.0, a0 + (2.0 * a1 + a2) / 3.0, a0 + a1 + a2 + a3);
}

// D₂ ≥ max |f″| of a rational segment (`plan::rational_samples`): with the homogeneous Bézier
// points (b_j, ω_j), c = b_0/ω_0, R = max|b_j/ω_j − c|, ω = min ω_j, Ñ_j = b_j − ω_j c:
// D₁ = (3·max|ΔÑ| + 3·max|Δω|·R)/ω, D₂ = (6·max|Δ²Ñ| + 2·3·max|Δω|·D₁ + 6·max|Δ²ω|·R)/ω.
fn rational_bound(c: Coeffs) -> f32 {
    let b = bezier4(vec4<f32>(c.a0, c.w.x), vec4<f32>(c.a1, c.w.y), vec4<f32>(c.a2, c.w.z),
                    vec4<f32>(c.a3, c.w.w));
    let centre = b[0].xyz / b[0].w;
    let n0 = b[0].xyz - b[0].w * centre;
    let n1 = b[1].xyz - b[1].w * centre;
    let n2 = b[2].xyz - b[2].w * centre;
    let n3 = b[3].xyz - b[3].w * centre;
    let r = max(max(safe_length(b[1].xyz / b[1].w - centre), safe_length(b[2].xyz / b[2].w - centre)),
                safe_length(b[3].xyz / b[3].w - centre));
    let low = min(min(b[0].w, b[1].w), min(b[2].w, b[3].w));
    let dn = 3.0 * max(max(safe_length(n1 - n0), safe_length(n2 - n1)), safe_length(n3 - n2));
    let ddn = 6.0 * max(safe_length(n2 - 2.0 * n1 + n0), safe_length(n3 - 2.0 * n2 + n1));
    let dw = 3.0 * max(max(abs(b[1].w - b[0].w), abs(b[2].w - b[1].w)), abs(b[3].w - b[2].w));
    let ddw = 6.0 * max(abs(b[2].w - 2.0 * b[1].w + b[0].w), abs(b[3].w - 2.0 * b[2].w + b[1].w));
    let d1 = (dn + dw * r) / low;
    return (ddn + 2.0 * dw * d1 + ddw * r) / low;
}

// Vertices segment `seg` writes.
fn vertices_of(h: CurveHeader, seg: u32) -> u32 {
    if has(h, FRAMES) {
        return sampling[h.sampling_base + seg].count;
    }
    return samples_of(h, seg) + select(0u, 1u, seg + 1u == h.segments);
}

// Index of the first vertex of segment g (global) of curve h.
fn segment_start(h: CurveHeader, g: u32, seg: u32) -> u32 {
    if batch_has(SCAN) {
        return offsets[g];
    }
    if has(h, FRAMES) {
        return h.vertex_base + sampling[h.sampling_base + seg].first;
    }
    return h.vertex_base + seg * h.samples;
}

// Index of the curve's first vertex.
fn curve_start(h: CurveHeader) -> u32 {
    if batch_has(SCAN) {
        return offsets[h.segment_base];
    }
    return h.vertex_base;
}

// --- Placing variable-length output: counts, then an exclusive scan (reduce-then-scan: three
// passes, no inter-workgroup communication within a pass, so no forward-progress guarantee is
// needed). offsets[0..N) holds the counts, then the offsets; offsets[N] the total; block sums
// follow from N + 1.

@compute @workgroup_size(64)
fn count(@builtin(global_invocation_id) gid: vec3<u32>,
         @builtin(num_workgroups) groups: vec3<u32>) {
    let g = global_index(gid, groups);
    if g >= params.segment_count {
        return;
    }
    let h = header(find_curve(g));
    offsets[g] = vertices_of(h, g - h.segment_base);
}

const SCAN_LANES: u32 = 256u;
const SCAN_ITEMS: u32 = 4u;
const SCAN_BLOCK: u32 = 1024u;
var<workgroup> scan_sums: array<u32, 256>;

// Exclusive prefix of `value` over the workgroup's lanes (Hillis-Steele in workgroup memory);
// returns (prefix, workgroup total). Must be called in uniform control flow.
fn workgroup_scan(lid: u32, value: u32) -> vec2<u32> {
    scan_sums[lid] = value;
    workgroupBarrier();
    for (var d = 1u; d < SCAN_LANES; d = d * 2u) {
        var add = 0u;
        if lid >= d {
            add = scan_sums[lid - d];
        }
        workgroupBarrier();
        scan_sums[lid] += add;
        workgroupBarrier();
    }
    let inclusive = scan_sums[lid];
    let total = scan_sums[SCAN_LANES - 1u];
    workgroupBarrier();
    return vec2<u32>(inclusive - value, total);
}

fn block_count() -> u32 {
    return (params.segment_count + SCAN_BLOCK - 1u) / SCAN_BLOCK;
}

@compute @workgroup_size(256)
fn scan_reduce(@builtin(workgroup_id) wid: vec3<u32>,
               @builtin(local_invocation_index) lid: u32,
               @builtin(num_workgroups) groups: vec3<u32>) {
    let block = wid.x + wid.y * groups.x;
    var sum = 0u;
    for (var i = 0u; i < SCAN_ITEMS; i++) {
        let g = block * SCAN_BLOCK + lid * SCAN_ITEMS + i;
        if g < params.segment_count {
            sum += offsets[g];
        }
    }
    let r = workgroup_scan(lid, sum);
    if lid == 0u && block < block_count() {
        offsets[params.segment_count + 1u + block] = r.y;
    }
}

@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_index) lid: u32) {
    let blocks = block_count();
    let base = params.segment_count + 1u;
    var carry = 0u;
    for (var start = 0u; start < blocks; start += SCAN_LANES) {
        let i = start + lid;
        var v = 0u;
        if i < blocks {
            v = offsets[base + i];
        }
        let r = workgroup_scan(lid, v);
        if i < blocks {
            offsets[base + i] = carry + r.x;
        }
        carry += r.y;
    }
    if lid == 0u {
        offsets[params.segment_count] = carry;
    }
}

@compute @workgroup_size(256)
fn scan_apply(@builtin(workgroup_id) wid: vec3<u32>,
              @builtin(local_invocation_index) lid: u32,
              @builtin(num_workgroups) groups: vec3<u32>) {
    let block = wid.x + wid.y * groups.x;
    var items: array<u32, 4>;
    var sum = 0u;
    for (var i = 0u; i < SCAN_ITEMS; i++) {
        let g = block * SCAN_BLOCK + lid * SCAN_ITEMS + i;
        items[i] = 0u;
        if g < params.segment_count {
            items[i] = offsets[g];
        }
        sum += items[i];
    }
    let r = workgroup_scan(lid, sum);
    if block >= block_count() {
        return;
    }
    var running = offsets[params.segment_count + 1u + block] + r.x;
    for (var i = 0u; i < SCAN_ITEMS; i++) {
        let g = block * SCAN_BLOCK + lid * SCAN_ITEMS + i;
        if g < params.segment_count {
            offsets[g] = running;
        }
        running += items[i];
    }
}

@compute @workgroup_size(64)
fn tessellate(@builtin(global_invocation_id) gid: vec3<u32>,
              @builtin(num_workgroups) groups: vec3<u32>) {
    let g = global_index(gid, groups);
    if g >= params.segment_count {
        return;
    }
    let h = header(find_curve(g));
    let seg = g - h.segment_base;
    let want_s = batch_has(WANT_EXTRAS);
    let last = seg + 1u == h.segments;

    if has(h, ARC_LENGTH) {
        // This invocation writes the vertex slots of segment `seg` in the uniform layout, each at
        // its share of the curve's (eased) length.
        let end = h.segment_base + h.segments - 1u;
        let total = length_before(h, end) + lengths[end * PIECES + PIECES - 1u];
        var count = h.samples + select(0u, 1u, last);
        var first = seg * h.samples;
        let n = f32(h.vertex_count - 1u);
        let start = curve_start(h);
        // With frames: the segment's share of the frames, vertex j at x = j·Δ/T of the span.
        let frames = has(h, FRAMES);
        var f = Sampling(0u, 0u, 0.0, 0.0);
        if frames {
            f = sampling[h.sampling_base + seg];
            count = f.count;
            first = f.first;
        }
        for (var k = 0u; k < count; k++) {
            let index = first + k;
            var x = f32(index) / n;
            if frames {
                x = min(f.u0 + f32(k) * f.du, 1.0);
            }
            let at_end = select(index == h.vertex_count - 1u, x >= 1.0, frames);
            if has(h, EASE_IN_OUT) {
                x = x * x * (3.0 - 2.0 * x);
            }
            let wanted = total * x;
            var at = invert(h, wanted);
            if index == 0u {
                at = vec2<f32>(0.0, 0.0);
            } else if at_end {
                at = vec2<f32>(f32(h.segments - 1u), 1.0);
            }
            let s_seg = u32(at.x);
            emit(h, s_seg, at.y, start + index, eval_at(h, s_seg, at.y), wanted);
        }
        return;
    }

    let first = segment_start(h, g, seg);
    let samples = samples_of(h, seg);
    var count = samples + select(0u, 1u, last);
    var u0 = 0.0;
    var du = 1.0 / f32(samples);
    if has(h, FRAMES) {
        let f = sampling[h.sampling_base + seg];
        count = f.count;
        u0 = f.u0;
        du = f.du;
    }
    var s0 = 0.0;
    if want_s {
        s0 = length_before(h, g);
    }
    // Lagrange curves read these (unused) coefficients from values within the buffer's padding.
    let c = coeffs(h, seg);
    let t = tangent(c);
    if has(h, LAGRANGE) {
        for (var k = 0u; k < count; k++) {
            var u = u0 + f32(k) * du;
            if !has(h, FRAMES) {
                u = f32(k) / f32(samples);
            }
            var s = 0.0;
            if want_s {
                s = s0 + local_length(h, seg, t, g, u);
            }
            emit(h, seg, u, first + k, lagrange(h, seg, u), s);
        }
        return;
    }
    if !want_s && !has(h, FRAMES) && has(h, TIMED) {
        // Positions only on timed segments (knot spans, keyed curves): the same loop with the
        // segment's (start, duration) read once, rational segments divided by w(u).
        let step = 1.0 / f32(samples);
        let time = segment_time(h, seg);
        let start = time.x;
        let duration = time.y;
        for (var k = 0u; k < samples; k++) {
            let u = f32(k) * step;
            var p = c.a0 + u * (c.a1 + u * (c.a2 + u * c.a3));
            if is_rational(c) {
                p = p / (c.w.x + u * (c.w.y + u * (c.w.z + u * c.w.w)));
            }
            vertices[first + k] = vec4<f32>(p, start + u * duration);
        }
        if last {
            // As the general loop writes it: Horner at u = 1.
            vertices[first + samples] = vec4<f32>(horner(c, 1.0).p, start + duration);
        }
        return;
    }
    if !want_s && !has(h, FRAMES) && !has(h, TIMED) {
        // The common case, kept free of per-vertex branches and divisions: uniform samples,
        // positions only.
        let step = 1.0 / f32(samples);
        let base = f32(seg);
        for (var k = 0u; k < samples; k++) {
            let u = f32(k) * step;
            let p = c.a0 + u * (c.a1 + u * (c.a2 + u * c.a3));
            vertices[first + k] = vec4<f32>(p, base + u);
        }
        if last {
            // u = 1 exactly: the curve's final vertex.
            vertices[first + samples] = vec4<f32>(c.a0 + c.a1 + c.a2 + c.a3, base + 1.0);
        }
        return;
    }
    let step = 1.0 / f32(samples);
    for (var k = 0u; k < count; k++) {
        // The common case's samples, u = k·(1/S), and u = 1 exactly at the curve's end: a file
        // with derivatives holds the very positions and parameters of one without.
        var u = select(f32(k) * step, 1.0, k == samples);
        if has(h, FRAMES) {
            u = u0 + f32(k) * du;
        }
        var s = 0.0;
        if want_s {
            s = s0 + local_length(h, seg, t, g, u);
        }
        var e = horner(c, u);
        if k == samples && !has(h, FRAMES) && !has(h, TIMED) {
            // The final vertex summed as the common case sums it.
            e.p = c.a0 + c.a1 + c.a2 + c.a3;
        }
        emit(h, seg, u, first + k, e, s);
    }
}
