//! Criterion timing of the Fig 8 sweep of the reduced model (600 strides: 200 constant brake
//! torques 0.01–100 N·m × β 0/15/30°, 5000 rpm, the paper's settings, rtol 1e-8, atol 1e-10),
//! with the stiff default (Rodas5P) and the Dormand–Prince 5(4) baseline. For scale: scipy's
//! solve_ivp RK45 takes 5.7 s for this sweep. `cargo bench --bench fig8_strides`; the example
//! `bench_fig8` prints the work counters and the accuracy beside the times.

use criterion::{Criterion, criterion_group, criterion_main};
use hopsim::prelude::*;
use hopsim::reduced::{
    self,
    integrator::{DormandPrince, Method, Rodas5P},
};
use std::hint::black_box;
use std::path::Path;

fn scenes() -> Vec<Scene> {
    let base = Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[
            Override::parse("simulation.formulation=Paper").expect("override"),
            Override::parse("simulation.initial_penetration=Some(1.0e-4)").expect("override"),
        ],
    )
    .expect("scene");
    let mut out = Vec::new();
    for beta in [0.0, 15.0, 30.0] {
        for i in 0..200 {
            let mut s = base.file().clone();
            s.environment.slope_deg = beta;
            s.maneuver.brake = Brake::Constant {
                torque: 10f64.powf(-2.0 + 4.0 * i as f64 / 199.0),
            };
            out.push(base.revise(s, "bench").expect("valid"));
        }
    }
    out
}

fn sweep<M: Method<5> + Default>(scenes: &[Scene]) -> f64 {
    scenes
        .iter()
        .map(|s| {
            reduced::stride_with::<M>(s)
                .expect("stride")
                .launch
                .range_slope_m
        })
        .sum()
}

fn fig8(c: &mut Criterion) {
    let sc = scenes();
    let mut g = c.benchmark_group("fig8_600_strides");
    g.sample_size(20);
    g.bench_function("rodas5p", |b| {
        b.iter(|| sweep::<Rodas5P<5>>(black_box(&sc)))
    });
    g.bench_function("dormand_prince", |b| {
        b.iter(|| sweep::<DormandPrince<5>>(black_box(&sc)))
    });
    g.finish();
}

criterion_group!(benches, fig8);
criterion_main!(benches);
