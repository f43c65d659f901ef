//! Cost of one ground query (the contact law asks it for every spike tip at every 1e-4 s step)
//! on the shipped heightfield and on a plane: near the surface, in flight, and the cheap
//! flight bound.
//!
//! `cargo bench --bench terrain_query`

use criterion::{Criterion, criterion_group, criterion_main};
use hopsim::common::terrain::Ground;
use hopsim::prelude::*;
use rapier2d_f64::math::Vector as DVec2;
use std::hint::black_box;
use std::path::Path;

/// 1024 world points at heights `dy` above the ground, spread over 20–280 m.
fn points(ground: &Ground, dy: f64) -> Vec<DVec2> {
    (0..1024)
        .map(|k| {
            let x = 20.0 + 260.0 * ((k as f64 * 0.618_033_988_75) % 1.0);
            let (p, n) = ground.surface_at(x);
            p + n * dy
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let rough = Scene::load(Path::new("scenes/hop_boulders.ron"), &[]).unwrap();
    let mut flat = rough.file().clone();
    flat.environment.terrain = Terrain::Plane;
    flat.environment.slope_deg = 10.0;
    let flat = rough.revise(flat, "bench").unwrap();
    let cases = [("heightfield", rough.ground()), ("plane", flat.ground())];
    for (name, ground) in &cases {
        for dy in [-1e-4, 0.05, 1.0, 10.0, 100.0] {
            let pts = points(ground, dy);
            c.bench_function(&format!("{name} query at {dy} m (1024 points)"), |b| {
                b.iter(|| {
                    pts.iter()
                        .map(|&p| ground.query(black_box(p)).distance)
                        .sum::<f64>()
                })
            });
        }
        for dy in [1.0, 100.0] {
            let pts = points(ground, dy);
            c.bench_function(
                &format!("{name} clearance bound at {dy} m (1024 points)"),
                |b| {
                    b.iter(|| {
                        pts.iter()
                            .map(|&p| ground.clearance_lower_bound(black_box(p)))
                            .sum::<f64>()
                    })
                },
            );
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
