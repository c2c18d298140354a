//! The GPU side: the WGSL shaders against their Rust twins, device requirements, the engine
//! example, and the compute shader agreeing with the CPU reference.

mod agreement;
mod device;
mod engine_example;
mod shaders;
