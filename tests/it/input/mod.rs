//! Bad input: typed errors and their messages, hostile scenes and command lines, what a
//! hostile tester found, degenerate scenes, fuzzing, finite numbers from extreme scenes, and a
//! 100 MB scene.

mod errors;
mod finite;
mod fuzz;
mod hardening;
mod hostile;
mod hostile_cli;
mod large_input;
mod robustness;
