//! The trajectory's rows inside every contact: read against the contacts that the events
//! report (touchdown to liftoff, or to the rest), with each row's step taken from stepping the
//! engine by hand.

use crate::util::load;
use hopsim::EventKind;
use hopsim::engine::Engine;
use hopsim::scene::Scene;

/// s, the documented spacing inside an impact without `simulation.output_interval`.
const CONTACT_SPACING: f64 = 1e-3;

/// Steps `scene` to its stop: the end time and length (s) of every step, the rows' times and
/// the events.
fn stepped(scene: &Scene) -> (Vec<(f64, f64)>, Vec<f64>, Vec<hopsim::Event>) {
    let mut engine = Engine::new(scene).unwrap();
    let mut steps = Vec::new();
    while !engine.done() {
        let start = engine.time();
        engine.step().unwrap();
        steps.push((engine.time(), engine.time() - start));
    }
    let out = engine.into_output();
    let rows = out.trajectory.rows.iter().map(|r| r[0]).collect();
    (steps, rows, out.events)
}

/// The contacts after the launch as the events report them: from each landing or touchdown
/// to the next liftoff, the rest or the run's stop.
fn contacts(events: &[hopsim::Event]) -> Vec<(f64, f64)> {
    let mut spans = Vec::new();
    let mut open = None;
    for e in events {
        match e.kind {
            EventKind::Landing { .. } | EventKind::Touchdown { .. } => open = Some(e.time_s),
            EventKind::Liftoff(_) | EventKind::Rest | EventKind::Stop(_) => {
                if let Some(start) = open.take() {
                    spans.push((start, e.time_s));
                }
            }
            _ => {}
        }
    }
    spans
}

/// s, the length of the step that contains `time` (ends at or after it).
fn step_at(steps: &[(f64, f64)], time: f64) -> f64 {
    let i = steps.partition_point(|&(end, _)| end < time - 1e-12);
    steps[i.min(steps.len() - 1)].1
}

/// Checks that `scene`'s rows fill each contact: from its first force to the first row,
/// between rows, and from the last row to its end, no gap exceeds `spacing` plus the step
/// that closes it (a row is written at the first step end on or after its due time). Returns
/// the contacts and the largest gap (s).
fn rows_fill_the_contacts(scene: &Scene, spacing: f64) -> (Vec<(f64, f64)>, f64) {
    let (steps, rows, events) = stepped(scene);
    let spans = contacts(&events);
    let mut largest = 0.0_f64;
    for &(from, to) in &spans {
        let inside: Vec<f64> = rows
            .iter()
            .copied()
            .filter(|&t| t > from && t <= to)
            .collect();
        assert!(!inside.is_empty(), "no row in the contact {from}–{to} s");
        let mut points = vec![from];
        points.extend(&inside);
        points.push(to);
        for pair in points.windows(2) {
            let gap = pair[1] - pair[0];
            let bound = spacing + step_at(&steps, pair[1]);
            largest = largest.max(gap);
            assert!(
                gap <= bound + 1e-9,
                "contact {from}–{to} s: rows {} s and {} s are {gap:e} s apart (bound {bound:e} s)",
                pair[0],
                pair[1]
            );
        }
    }
    (spans, largest)
}

#[test]
fn rows_fill_every_impact_of_a_drop_on_boulders_from_its_first_force_to_its_last() {
    // 10 contacts of 26 ms to 6.3 s; 4 of them held no row when a row was due only at the
    // flight spacing (0.1 s) after the last flight row, the others 1–3 at the settling spacing.
    let (spans, largest) =
        rows_fill_the_contacts(&load("scenes/drop_boulders.ron", &[]), CONTACT_SPACING);
    assert!(spans.len() >= 9, "{spans:?}");
    // Measured: the largest gap 6.0 ms, in the 1.36 s contact where the adaptive step grows to
    // its 6 ms cap; each bound above is the spacing plus the gap's own closing step.
    assert!(largest < 1e-2, "largest gap {largest} s");
}

#[test]
fn rows_fill_the_contact_of_a_drop_on_a_suspended_spike_whatever_the_output_interval() {
    for interval in ["None", "Some(0.05)"] {
        let scene = load(
            "scenes/drop_suspension.ron",
            &[&format!("simulation.output_interval={interval}")],
        );
        let (spans, _) = rows_fill_the_contacts(&scene, CONTACT_SPACING);
        assert_eq!(spans.len(), 1, "{interval}: {spans:?}");
    }
    // An interval below the contact spacing sets the spacing everywhere.
    let fine = load(
        "scenes/drop_suspension.ron",
        &["simulation.output_interval=Some(2e-4)"],
    );
    rows_fill_the_contacts(&fine, 2e-4);
}
