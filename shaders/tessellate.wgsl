// Evaluates f(u) = [1 u u² u³] · B · G for every segment of a batch of curves.
// One invocation per segment: the coefficients a_k = B·G are formed once, then each of the
// segment's S samples costs one Horner evaluation (no integer division per vertex).

struct CurveHeader {
    control_base: u32,
    stride: u32,
    segments: u32,
    samples: u32,
    vertex_base: u32,
    basis: u32,
    segment_base: u32,
    _pad: u32,
}

struct Params {
    curve_count: u32,
    segment_count: u32,
    _pad0: u32,
    _pad1: u32,
}

// bases[i][k] is row k of basis matrix i: the coefficients of u^k for the four geometry entries.
struct Basis {
    rows: array<vec4<f32>, 4>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> headers: array<CurveHeader>;
@group(0) @binding(2) var<storage, read> control: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> bases: array<Basis>;
@group(0) @binding(4) var<storage, read_write> vertices: array<vec4<f32>>;

const WORKGROUP: u32 = 64u;

// The curve owning global segment g: the last header with segment_base <= g.
fn find_curve(g: u32) -> u32 {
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

@compute @workgroup_size(64)
fn tessellate(@builtin(global_invocation_id) gid: vec3<u32>,
              @builtin(num_workgroups) groups: vec3<u32>) {
    // 2D dispatch when the segment count exceeds one dimension's workgroup limit.
    let g = gid.x + gid.y * groups.x * WORKGROUP;
    if g >= params.segment_count {
        return;
    }
    let h = headers[find_curve(g)];
    let seg = g - h.segment_base;
    let w = h.control_base + seg * h.stride;
    let geometry = mat4x3<f32>(control[w].xyz, control[w + 1u].xyz,
                               control[w + 2u].xyz, control[w + 3u].xyz);
    let b = bases[h.basis];
    let a0 = geometry * b.rows[0];
    let a1 = geometry * b.rows[1];
    let a2 = geometry * b.rows[2];
    let a3 = geometry * b.rows[3];
    let out = h.vertex_base + seg * h.samples;
    // The last segment also writes u = 1, the curve's final vertex.
    let count = h.samples + select(0u, 1u, seg + 1u == h.segments);
    let s = f32(h.samples);
    let first = f32(seg);
    for (var k = 0u; k < count; k++) {
        let u = f32(k) / s;
        let p = a0 + u * (a1 + u * (a2 + u * a3));
        vertices[out + k] = vec4<f32>(p, first + u);
    }
}
