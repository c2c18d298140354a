//! Every WGSL file parses and validates with naga (no GPU needed), each with the prelude the
//! pipelines prepend, and every struct of `splinetess::layout` has the layout of its WGSL twin:
//! size, array stride (the size a multiple of WGSL's alignment) and each field's offset.

use crate::common;

use splinetess::layout::{
    CurveHeader, EvalHeader, EvalSegment, Evaluated, Extra, FrameUniform, Item, LineView, Marker,
    MoverView, Params, Query, SegmentSampling, Strip, StripTarget, StyleRecord, Vertex,
};

/// The source a pipeline compiles: the prelude, then the shader.
fn source(name: &str) -> String {
    let dir = common::repo_file("shaders");
    let prelude = std::fs::read_to_string(dir.join("prelude.wgsl")).unwrap();
    let shader = std::fs::read_to_string(dir.join(name)).unwrap();
    if name == "prelude.wgsl" {
        shader
    } else {
        prelude + &shader
    }
}

fn module(name: &str) -> naga::Module {
    let text = source(name);
    let module = naga::front::wgsl::parse_str(&text)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&text)));
    // Per-sample shading (`@builtin(sample_index)`) is the one capability used: the stroke
    // shader's entry points for multisampled targets.
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::MULTISAMPLED_SHADING,
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&text)));
    module
}

#[test]
fn every_shader_validates() {
    let dir = common::repo_file("shaders");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            module(path.file_name().unwrap().to_str().unwrap());
            count += 1;
        }
    }
    assert!(
        count >= 8,
        "expected the prelude and seven shaders, found {count}"
    );
}

/// Size, alignment and member offsets of the WGSL struct `name`.
fn layout(module: &naga::Module, name: &str) -> (u32, u32, Vec<u32>) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    for (handle, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                assert_eq!(layouter[handle].size, *span);
                let align = layouter[handle].alignment.round_up(1);
                return (*span, align, members.iter().map(|m| m.offset).collect());
            }
        }
    }
    panic!("struct {name} not found");
}

/// Sizes of the `@location` inputs of vertex entry point `entry`, in location order.
fn vertex_inputs(module: &naga::Module, entry: &str) -> Vec<u32> {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let ep = module
        .entry_points
        .iter()
        .find(|e| e.name == entry)
        .unwrap_or_else(|| panic!("entry point {entry} not found"));
    let mut inputs: Vec<(u32, u32)> = ep
        .function
        .arguments
        .iter()
        .filter_map(|a| match a.binding {
            Some(naga::Binding::Location { location, .. }) => Some((location, layouter[a.ty].size)),
            _ => None,
        })
        .collect();
    inputs.sort();
    inputs.into_iter().map(|(_, size)| size).collect()
}

/// Asserts that WGSL struct `$wgsl` in `$module` has the size of `$rust`, a size that arrays of
/// it stride alike in both (a multiple of WGSL's alignment), and, member by member, the offsets
/// of the listed Rust fields (every member of the WGSL struct).
macro_rules! same_layout {
    ($checked:ident, $module:expr, $wgsl:literal, $rust:ty, [$($field:ident),*]) => {{
        let (size, align, offsets) = layout(&$module, $wgsl);
        assert_eq!(size as usize, std::mem::size_of::<$rust>(), "size of {}", $wgsl);
        assert_eq!(size % align, 0, "{} is {size} bytes, not a multiple of its alignment {align}", $wgsl);
        assert_eq!(std::mem::align_of::<$rust>() as u32 % 4, 0, "alignment of {}", stringify!($rust));
        let rust: Vec<usize> = vec![$(std::mem::offset_of!($rust, $field)),*];
        let wgsl: Vec<usize> = offsets.iter().map(|o| *o as usize).collect();
        assert_eq!(wgsl, rust, "member offsets of {}", $wgsl);
        $checked.push(stringify!($rust));
    }};
}

/// Asserts that the `@location` inputs of vertex entry point `$entry`, laid out one after the
/// other as the pipeline's `vertex_attr_array!` does, start at the listed Rust fields and fill
/// `$rust` exactly.
macro_rules! same_vertex_layout {
    ($checked:ident, $module:expr, $entry:literal, $rust:ty, [$($field:ident),*]) => {{
        let sizes = vertex_inputs(&$module, $entry);
        let starts: Vec<usize> = sizes
            .iter()
            .scan(0usize, |at, s| { let o = *at; *at += *s as usize; Some(o) })
            .collect();
        let rust: Vec<usize> = vec![$(std::mem::offset_of!($rust, $field)),*];
        assert_eq!(starts, rust, "attribute offsets of {}", $entry);
        let total: u32 = sizes.iter().sum();
        assert_eq!(total as usize, std::mem::size_of::<$rust>(), "size of {}", stringify!($rust));
        $checked.push(stringify!($rust));
    }};
}

#[test]
fn every_shared_struct_matches_its_wgsl_layout() {
    let mut checked: Vec<&str> = Vec::new();
    let tess = module("tessellate.wgsl");
    same_layout!(
        checked,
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
        checked,
        tess,
        "Params",
        Params,
        [curve_count, segment_count, flags, control_step, shape]
    );
    same_layout!(
        checked,
        tess,
        "Sampling",
        SegmentSampling,
        [first, count, u0, du]
    );
    // Extra is two vec4s: velocity.xyz + s, acceleration.xyz + pad.
    same_layout!(checked, tess, "Extra", Extra, [velocity, acceleration]);
    let (size, _, _) = layout(&tess, "Basis");
    assert_eq!(size as usize, std::mem::size_of::<[[f32; 4]; 4]>());
    // Vertices are array<vec4<f32>> (position.xyz, param) and the line renderer's first
    // vertex input.
    let lines = module("lines.wgsl");
    assert_eq!(
        vertex_inputs(&lines, "vs_main")[0] as usize,
        std::mem::size_of::<Vertex>()
    );
    assert_eq!(std::mem::offset_of!(Vertex, param), 12);
    checked.push("Vertex");
    same_layout!(checked, lines, "LineView", LineView, [scale, offset]);
    let stroke = module("stroke.wgsl");
    same_layout!(
        checked,
        stroke,
        "Frame",
        FrameUniform,
        [view_proj, viewport, antialias, _pad, maps]
    );
    same_layout!(
        checked,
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
    // Markers are instance inputs: position and radius, colour, ring (and padding).
    same_vertex_layout!(
        checked,
        stroke,
        "vs_marker",
        Marker,
        [position, color, ring]
    );
    let composite = module("composite.wgsl");
    same_layout!(
        checked,
        composite,
        "Strip",
        Strip,
        [x, y, len, offset, color]
    );
    same_layout!(
        checked,
        composite,
        "Target",
        StripTarget,
        [size, linear, _pad]
    );
    let mover = module("mover.wgsl");
    same_layout!(
        checked,
        mover,
        "MoverView",
        MoverView,
        [viewport, antialias, _pad]
    );
    same_vertex_layout!(checked, mover, "vs_item", Item, [ab, color, shape, ends]);
    let eval = module("eval.wgsl");
    same_layout!(
        checked,
        eval,
        "Header",
        EvalHeader,
        [first, segments, flags, _pad, t0, t1, length, _pad2]
    );
    // Segment's members a0 … a3 are the rows of `a`.
    let (size, align, offsets) = layout(&eval, "Segment");
    assert_eq!(
        (size as usize, size % align),
        (std::mem::size_of::<EvalSegment>(), 0)
    );
    let rows: Vec<u32> = (0..4)
        .map(|k| {
            (std::mem::offset_of!(EvalSegment, a) + k * std::mem::size_of::<[f32; 4]>()) as u32
        })
        .collect();
    assert_eq!(offsets, rows, "member offsets of Segment");
    checked.push("EvalSegment");
    same_layout!(checked, eval, "Query", Query, [curve, t]);
    same_layout!(
        checked,
        eval,
        "Out",
        Evaluated,
        [position, velocity, acceleration]
    );

    // Every struct of the layout module is checked above: a new one must be added here.
    let text = std::fs::read_to_string(common::repo_file("src/layout.rs")).unwrap();
    let mut declared: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("pub struct "))
        .map(|l| l.split([' ', '{']).next().unwrap())
        .collect();
    declared.sort();
    checked.sort();
    assert_eq!(checked, declared);
}
