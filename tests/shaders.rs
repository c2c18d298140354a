//! Every WGSL file parses and validates with naga (no GPU needed), and the structs the shaders
//! declare have the layout of their Rust twins.

mod common;

use splinetess::batch::{CurveHeader, Params, SegmentSampling};
use splinetess::gpu::{FrameUniform, ViewUniform};
use splinetess::layout::StyleRecord;
use splinetess::vertex::{Extra, Vertex};

fn module(path: &std::path::Path) -> naga::Module {
    let text = std::fs::read_to_string(path).unwrap();
    let module = naga::front::wgsl::parse_str(&text)
        .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&text)));
    // Per-sample shading (`@builtin(sample_index)`) is the one capability used: the stroke
    // shader's entry points for multisampled targets.
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::MULTISAMPLED_SHADING,
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&text)));
    module
}

#[test]
fn every_shader_validates() {
    let dir = common::repo_file("shaders");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            module(&path);
            count += 1;
        }
    }
    assert!(
        count >= 2,
        "expected the compute and render shaders, found {count}"
    );
}

/// Size and member offsets of the WGSL struct `name`.
fn layout(module: &naga::Module, name: &str) -> (u32, Vec<u32>) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    for (handle, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                assert_eq!(layouter[handle].size, *span);
                return (*span, members.iter().map(|m| m.offset).collect());
            }
        }
    }
    panic!("struct {name} not found");
}

/// Asserts that WGSL struct `$wgsl` in `$module` has the size of `$rust` and, member by member,
/// the offsets of the listed Rust fields.
macro_rules! same_layout {
    ($module:expr, $wgsl:literal, $rust:ty, [$($field:ident),*]) => {{
        let (size, offsets) = layout(&$module, $wgsl);
        assert_eq!(size as usize, std::mem::size_of::<$rust>(), "size of {}", $wgsl);
        let rust: Vec<usize> = vec![$(std::mem::offset_of!($rust, $field)),*];
        let wgsl: Vec<usize> = offsets.iter().map(|o| *o as usize).collect();
        assert_eq!(wgsl, rust, "member offsets of {}", $wgsl);
    }};
}

#[test]
fn rust_structs_match_wgsl_layouts() {
    let root = common::repo_file("shaders");
    let tess = module(&root.join("tessellate.wgsl"));
    same_layout!(
        tess,
        "CurveHeader",
        CurveHeader,
        [
            control_base,
            stride,
            segments,
            samples,
            vertex_base,
            basis,
            segment_base,
            flags,
            sampling_base,
            points,
            vertex_count,
            tolerance
        ]
    );
    same_layout!(
        tess,
        "Params",
        Params,
        [curve_count, segment_count, flags, control_step, shape]
    );
    same_layout!(tess, "Sampling", SegmentSampling, [first, count, u0, du]);
    // Extra is two vec4s: velocity.xyz + s, acceleration.xyz + pad.
    same_layout!(tess, "Extra", Extra, [velocity, acceleration]);
    let (size, _) = layout(&tess, "Basis");
    assert_eq!(size as usize, std::mem::size_of::<[[f32; 4]; 4]>());
    // Vertices are array<vec4<f32>>: 16-byte stride.
    assert_eq!(std::mem::size_of::<Vertex>(), 16);
    let lines = module(&root.join("lines.wgsl"));
    same_layout!(lines, "View", ViewUniform, [scale, offset]);
    let stroke = module(&root.join("stroke.wgsl"));
    same_layout!(
        stroke,
        "Frame",
        FrameUniform,
        [view_proj, viewport, antialias, _pad, maps]
    );
    same_layout!(
        stroke,
        "Style",
        StyleRecord,
        [
            first,
            count,
            flags,
            width,
            miter_limit,
            speed_lo,
            speed_hi,
            _pad,
            color0,
            color1
        ]
    );
    // Markers are vertex input: three Float32x4 attributes.
    assert_eq!(std::mem::size_of::<splinetess::layout::Marker>(), 48);
}
