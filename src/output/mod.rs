//! Outputs: summary JSON, CSV tables and trajectories, SVG plots.

pub mod trajectory_svg;
