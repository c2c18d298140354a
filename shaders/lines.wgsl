// Draws the tessellated vertices as 1-px line strips, straight from the compute output.

struct LineView {
    // clip.xy = position.xy * scale + offset, for positions relative to the camera origin
    scale: vec2<f32>,
    offset: vec2<f32>,
}

@group(0) @binding(0) var<uniform> view: LineView;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
}

@vertex
fn vs_main(@location(0) vertex: vec4<f32>, @location(1) color: vec4<f32>,
           @location(2) placement: vec4<f32>) -> VertexOut {
    var out: VertexOut;
    // The vertex is relative to its curve's origin, `placement` is that origin relative to the
    // camera origin.
    out.clip = vec4<f32>((vertex.xy + placement.xy) * view.scale + view.offset, 0.0, 1.0);
    out.color = color;
    return out;
}

// Whether the colour target stores linear light (`*Srgb` and float formats); set by the renderer.
override LINEAR_TARGET: bool = false;

// Colours are sRGB-encoded (CSS's hex colours): linear light for targets that store it, which
// encode on write, so a colour displays as its hex value on every target.
@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    if LINEAR_TARGET {
        return vec4<f32>(to_linear(in.color.rgb), in.color.a);
    }
    return in.color;
}
