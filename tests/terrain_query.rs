//! Ground queries against closed forms and against a brute-force closest point over every
//! segment, on seeded random terrains and points.

use hopsim::common::terrain::{Ground, Profile};
use rapier2d_f64::math::Vector as DVec2;

/// SplitMix64: a small deterministic generator, so the tests need no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn ground(profile: Result<Profile, String>, slope_deg: f64) -> Ground {
    Ground::new(&profile.expect("a valid profile"), slope_deg.to_radians())
}

fn rotate(v: DVec2, beta: f64) -> DVec2 {
    DVec2::new(
        beta.cos() * v.x - beta.sin() * v.y,
        beta.sin() * v.x + beta.cos() * v.y,
    )
}

/// Closest point by brute force over every segment and the two flat end rays, in the terrain
/// frame, signed by whether q lies above the linear interpolation of the vertices.
/// Returns (signed distance, point, gap to the second-closest feature's distance).
fn brute_force(pts: &[(f64, f64)], q: DVec2) -> (f64, DVec2, f64) {
    let v: Vec<DVec2> = pts.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
    let n = v.len();
    let mut cands: Vec<(f64, DVec2)> = Vec::new();
    for w in v.windows(2) {
        let d = w[1] - w[0];
        let t = ((q - w[0]).dot(d) / d.dot(d)).clamp(0.0, 1.0);
        let c = w[0] + d * t;
        cands.push(((q - c).length(), c));
    }
    let left = DVec2::new(q.x.min(v[0].x), v[0].y);
    let right = DVec2::new(q.x.max(v[n - 1].x), v[n - 1].y);
    cands.push(((q - left).length(), left));
    cands.push(((q - right).length(), right));
    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Distinct features that share a vertex give the same point: the gap is between points.
    let best = cands[0];
    let gap = cands
        .iter()
        .find(|c| (c.1 - best.1).length() > 1e-9)
        .map(|c| c.0 - best.0)
        .unwrap_or(f64::INFINITY);
    let h = if q.x <= v[0].x {
        v[0].y
    } else if q.x >= v[n - 1].x {
        v[n - 1].y
    } else {
        let i = v.iter().position(|p| p.x > q.x).unwrap() - 1;
        v[i].y + (q.x - v[i].x) / (v[i + 1].x - v[i].x) * (v[i + 1].y - v[i].y)
    };
    let sign = if q.y >= h { 1.0 } else { -1.0 };
    (sign * best.0, best.1, gap)
}

/// A rough profile: random steps in x, heights a random walk with slopes up to ±`steep`.
fn random_profile(rng: &mut Rng, n: usize, steep: f64) -> Vec<(f64, f64)> {
    let mut x = rng.uniform(-3.0, 3.0);
    let mut y = rng.uniform(-1.0, 1.0);
    (0..n)
        .map(|_| {
            let p = (x, y);
            let dx = rng.uniform(0.01, 0.5);
            x += dx;
            y += dx * rng.uniform(-steep, steep);
            p
        })
        .collect()
}

fn check_against_brute_force(ground: &Ground, pts: &[(f64, f64)], beta: f64, rng: &mut Rng) {
    let (x_lo, x_hi) = (pts[0].0 - 2.0, pts[pts.len() - 1].0 + 2.0);
    for k in 0..2000 {
        let x = rng.uniform(x_lo, x_hi);
        // Near the surface mostly, some far above and below.
        let spread = if k % 10 == 0 { 20.0 } else { 0.3 };
        let h = ground.height_at(x);
        let q = DVec2::new(x, h + rng.uniform(-spread, spread));
        let p = rotate(q, beta);
        let got = ground.query(p);
        let (d, c, gap) = brute_force(pts, q);
        assert!(
            (got.distance - d).abs() < 1e-12 * (1.0 + d.abs()),
            "distance at {q:?}: {} vs brute force {d}",
            got.distance
        );
        assert!((got.normal.length() - 1.0).abs() < 1e-12);
        // The closest point is on the ground and the distance is along the normal.
        let c_got = rotate(got.point, -beta);
        assert!((ground.height_at(c_got.x) - c_got.y).abs() < 1e-9);
        assert!(((p - got.point).length() - d.abs()).abs() < 1e-9);
        if d.abs() > 1e-9 {
            assert!(
                ((p - got.point).dot(got.normal) - d).abs() < 1e-9,
                "normal at {q:?} not along p − point"
            );
        }
        if gap > 1e-6 {
            assert!(
                (c_got - c).length() < 1e-9,
                "point at {q:?}: {c_got:?} vs {c:?}"
            );
        }
        // The cheap bound for flight stepping never overestimates.
        assert!(ground.clearance_lower_bound(p) <= got.distance + 1e-12);
    }
}

#[test]
fn tilted_plane_distance_is_p_dot_n() {
    let mut rng = Rng(1);
    for beta_deg in [-40.0, -10.0, 0.0, 15.0, 30.0] {
        let ground = ground(Ok(Profile::plane()), beta_deg);
        let beta = f64::to_radians(beta_deg);
        let n = DVec2::new(-beta.sin(), beta.cos());
        for _ in 0..1000 {
            let p = DVec2::new(rng.uniform(-300.0, 300.0), rng.uniform(-50.0, 50.0));
            let q = ground.query(p);
            assert!((q.distance - p.dot(n)).abs() < 1e-12 * (1.0 + p.length()));
            assert!((q.normal - n).length() < 1e-15);
            assert!((q.point - (p - n * p.dot(n))).length() < 1e-12 * (1.0 + p.length()));
            assert!(ground.clearance_lower_bound(p) <= q.distance + 1e-12);
        }
    }
}

#[test]
fn surface_at_on_tilted_plane() {
    for beta_deg in [-25.0, 10.0] {
        let ground = ground(Ok(Profile::plane()), beta_deg);
        let beta = f64::to_radians(beta_deg);
        for x in [-100.0, 0.0, 0.3, 250.0] {
            let (p, n) = ground.surface_at(x);
            assert!((p - DVec2::new(x * beta.cos(), x * beta.sin())).length() < 1e-12);
            assert!((n - DVec2::new(-beta.sin(), beta.cos())).length() < 1e-15);
        }
    }
}

#[test]
fn polyline_matches_brute_force() {
    let mut rng = Rng(7);
    for (steep, beta_deg) in [(0.2, 0.0), (3.0, 0.0), (30.0, 12.0), (1.0, -20.0)] {
        let pts = random_profile(&mut rng, 300, steep);
        let ground = ground(Profile::polyline(&pts), beta_deg);
        check_against_brute_force(&ground, &pts, f64::to_radians(beta_deg), &mut rng);
    }
}

#[test]
fn heightfield_matches_brute_force_and_its_polyline() {
    let mut rng = Rng(11);
    for (rough, beta_deg) in [(0.01, 0.0), (0.5, 8.0), (3.0, -15.0)] {
        let spacing = 0.05;
        let heights: Vec<f64> = (0..1000).map(|_| rng.uniform(-rough, rough)).collect();
        let pts: Vec<(f64, f64)> = heights
            .iter()
            .enumerate()
            .map(|(i, &h)| (i as f64 * spacing, h))
            .collect();
        let hf = ground(Profile::heightfield(&heights, spacing), beta_deg);
        let beta = f64::to_radians(beta_deg);
        check_against_brute_force(&hf, &pts, beta, &mut rng);
        let poly = ground(Profile::polyline(&pts), beta_deg);
        for _ in 0..2000 {
            let p = rotate(
                DVec2::new(rng.uniform(-5.0, 55.0), rng.uniform(-2.0, 2.0)),
                beta,
            );
            let (a, b) = (hf.query(p), poly.query(p));
            assert!((a.distance - b.distance).abs() < 1e-12);
            assert!((a.point - b.point).length() < 1e-12);
            assert!((a.normal - b.normal).length() < 1e-9);
            let x = rng.uniform(-5.0, 55.0);
            let ((pa, na), (pb, nb)) = (hf.surface_at(x), poly.surface_at(x));
            assert!((pa - pb).length() < 1e-12 && (na - nb).length() < 1e-12);
        }
    }
}

/// The signed distance is 1-Lipschitz (continuous through vertices, concave and convex, and
/// through the surface), and the normal turns continuously around a vertex.
#[test]
fn continuous_across_vertices() {
    let peak_valley = vec![(0.0, 0.0), (1.0, 0.5), (2.0, -0.3), (3.0, 0.4), (4.0, 0.4)];
    for beta_deg in [0.0, 20.0] {
        let ground = ground(Profile::polyline(&peak_valley), beta_deg);
        let beta = f64::to_radians(beta_deg);
        // Walk across every vertex at several heights above and below.
        for dy in [-0.2, -0.01, -1e-6, 0.0, 1e-6, 0.01, 0.2] {
            let mut prev: Option<(DVec2, f64)> = None;
            let steps = 20_000;
            for k in 0..=steps {
                let x = -0.5 + 5.0 * k as f64 / steps as f64;
                let p = rotate(DVec2::new(x, ground.height_at(x) + dy), beta);
                let d = ground.query(p).distance;
                if let Some((p0, d0)) = prev {
                    assert!((d - d0).abs() <= (p - p0).length() * (1.0 + 1e-9) + 1e-15);
                }
                prev = Some((p, d));
            }
        }
        // Around the convex vertex (1, 0.5) above and the concave (2, −0.3) below, the
        // normal is the direction from the vertex, between the two segments' normals.
        for (v, outside) in [((1.0, 0.5), 1.0), ((2.0, -0.3), -1.0)] {
            let v = DVec2::new(v.0, v.1);
            let mut prev: Option<DVec2> = None;
            for k in 0..=3600 {
                let a = std::f64::consts::PI * k as f64 / 3600.0;
                let q = v + DVec2::new(a.cos(), outside * a.sin()) * 0.05;
                let n = rotate(ground.query(rotate(q, beta)).normal, -beta);
                if let Some(n0) = prev {
                    assert!((n - n0).length() < 2.0 * std::f64::consts::PI / 3600.0);
                }
                prev = Some(n);
            }
        }
    }
}

#[test]
fn flat_beyond_the_ends() {
    let pts = vec![(0.0, 0.1), (1.0, 0.6), (2.0, -0.2)];
    let ground = ground(Profile::polyline(&pts), 0.0);
    let q = ground.query(DVec2::new(-5.0, 0.3));
    assert!((q.distance - 0.2).abs() < 1e-15 && q.normal == DVec2::Y);
    let q = ground.query(DVec2::new(9.0, -0.5));
    assert!((q.distance + 0.3).abs() < 1e-15 && q.normal == DVec2::Y);
    assert_eq!(ground.height_at(100.0), -0.2);
    assert_eq!(ground.surface_at(-3.0), (DVec2::new(-3.0, 0.1), DVec2::Y));
}

#[test]
fn outline_covers_the_interval_on_the_ground() {
    let mut rng = Rng(3);
    let heights: Vec<f64> = (0..400).map(|_| rng.uniform(-0.1, 0.1)).collect();
    for beta_deg in [0.0, 10.0, -10.0] {
        let ground = ground(Profile::heightfield(&heights, 0.05), beta_deg);
        let line = ground.outline(2.0, 15.0);
        assert!((line[0].x - 2.0).abs() < 1e-9);
        assert!((line[line.len() - 1].x - 15.0).abs() < 1e-9);
        for p in &line {
            assert!(ground.query(*p).distance.abs() < 1e-12);
        }
        // Every sample between the ends is a vertex of the outline.
        assert!(line.len() >= (13.0 / 0.05 * f64::to_radians(beta_deg).cos()) as usize);
    }
    let plane = ground(Ok(Profile::plane()), 5.0);
    assert_eq!(plane.outline(-1.0, 1.0).len(), 2);
}

#[test]
fn profiles_that_break_a_terrain_rule_are_refused_with_the_rule() {
    let err = Profile::heightfield(&[0.1], 0.05).unwrap_err();
    assert!(err.contains("at least 2"), "{err}");
    let err = Profile::heightfield(&[0.0, 0.1], 0.0).unwrap_err();
    assert!(err.contains("spacing"), "{err}");
    let err = Profile::polyline(&[(0.0, 0.0), (1.0, f64::NAN)]).unwrap_err();
    assert!(err.contains("not finite"), "{err}");
    let err = Profile::polyline(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]).unwrap_err();
    assert!(err.contains("increase strictly"), "{err}");
}
