//! kumitate's integration tests: one test binary (Cargo.toml sets
//! `autotests = false`), one module per area.
//!
//! Run with `cargo test --release`.

mod common;

mod cli;
mod contacts;
mod geometry;
mod math;
mod native;
mod scene_validation;
mod sweep;
mod clearing;
mod grasps;
mod sequence;
mod motion;
mod robot;
mod group_collision;
mod own_robot;
mod steps;
mod both_arms;
mod layout;
mod simulation;
mod insertion;
mod end_to_end;
mod seed_scenes;
mod bad_inputs;
mod replay;
mod fuzz;
mod large_inputs;
mod trajectory;
mod architecture;
mod real_geometry;
mod bench_log;
mod native_errors;
mod fixed_parts;
mod settle;
mod handover;
