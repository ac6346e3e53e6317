//! Every CLI command as a library function (main.rs only parses and prints).

pub mod bench_env;
pub mod compare;
mod compare_plot;
pub mod export;
pub mod fidelity;
pub mod mjcf;
pub mod reachable;
pub mod timestamp;
