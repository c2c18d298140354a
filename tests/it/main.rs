//! The integration tests: one binary (not one per file, each linking wgpu), a module per
//! topic, helpers in [`common`]. `cargo test --test it render::` runs one topic,
//! `cargo test --test it golden` one file's tests.
//!
//! GPU tests fail when `CI` is set and no adapter exists; elsewhere they print a loud skip
//! message. `SPLINETESS_BACKEND=gl cargo test` runs them on the GL fallback. The process is
//! shared: tests that need it to themselves (a count of every thread's allocations, wgpu's
//! buffer counters, devices of their own on GL) run in a process of their own
//! ([`common::alone`]).

mod common;

mod cli;
mod gpu;
mod import;
mod input;
mod kinds;
mod render;
