//! The trajectory SVG on a synthetic ballistic hop: written, well-formed, with the expected
//! elements and no NaN; failures are `Error::Output` and leave no file.

use hopsim::Trajectory;
use hopsim::output::trajectory_svg::{trajectory_svg, write_trajectory_svg};
use hopsim::prelude::*;
use hopsim::scene::Override;
use rapier2d_f64::math::Vector as DVec2;
use std::path::{Path, PathBuf};

/// A closed-form hop: the rover pivots on its forward tip for `stride` s, then flies
/// ballistically (x = x₀ + vₓ t, y = y₀ + v_y t − g t²/2) while turning at a constant rate,
/// until its centre comes back to its start height; then it rests there for 5 s.
fn ballistic(scene: &Scene, speed: f64, angle_deg: f64) -> Trajectory {
    let g = scene.environment.gravity;
    let l = scene.hopper.spike_length;
    let alpha = scene.hopper.spike_angle_deg.to_radians();
    let beta = scene.environment.slope_deg.to_radians();
    let theta0 = alpha + beta;
    let (vx, vy) = (
        speed * angle_deg.to_radians().cos(),
        speed * angle_deg.to_radians().sin(),
    );
    let rate = -2.0;
    let stride = 0.05;
    let flight = 2.0 * vy / g;
    let mut traj = Trajectory::new(&[]);
    let dt = 0.05;
    let n = ((stride + flight + 5.0) / dt) as usize;
    for k in 0..=n {
        let t = k as f64 * dt;
        let (x, y, ang, vxr, vyr) = if t < stride {
            // Pivot about the tip at the origin: θ falls linearly.
            let th = theta0 - 2.0 * t;
            (-l * th.sin(), l * th.cos(), th - theta0, 0.0, 0.0)
        } else {
            let th1 = theta0 - 2.0 * stride;
            let (x1, y1) = (-l * th1.sin(), l * th1.cos());
            let tf = (t - stride).min(flight);
            (
                x1 + vx * tf,
                y1 + vy * tf - 0.5 * g * tf * tf,
                th1 - theta0 + rate * tf,
                vx,
                vy - g * tf,
            )
        };
        traj.rows
            .push(vec![t, x, y, ang.to_degrees(), vxr, vyr, rate, 0.0]);
    }
    traj
}

fn load(name: &str) -> Scene {
    Scene::load(Path::new(&format!("scenes/{name}")), &[]).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hopsim-svg-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Tags nest and close: a small check of the XML structure, enough to catch a truncated file.
fn assert_well_formed(svg: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find('<') {
        let end = rest[start..].find('>').expect("unclosed tag") + start;
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') || tag.starts_with('!') || tag.ends_with('/') {
            continue;
        }
        let name: String = tag
            .trim_start_matches('/')
            .chars()
            .take_while(|c| c.is_alphanumeric())
            .collect();
        if tag.starts_with('/') {
            assert_eq!(
                stack.pop().as_deref(),
                Some(name.as_str()),
                "mismatched </{name}>"
            );
        } else {
            stack.push(name);
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
}

fn check_svg(svg: &str) {
    assert!(svg.trim_start().starts_with("<svg"), "{}", &svg[..80]);
    assert!(svg.trim_end().ends_with("</svg>"));
    assert_well_formed(svg);
    assert!(
        !svg.contains("NaN") && !svg.contains("inf"),
        "non-finite number in the SVG"
    );
    for element in ["<polygon", "<polyline", "<circle", "<text"] {
        assert!(svg.contains(element), "no {element}");
    }
    for label in ["x (m)", "y (m)", "true scale", "equal scales"] {
        assert!(svg.contains(label), "no label `{label}`");
    }
}

#[test]
fn ballistic_hop_on_flat_ground() {
    let scene = load("landing_flat.ron");
    let ground = scene.ground();
    let traj = ballistic(&scene, 0.32, 44.0);
    let dir = temp_dir("flat");
    let path = dir.join("hop.svg");
    write_trajectory_svg(&path, &scene, &traj, &ground, DVec2::ZERO).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    check_svg(&svg);
    // Two zooms draw the body (a disk polygon and spikes) several times each.
    assert!(svg.matches("<polygon").count() > 10);
    assert!(svg.contains("Landing from t = "));
    // Only the SVG is left in the folder: the temporary file was renamed.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("hop.svg")]);
    // Same inputs, same bytes.
    assert_eq!(
        svg,
        trajectory_svg(&scene, &traj, &ground, DVec2::ZERO).unwrap()
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn ballistic_hop_on_slope_and_heightfield() {
    for name in ["landing_slope.ron", "hop_boulders.ron"] {
        let scene = load(name);
        let ground = scene.ground();
        // The origin: the surface point at the start abscissa (the forward tip stands there).
        let (origin, _) = ground.surface_at(scene.environment.start_x);
        let traj = ballistic(&scene, 0.5, 50.0);
        let svg = trajectory_svg(&scene, &traj, &ground, origin).unwrap();
        check_svg(&svg);
        // The file holds the rendered picture.
        let dir = temp_dir("scene");
        let path = dir.join("hop.svg");
        write_trajectory_svg(&path, &scene, &traj, &ground, origin).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), svg);
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn bad_trajectory_is_an_output_error_and_writes_nothing() {
    let scene = load("landing_flat.ron");
    let ground = scene.ground();
    let dir = temp_dir("bad");
    let path = dir.join("bad.svg");
    let mut traj = ballistic(&scene, 0.3, 45.0);
    let y = traj.index("y_m").unwrap();
    traj.rows[10][y] = f64::NAN;
    let err = write_trajectory_svg(&path, &scene, &traj, &ground, DVec2::ZERO).unwrap_err();
    assert!(matches!(err, Error::Output { .. }), "{err}");
    assert!(
        err.to_string().contains("bad.svg") && err.to_string().contains("row 10"),
        "{err}"
    );
    let empty = Trajectory::new(&[]);
    assert!(write_trajectory_svg(&path, &scene, &empty, &ground, DVec2::ZERO).is_err());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    // An unwritable place: the folder does not exist.
    let err = write_trajectory_svg(
        &dir.join("no/such/dir/x.svg"),
        &scene,
        &ballistic(&scene, 0.3, 45.0),
        &ground,
        DVec2::ZERO,
    )
    .unwrap_err();
    assert!(matches!(err, Error::Output { .. }), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A run that never leaves the ground (one row, or a build-up with negative times and no
/// flight) still gives a picture: the second zoom then shows the end of the run.
#[test]
fn runs_without_a_flight_render() {
    let scene = load("landing_heightfield.ron");
    let ground = scene.ground();
    let (origin, _) = ground.surface_at(scene.environment.start_x);
    let full = ballistic(&scene, 0.3, 45.0);
    let mut one = Trajectory::new(&[]);
    one.rows.push(full.rows[0].clone());
    let mut build_up = Trajectory::new(&[]);
    for k in 0..500 {
        let mut row = full.rows[0].clone();
        row[full.index("t_s").unwrap()] = -330.0 + k as f64;
        build_up.rows.push(row);
    }
    for traj in [one, build_up] {
        let svg = trajectory_svg(&scene, &traj, &ground, origin).unwrap();
        check_svg(&svg);
        assert!(svg.contains("End of the run"));
    }
}

/// The widest polygon of 40 points or more (a drawn disk of 48, less any repeated pixel) in px.
fn widest_disk(svg: &str) -> f64 {
    svg.split("<polygon ")
        .skip(1)
        .filter_map(|rest| {
            let points = &rest[rest.find("points=\"")? + 8..];
            let xs: Vec<f64> = points[..points.find('"')?]
                .split_whitespace()
                .filter_map(|p| p.split(',').next()?.parse().ok())
                .collect();
            (xs.len() >= 40).then(|| {
                let hi = xs.iter().cloned().fold(f64::MIN, f64::max);
                hi - xs.iter().cloned().fold(f64::MAX, f64::min)
            })
        })
        .fold(0.0, f64::max)
}

/// The body was once always drawn at the schematic 0.55 l, whatever disk the engine touched
/// the ground with.
#[test]
fn the_body_is_drawn_at_the_scenes_body_radius() {
    let l = load("landing_flat.ron").hopper.spike_length;
    let width = |r: f64| {
        let set = Override::parse(&format!("hopper.body_radius=Some({})", r * l)).unwrap();
        let scene = Scene::load(Path::new("scenes/landing_flat.ron"), &[set]).unwrap();
        let traj = ballistic(&scene, 0.32, 44.0);
        widest_disk(&trajectory_svg(&scene, &traj, &scene.ground(), DVec2::ZERO).unwrap())
    };
    let (small, large) = (width(0.3), width(0.6));
    // Same path, same scale: the diameters go as the radii, to the pixel rounding (1 px of ~40).
    assert!(small > 5.0, "{small} px");
    assert!(
        (large / small - 2.0).abs() < 0.1,
        "{large} px against {small} px"
    );
}
