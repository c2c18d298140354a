// The crate page is the library guide, docs/library.md: one text, its examples doctests.
#![doc = include_str!("../docs/library.md")]

// The rooms from the ground up, a group a floor (docs/ARCHITECTURE.md draws them): each room
// imports only rooms of the groups above it.
pub mod kind;

pub mod nurbs;

pub mod camera;

pub mod layout;

pub mod display;
pub mod parallel;
pub mod srgb;
pub mod text;

pub mod error;
pub mod origin;
pub mod style;
pub mod vertex;

pub mod scene;

pub mod raster;

pub mod output;

#[cfg(feature = "import")]
pub mod import;

pub mod lower;

pub mod compare;
pub mod random;

pub mod batch;
pub mod cpu;

pub mod io;
pub mod view;

pub mod picture;

#[cfg(feature = "vector")]
pub mod vector;

pub mod gpu;

pub mod legend;
pub mod plot;

pub mod anim;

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
