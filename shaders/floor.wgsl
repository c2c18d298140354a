// Write floors for `bench`: kernels that store as many bytes as a tessellation, computing
// nothing, so the tessellator's throughput reads as a fraction of what the device can store.
//   per_vertex   one invocation per vertex, consecutive lanes on consecutive vertices;
//   per_segment  one invocation per segment writing its samples, the tessellator's pattern.

struct Floor {
    vertex_count: u32,
    segment_count: u32,
    // Segments per curve and samples per segment (per_segment; every curve alike).
    segments: u32,
    samples: u32,
}

@group(0) @binding(0) var<uniform> floor: Floor;
@group(0) @binding(1) var<storage, read_write> vertices: array<vec4<f32>>;

@compute @workgroup_size(64)
fn per_vertex(@builtin(global_invocation_id) gid: vec3<u32>,
              @builtin(num_workgroups) groups: vec3<u32>) {
    let i = global_index(gid, groups);
    if i >= floor.vertex_count {
        return;
    }
    vertices[i] = vec4<f32>(f32(i));
}

@compute @workgroup_size(64)
fn per_segment(@builtin(global_invocation_id) gid: vec3<u32>,
               @builtin(num_workgroups) groups: vec3<u32>) {
    let g = global_index(gid, groups);
    if g >= floor.segment_count {
        return;
    }
    let c = g / floor.segments;
    let seg = g - c * floor.segments;
    let first = c * (floor.segments * floor.samples + 1u) + seg * floor.samples;
    for (var k = 0u; k < floor.samples; k++) {
        vertices[first + k] = vec4<f32>(f32(first + k));
    }
    if seg + 1u == floor.segments {
        vertices[first + floor.samples] = vec4<f32>(f32(first));
    }
}
