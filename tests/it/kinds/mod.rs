//! The curve kinds and their maths, on the CPU reference, the CPU fast path and the GPU: the
//! kinds table, the basis matrices' semantics and properties, knot-spaced and NURBS families,
//! arc-length and adaptive sampling.

mod adaptive;
mod arclength;
mod families;
mod nurbs;
mod properties;
mod semantics;
mod table;
