//! The subcommands' bodies, one module each; `main.rs` parses and dispatches.

pub mod animate;
pub mod bench;
pub mod check;
pub mod compare;
pub mod import;
pub mod junit;
pub mod kinds;
pub mod plot_basis;
pub mod random_scene;
pub mod render;
pub mod signals;
pub mod stages;
pub mod tessellate;
