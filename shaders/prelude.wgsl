// What more than one shader needs, prepended to each shader's source where its pipeline is made
// (`concat!(include_str!("prelude.wgsl"), include_str!(...))`); no shader redefines these names.

// Threads of a compute workgroup.
const WORKGROUP: u32 = 64u;
// Pieces of the per-segment arc-length table (`lower::LENGTH_PIECES`).
const PIECES: u32 = 16u;

// The invocation's index in a 2D dispatch (a count beyond one dimension's workgroup limit).
fn global_index(gid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return gid.x + gid.y * groups.x * WORKGROUP;
}

// sRGB-encoded values to linear light and back (the sRGB transfer function).
fn to_linear(c: vec3<f32>) -> vec3<f32> {
    return select(pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c / 12.92, c <= vec3<f32>(0.04045));
}

fn to_srgb(c: vec3<f32>) -> vec3<f32> {
    let l = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(1.055 * pow(l, vec3<f32>(1.0 / 2.4)) - 0.055, l * 12.92, l <= vec3<f32>(0.0031308));
}

