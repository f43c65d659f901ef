//! The integration tests, one binary (ripgrep's layout): each module a subject.

mod analytic;
mod architecture;
mod cli;
mod determinism;
mod engine_fast;
mod engine_guards;
mod engine_hop;
mod engine_physics;
mod engine_skips;
mod hardening;
mod montecarlo_cli;
mod montecarlo_stats;
mod output_files;
mod output_folder;
mod reduced_accuracy;
mod reduced_limits;
mod robustness;
mod scene_errors;
mod study_paper_scenes;
mod study_plan;
mod study_sweep;
mod terrain_gen;
mod terrain_query;
mod terrain_scenes;
mod terrain_svg;
mod util;
