//! The run page `replay.html`: its rows are `trajectory.csv`'s, thinned within the stated
//! tolerances (checked against the closed form of a ballistic arc's chord error), and in
//! headless Chromium it plays the shipped landing scene: the body's position read back from
//! the page at three times against `trajectory.csv`, its event list against `events.csv`,
//! the centre of mass's and the ground's pixels at touchdown against where the trajectory puts
//! them, and a clear message for a run with no trajectory or a page cut short.

use crate::util::{browse, chromium, element_text, hopsim, read_csv};
use hopsim::Trajectory;
use hopsim::output::replay::{Tolerances, thin_rows};
use std::path::Path;

/// m, the landing scene's spike length; the page's position tolerance is a 500th of it.
const SPIKE_LENGTH: f64 = 0.168;

/// A run of `scene` by the engine with `sets`, written to `dir` through the CLI.
fn run_to(dir: &Path, scene: &str, sets: &[&str]) {
    let mut args = vec![
        "run",
        scene,
        "--model",
        "engine",
        "--out",
        dir.to_str().unwrap(),
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let out = hopsim(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `trajectory.csv` of `dir`: its columns and rows.
fn read_trajectory(dir: &Path) -> Trajectory {
    let (columns, cells) = read_csv(&dir.join("trajectory.csv"));
    let rows = cells
        .iter()
        .map(|r| {
            r.iter()
                .map(|c| c.parse::<f64>().expect("number"))
                .collect()
        })
        .collect();
    Trajectory { columns, rows }
}

/// Column `name` of `traj` at time `t`, linear between the rows around it (the CSV's own
/// interpolation, written apart from the page's).
fn at(traj: &Trajectory, name: &str, t: f64) -> f64 {
    let c = traj.index(name).expect("column");
    let k = traj
        .rows
        .partition_point(|r| r[0] <= t)
        .clamp(1, traj.rows.len() - 1);
    let (a, b) = (&traj.rows[k - 1], &traj.rows[k]);
    a[c] + (t - a[0]) / (b[0] - a[0]) * (b[c] - a[c])
}

/// `events.csv` of `dir`: (time, kind, detail) per line.
fn read_events(dir: &Path) -> Vec<(f64, String, String)> {
    let mut reader = csv::Reader::from_path(dir.join("events.csv")).expect("events");
    reader
        .records()
        .map(|r| {
            let r = r.expect("row");
            (r[0].parse().expect("time"), r[1].into(), r[2].into())
        })
        .collect()
}

/// The JSON the page holds.
fn page_data(dir: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(dir.join("replay.html")).expect("page");
    let json = element_text(&html, "script", "replay-data").expect("data element");
    serde_json::from_str(&json).expect("the page's data is JSON")
}

/// The page's rows, each number parsed from its text.
fn page_rows(dir: &Path) -> Vec<Vec<f64>> {
    let html = std::fs::read_to_string(dir.join("replay.html")).expect("page");
    let start = html.find("\"rows\":[").expect("rows") + "\"rows\":[".len();
    let end = start + html[start..].find("]]").expect("end of rows") + 1;
    html[start..end]
        .split("],[")
        .map(|row| {
            row.trim_matches(['[', ']'])
                .split(',')
                .map(|v| v.parse::<f64>().expect("number"))
                .collect()
        })
        .collect()
}

#[test]
fn thinning_a_ballistic_arc_keeps_the_chords_its_closed_form_allows() {
    // y = −g t²/2 sampled every ms: a chord of duration Δ misses the arc by at most g Δ²/8,
    // so the longest chord within a tolerance ε lasts √(8 ε / g).
    let (g, eps, dt, n) = (1.0, 1e-3, 1e-3, 10_001);
    let mut traj = Trajectory::new(&[]);
    for i in 0..n {
        let t = i as f64 * dt;
        traj.rows.push(vec![
            t,
            0.1 * t,
            -0.5 * g * t * t,
            0.0,
            0.1,
            -g * t,
            0.0,
            0.0,
        ]);
    }
    let tol = Tolerances {
        position_m: eps,
        angle_deg: 1.0,
        flywheel_rpm: 1.0,
        force_n: 1.0,
    };
    let kept = thin_rows(&traj, &tol);
    let chord = (8.0 * eps / g).sqrt();
    let duration = (n - 1) as f64 * dt;
    // At most one more chord for the samples' 1 ms grid, and one for the last.
    let (fewest, most) = (duration / chord, duration / (chord - dt) + 2.0);
    assert!(
        (fewest..=most).contains(&(kept.len() as f64 - 1.0)),
        "{} chords, the closed form allows {fewest:.1} to {most:.1}",
        kept.len() - 1
    );
    // Every dropped row within ε of its chord.
    for w in kept.windows(2) {
        let (a, b) = (&traj.rows[w[0]], &traj.rows[w[1]]);
        for r in &traj.rows[w[0]..w[1]] {
            let line = a[2] + (r[0] - a[0]) / (b[0] - a[0]) * (b[2] - a[2]);
            assert!(
                (r[2] - line).abs() <= eps,
                "row at {} s off its chord",
                r[0]
            );
        }
    }
}

#[test]
fn a_ten_minute_landing_page_holds_trajectory_rows_and_stays_under_two_megabytes() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("slope");
    run_to(
        &dir,
        "scenes/landing_slope.ron",
        &["simulation.stop=Time(600.0)"],
    );
    let bytes = std::fs::metadata(dir.join("replay.html"))
        .expect("page")
        .len();
    assert!(bytes < 2_000_000, "replay.html is {bytes} bytes");
    let traj = read_trajectory(&dir);
    let data = page_data(&dir);
    let rows = data["rows"].as_array().expect("rows");
    assert_eq!(data["source_rows"].as_u64(), Some(traj.rows.len() as u64));
    assert_eq!(
        data["columns"].as_array().map(Vec::len),
        Some(traj.columns.len())
    );
    // Each of the page's rows is one of the CSV's, bit for bit, in order (the numbers read
    // from the page's text by Rust's exact parser: serde_json's default one may miss by an ulp).
    let mut next = 0;
    for row in page_rows(&dir) {
        let found = traj.rows[next..].iter().position(|r| *r == row);
        let found = found.unwrap_or_else(|| panic!("page row at {} s is not in the CSV", row[0]));
        next += found + 1;
    }
    assert_eq!(rows.len() as u64, data["kept_rows"].as_u64().unwrap());
    assert!(
        rows.len() * 10 < traj.rows.len(),
        "{} of {} rows kept",
        rows.len(),
        traj.rows.len()
    );
}

#[test]
fn page_played_in_chromium_shows_the_trajectory_and_the_events() {
    let Some(chromium) = chromium() else { return };
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("landing");
    run_to(&dir, "scenes/landing_flat.ron", &[]);
    // In the stride, in flight, and between two rebounds; played at 100× in 1/60 s frames.
    let times = [0.03, 60.0, 140.0];
    let out = browse(
        &chromium,
        &dir.join("replay.html"),
        "probe=0.03,60,140&speed=100",
        &["--dump-dom"],
    );
    let dom = String::from_utf8(out.stdout).expect("utf-8");
    let probe: serde_json::Value =
        serde_json::from_str(&element_text(&dom, "pre", "probe").expect("probe element"))
            .expect("probe JSON");
    assert!(
        probe["frames"].as_u64().unwrap() > 50,
        "the page did not play: {probe}"
    );
    let traj = read_trajectory(&dir);
    // The page interpolates between its thinned rows, within l/500 of each dropped row (a
    // margin of 1 % on that bound); measured: 1.4e-4 m and 0.06° at worst here.
    let (pos_tol, angle_tol) = (1.01 * SPIKE_LENGTH / 500.0, 1.01 * 0.2);
    let states = probe["states"].as_array().expect("states");
    assert_eq!(states.len(), times.len());
    for (state, &t) in states.iter().zip(&times) {
        let got = |k: &str| state[k].as_f64().expect(k);
        assert!(
            (got("t") - t).abs() < 1e-9,
            "shown at {} s, not {t} s",
            got("t")
        );
        for (key, column, tol) in [
            ("x_m", "x_m", pos_tol),
            ("y_m", "y_m", pos_tol),
            ("angle_deg", "angle_deg", angle_tol),
        ] {
            let want = at(&traj, column, t);
            assert!(
                (got(key) - want).abs() <= tol,
                "{key} at {t} s: page {} vs trajectory.csv {want}",
                got(key)
            );
        }
    }
    let events = read_events(&dir);
    let shown = probe["events"].as_array().expect("events");
    assert_eq!(shown.len(), events.len());
    for (e, (time, kind, detail)) in shown.iter().zip(&events) {
        // The page's time as it shows it (its `data-t`, text), parsed exactly.
        let shown: f64 = e["time_s"].as_str().expect("time").parse().expect("number");
        assert_eq!(shown, *time);
        assert_eq!(e["kind"].as_str(), Some(kind.as_str()));
        assert_eq!(e["detail"].as_str(), Some(detail.as_str()));
    }
}

/// The mean pixel (x, y) of `png`'s pixels that `pick` selects in columns `cols` and rows
/// `rows`, and their count.
fn centroid(
    png: &[u8],
    (cols, rows): (std::ops::Range<u32>, std::ops::Range<u32>),
    pick: impl Fn([u8; 3]) -> bool,
) -> (f64, f64, usize) {
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let mut reader = decoder.read_info().expect("png");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("frame");
    let channels = info.color_type.samples();
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for y in rows {
        for x in cols.clone() {
            let i = (y * info.width + x) as usize * channels;
            if pick([buf[i], buf[i + 1], buf[i + 2]]) {
                sx += x as f64;
                sy += y as f64;
                n += 1;
            }
        }
    }
    (sx / n.max(1) as f64, sy / n.max(1) as f64, n)
}

#[test]
fn screenshot_at_touchdown_puts_the_body_and_the_ground_where_the_trajectory_does() {
    let Some(chromium) = chromium() else { return };
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("landing");
    run_to(&dir, "scenes/landing_flat.ron", &[]);
    let landing = read_events(&dir)
        .into_iter()
        .find(|e| e.1 == "landing")
        .expect("a landing")
        .0;
    let traj = read_trajectory(&dir);
    let (x, y) = (at(&traj, "x_m", landing), at(&traj, "y_m", landing));
    // The view centred 60 px right of and 40 px above the centre of mass, 1 px = 2 mm: the
    // trajectory puts the centre at (340, 340) and the flat ground (y = 0 in the trajectory's
    // frame, through the start's contact point) at row 300 + (cy − 0) / mpp.
    let (w, h, mpp) = (800u32, 600u32, 2e-3);
    let (cx, cy) = (x + 60.0 * mpp, y - 40.0 * mpp);
    let shot = tmp.path().join("touchdown.png");
    browse(
        &chromium,
        &dir.join("replay.html"),
        &format!("t={landing}&view={cx},{cy},{mpp}"),
        &[
            &format!("--window-size={w},{h}"),
            &format!("--screenshot={}", shot.display()),
        ],
    );
    let png = std::fs::read(&shot).expect("screenshot");
    let want = (
        w as f64 / 2.0 + (x - cx) / mpp,
        h as f64 / 2.0 - (y - cy) / mpp,
    );
    // The centre of mass's magenta dot (4 px radius), over the canvas above the control bar.
    let (px, py, n) = centroid(&png, (0..w, 0..h - 120), |[r, g, b]| {
        r > 200 && g < 80 && b > 200
    });
    assert!(n > 20, "{n} magenta pixels: the dot is not drawn");
    // Antialiasing moves the centroid of a 4 px disk by well under a pixel.
    assert!(
        (px - want.0).abs() < 1.0 && (py - want.1).abs() < 1.0,
        "centre of mass drawn at ({px:.2}, {py:.2}), the trajectory puts it at ({:.2}, {:.2})",
        want.0,
        want.1
    );
    // The ground's edge (2 px, brown) in the left columns, below the readout panel (whose
    // antialiased text has pixels of every grey) and clear of the body.
    let ground_row = h as f64 / 2.0 + cy / mpp;
    let edge =
        |[r, g, b]: [u8; 3]| r.abs_diff(120) < 30 && g.abs_diff(100) < 30 && b.abs_diff(80) < 30;
    let (_, gy, n) = centroid(&png, (0..250, 200..h - 120), edge);
    assert!(n > 300, "{n} ground-edge pixels");
    assert!(
        (gy - ground_row).abs() < 1.5,
        "ground drawn at row {gy:.2}, the trajectory frame puts it at {ground_row:.2}"
    );
}

#[test]
fn page_of_a_run_without_trajectory_or_cut_short_says_so() {
    let Some(chromium) = chromium() else { return };
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("analytic");
    let out = hopsim(&[
        "run",
        "scenes/landing_flat.ron",
        "--model",
        "analytic",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let message = |page: &Path| {
        let out = browse(&chromium, page, "", &["--dump-dom"]);
        let dom = String::from_utf8(out.stdout).expect("utf-8");
        let shown = !dom.contains("<div id=\"message\" hidden");
        (
            shown,
            element_text(&dom, "div", "message").unwrap_or_default(),
        )
    };
    let (shown, text) = message(&dir.join("replay.html"));
    assert!(shown && text.contains("no trajectory"), "{text}");

    let full_dir = tmp.path().join("engine");
    run_to(&full_dir, "scenes/landing_flat.ron", &[]);
    let html = std::fs::read(full_dir.join("replay.html")).expect("page");
    // Cut in the data, and cut in the player's script.
    let data_at = html
        .windows(11)
        .position(|w| w == b"replay-data")
        .expect("data");
    for cut in [data_at + (html.len() - data_at) / 2, data_at / 2] {
        let page = tmp.path().join(format!("cut{cut}.html"));
        std::fs::write(&page, &html[..cut]).expect("writes");
        let (shown, text) = message(&page);
        assert!(shown && text.contains("truncated"), "cut at {cut}: {text}");
    }
}
