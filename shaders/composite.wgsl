// Coverage strips composited by the GPU: one instanced quad per strip (a run of pixels in one
// row), its colour premultiplied, blended source-over (One, OneMinusSrcAlpha) in the order drawn.

struct Strip {
    x: u32,
    y: u32,
    len: u32,
    // Solid: first coverage byte in `alphas`; else first colour in `colors`.
    offset: u32,
    // Premultiplied RGBA8 of a solid strip (r in the low byte); 0: per-pixel colours.
    color: u32,
}

struct Target {
    size: vec2<f32>,
    // 1: the target stores linear light (an *Srgb format): decode the sRGB-encoded colours.
    linear: u32,
    _pad: u32,
}

@group(0) @binding(0) var<storage, read> strips: array<Strip>;
@group(0) @binding(1) var<storage, read> alphas: array<u32>;
@group(0) @binding(2) var<storage, read> colors: array<u32>;
@group(0) @binding(3) var<uniform> target_: Target;

struct Out {
    @builtin(position) position: vec4<f32>,
    @location(0) @interpolate(flat) strip: u32,
}

@vertex
fn vs(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> Out {
    let s = strips[i];
    let corner = vec2<f32>(f32(v & 1u), f32(v >> 1u));
    let px = vec2<f32>(f32(s.x) + corner.x * f32(s.len), f32(s.y) + corner.y);
    let ndc = vec2<f32>(px.x / target_.size.x * 2.0 - 1.0, 1.0 - px.y / target_.size.y * 2.0);
    var out: Out;
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    out.strip = i;
    return out;
}

@fragment
fn fs(in: Out) -> @location(0) vec4<f32> {
    let s = strips[in.strip];
    let i = u32(in.position.x) - s.x;
    var c: vec4<f32>;
    if s.color != 0u {
        let k = s.offset + i;
        let a = f32((alphas[k / 4u] >> (8u * (k % 4u))) & 255u) / 255.0;
        c = unpack4x8unorm(s.color) * a;
    } else {
        c = unpack4x8unorm(colors[s.offset + i]);
    }
    if target_.linear == 1u && c.a > 0.0 {
        c = vec4<f32>(to_linear(c.rgb / c.a) * c.a, c.a);
    }
    return c;
}
