//! Outputs: summary JSON, CSV tables and trajectories, SVG plots.
