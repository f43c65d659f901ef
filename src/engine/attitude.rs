//! The geometry the maneuver program reads: a pose's touchdown on the ballistic arc, the
//! spike pairs a body can stand on, and the tip a tumble turns about.

use super::hopper::HopperState;
use super::terrain::Ground;
use crate::common::Params;
use crate::common::roots::{self, Tolerance};
use rapier2d_f64::math::Vector;
use std::convert::Infallible;
use std::f64::consts::TAU;

/// Each pair of neighbouring spikes (body-frame directions `spikes`, rad) less than half a
/// turn apart: their bisector (rad, body frame).
pub(super) fn pairs(spikes: &[f64]) -> Vec<f64> {
    let mut a: Vec<f64> = spikes.iter().map(|x| x.rem_euclid(TAU)).collect();
    a.sort_by(f64::total_cmp);
    let n = a.len();
    (0..n)
        .filter_map(|i| {
            let (lo, hi) = (a[i], if i + 1 < n { a[i + 1] } else { a[0] + TAU });
            let gap = hi - lo;
            (gap < 0.5 * TAU && gap > 0.0).then_some(0.5 * (lo + hi))
        })
        .collect()
}

/// s from now to the first touchdown of a body (spikes of `p.spike_length` at `spikes`) held
/// at `angle` (rad) on the ballistic arc of the centre of mass, and the centre of mass
/// (world, m) then.
pub(super) fn touchdown(
    ground: &Ground,
    s: &HopperState,
    spikes: &[f64],
    p: &Params,
    angle: f64,
) -> (f64, Vector) {
    let (g, l) = (p.gravity, p.spike_length);
    let (cos, sin) = (angle.cos(), angle.sin());
    let tips: Vec<Vector> = spikes
        .iter()
        .map(|a| {
            let b = Vector::new(l * a.sin(), -l * a.cos());
            Vector::new(cos * b.x - sin * b.y, sin * b.x + cos * b.y)
        })
        .collect();
    let at = |t: f64| s.position + s.velocity * t - Vector::new(0.0, 0.5 * g * t * t);
    let gap = |t: f64| {
        let c = at(t);
        tips.iter()
            .map(|&r| ground.query(c + r).distance)
            .fold(f64::INFINITY, f64::min)
    };
    let past = |d: f64| d <= 0.0;
    let start = (0.0, gap(0.0));
    if past(start.1) {
        return (0.0, at(0.0));
    }
    let next = |t: f64| if t == 0.0 { 0.05 } else { 1.5 * t };
    let ends = roots::expand(|t| Ok::<_, Infallible>(gap(t)), start, next, past, 60);
    let t = match ends {
        Ok(Some((before, after))) => {
            roots::refine_pure(gap, before, after, past, Tolerance::bisection(60)).mid()
        }
        _ => 0.0,
    };
    (t, at(t))
}

/// The stance tip a tumble turns about: of the `tips` (world, m) within a tenth of a spike
/// length `l` (m) of the ground, the foremost along x (or the rearmost); the first tip if
/// none is near, the centre of mass `centre` if there are no tips.
pub(super) fn pivot(
    ground: &Ground,
    tips: &[Vector],
    centre: Vector,
    forward: bool,
    l: f64,
) -> Vector {
    let near = |t: &&Vector| ground.query(**t).distance < 0.1 * l;
    let key = |t: &Vector| if forward { t.x } else { -t.x };
    tips.iter()
        .filter(near)
        .max_by(|a, b| key(a).total_cmp(&key(b)))
        .or(tips.first())
        .copied()
        .unwrap_or(centre)
}
