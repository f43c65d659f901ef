//! Self-righting from the rest poses random landings produce (issue 10).

use hopsim::engine::Engine;
use hopsim::montecarlo::{Study, sample_scene};
use hopsim::scene::Override;
use hopsim::{EventKind, RestPose};
use std::path::Path;

fn study(path: &str, sets: &[&str]) -> Study {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Study::load(Path::new(path), &o).unwrap()
}

#[test]
fn explore() {
    let st = study(
        "scenes/studies/landing_drop_flat.ron",
        &[
            "hopper.body_radius=Some(0.0924)",
            "hopper.spike_angle_deg=30.0",
            "maneuver.program=Some([WaitRest, SelfRight])",
        ],
    );
    for i in 0..30 {
        let scene = sample_scene(&st, st.file.seed, i).unwrap();
        let mut e = Engine::new(&scene).unwrap();
        let started = |e: &Engine| {
            e.events().iter().any(|ev| {
                matches!(ev.kind, EventKind::PhaseStart { phase } if phase == "self_right")
            })
        };
        while !started(&e) {
            e.step().unwrap();
        }
        let pose = e.resting_on();
        let s0 = e.state();
        let r = e.run_to_stop();
        let s1 = e.state();
        eprintln!(
            "{i}: {:?} angle {:.4} -> {:?} {:?} angle {:.4} x {:.4}->{:.4} motor {:.3e} t {:.1}",
            pose,
            s0.angle.to_degrees(),
            r.as_ref().err().map(|e| e.to_string()),
            e.resting_on(),
            s1.angle.to_degrees(),
            s0.position.x,
            s1.position.x,
            e.ledger().motor_work,
            e.time()
        );
        let _ = RestPose::Stance;
    }
}
