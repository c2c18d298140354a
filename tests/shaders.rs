//! Every WGSL file parses and validates with naga (no GPU needed), and the structs the shaders
//! declare have the layout of their Rust twins.

use splinetess::batch::{CurveHeader, Params, Vertex};
use splinetess::gpu::ViewUniform;

fn module(path: &std::path::Path) -> naga::Module {
    let text = std::fs::read_to_string(path).unwrap();
    let module = naga::front::wgsl::parse_str(&text)
        .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&text)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&text)));
    module
}

#[test]
fn every_shader_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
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

#[test]
fn rust_structs_match_wgsl_layouts() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let tess = module(&root.join("tessellate.wgsl"));
    let (size, offsets) = layout(&tess, "CurveHeader");
    assert_eq!(size as usize, std::mem::size_of::<CurveHeader>());
    assert_eq!(offsets, vec![0, 4, 8, 12, 16, 20, 24, 28]);
    assert_eq!(
        std::mem::offset_of!(CurveHeader, segment_base),
        offsets[6] as usize
    );
    let (size, _) = layout(&tess, "Params");
    assert_eq!(size as usize, std::mem::size_of::<Params>());
    let (size, _) = layout(&tess, "Basis");
    assert_eq!(size as usize, std::mem::size_of::<[[f32; 4]; 4]>());
    // Vertices are array<vec4<f32>>: 16-byte stride.
    assert_eq!(std::mem::size_of::<Vertex>(), 16);
    let lines = module(&root.join("lines.wgsl"));
    let (size, offsets) = layout(&lines, "View");
    assert_eq!(size as usize, std::mem::size_of::<ViewUniform>());
    assert_eq!(
        offsets[1] as usize,
        std::mem::offset_of!(ViewUniform, offset)
    );
}
