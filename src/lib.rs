// The crate page is the library guide, docs/library.md: one text, its examples doctests.
#![doc = include_str!("../docs/library.md")]

// The rooms in the order the data flows; each imports only rooms above it in this list.
pub mod camera;
pub mod display;
pub mod error;
pub mod kind;
pub mod layout;
pub mod nurbs;
pub mod origin;
pub mod parallel;
pub mod raster;
pub mod srgb;
pub mod style;
pub mod text;
pub mod vertex;

pub mod scene;

#[cfg(feature = "import")]
pub mod import;

pub mod batch;
pub mod cpu;
pub mod lower;

pub mod picture;
pub mod random;
#[cfg(feature = "vector")]
pub mod vector;
pub mod view;

pub mod compare;
pub mod gpu;
pub mod io;
pub mod legend;
pub mod output;

pub mod anim;
pub mod plot;

pub use batch::Batch;
pub use error::{Error, ImportError, SceneError};
/// The glam this crate is built on (0.30): `Mat4` for [`layout::FrameUniform::new`], `DVec3` for
/// [`Curve`] points.
pub use glam;
pub use gpu::Gpu;
pub use kind::{Ends, Kind, KindName};
pub use layout::Vertex;
pub use scene::{Curve, Scene};
pub use vertex::Tessellation;
pub use view::ValidScene;
/// The wgpu this crate is built on (exactly 30.0.2): engines name `splinetess::wgpu` so that their
/// device, textures and passes are the types the renderers take.
pub use wgpu;
