//! The `splinetess` binary's commands: tessellate and its columns, the CI kit and JUnit
//! reports, animation, the benchmark, and outputs that never destroy what they replace.

mod animate;
mod bench;
mod ci_kit;
mod columns;
mod commands;
mod junit;
mod outputs;
