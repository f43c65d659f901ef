//! Writes `assets/rough_boulders.csv`: a 300 m heightfield of rough ground with boulders and
//! a flat start zone, deterministic from its seed.
//!
//! `cargo run --release --example gen_heightfield -- assets/rough_boulders.csv`
//!
//! Heights in metres every `SPACING` m from x = 0, in the terrain frame (x along the ground,
//! y up): a gentle undulation (a few sinusoids, 11–73 m wavelengths, local slopes below 6°),
//! regolith roughness (smooth value noise, 0.1–1 m correlation, a few mm to 1 cm), and
//! boulders 0.1–0.5 m high (a field of them at 30–80 m, more scattered beyond), none in the
//! start zone around `START_X`.

use std::f64::consts::PI;
use std::fmt::Write as _;

/// m between samples.
const SPACING: f64 = 0.05;
/// m, the length of the field.
const LENGTH: f64 = 300.0;
/// m, where the hopper stands: the ground is flat within ±`START_HALF_WIDTH` of it.
const START_X: f64 = 20.0;
const START_HALF_WIDTH: f64 = 5.0;
/// m, over which the start zone blends into the rough ground.
const START_BLEND: f64 = 3.0;
const SEED: u64 = 20_261_213;
/// Boulders in the field just beyond the start zone (m, from and to), where short hops land,
/// and scattered over the rest.
const FIELD: (f64, f64) = (30.0, 80.0);
const FIELD_BOULDERS: usize = 12;
const SCATTERED_BOULDERS: usize = 16;

/// SplitMix64: tiny, deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Smooth 1-D value noise: random values in [−1, 1] on a lattice of pitch `cell` (m),
/// joined by smoothstep, so the surface has no kinks at the lattice.
struct ValueNoise {
    cell: f64,
    values: Vec<f64>,
}

impl ValueNoise {
    fn new(rng: &mut Rng, cell: f64) -> ValueNoise {
        let n = (LENGTH / cell).ceil() as usize + 2;
        ValueNoise {
            cell,
            values: (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect(),
        }
    }
    fn at(&self, x: f64) -> f64 {
        let u = x / self.cell;
        let i = u.floor() as usize;
        let f = u - u.floor();
        let s = f * f * (3.0 - 2.0 * f);
        self.values[i] * (1.0 - s) + self.values[i + 1] * s
    }
}

struct Boulder {
    centre: f64,
    height: f64,
    half_width: f64,
}

impl Boulder {
    /// A rounded, partly buried rock: h (1 − u²)^0.6, steep at its foot.
    fn at(&self, x: f64) -> f64 {
        let u = (x - self.centre) / self.half_width;
        if u.abs() >= 1.0 {
            0.0
        } else {
            self.height * (1.0 - u * u).powf(0.6)
        }
    }
}

fn main() -> Result<(), String> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: gen_heightfield OUTPUT.csv")?;
    let mut rng = Rng(SEED);

    // (wavelength m, amplitude m, phase rad)
    let waves: Vec<(f64, f64, f64)> = [(73.0, 0.4), (37.0, 0.15), (19.0, 0.06), (11.0, 0.03)]
        .iter()
        .map(|&(l, a)| (l, a, rng.uniform(0.0, 2.0 * PI)))
        .collect();
    let undulation = |x: f64| -> f64 {
        waves
            .iter()
            .map(|&(l, a, ph)| a * (2.0 * PI * x / l + ph).sin())
            .sum()
    };
    // (noise, amplitude m)
    let roughness: Vec<(ValueNoise, f64)> = [(1.0, 0.008), (0.3, 0.003), (0.1, 0.0015)]
        .iter()
        .map(|&(cell, a)| (ValueNoise::new(&mut rng, cell), a))
        .collect();
    let boulders: Vec<Boulder> = (0..FIELD_BOULDERS + SCATTERED_BOULDERS)
        .map(|k| {
            let (lo, hi) = if k < FIELD_BOULDERS {
                FIELD
            } else {
                (FIELD.1, LENGTH - 2.0)
            };
            let height = rng.uniform(0.1, 0.5);
            Boulder {
                centre: rng.uniform(lo, hi),
                height,
                half_width: height * rng.uniform(1.0, 2.0),
            }
        })
        .collect();

    // 1 in the start zone, 0 beyond its blend, smoothstep between.
    let start_weight = |x: f64| -> f64 {
        let d = ((x - START_X).abs() - START_HALF_WIDTH) / START_BLEND;
        let d = d.clamp(0.0, 1.0);
        1.0 - d * d * (3.0 - 2.0 * d)
    };
    let level = undulation(START_X);

    let n = (LENGTH / SPACING).round() as usize + 1;
    let mut out = String::from("height_m\n");
    writeln!(
        out,
        "# hopsim rough ground with boulders: tools/gen_heightfield.rs, seed {SEED}"
    )
    .map_err(|e| e.to_string())?;
    writeln!(
        out,
        "# {n} heights in m, spacing {SPACING} m from x = 0 (terrain frame); flat start zone at \
         x = {START_X} ± {START_HALF_WIDTH} m"
    )
    .map_err(|e| e.to_string())?;
    for i in 0..n {
        let x = i as f64 * SPACING;
        let w = start_weight(x);
        let rough: f64 = roughness.iter().map(|(v, a)| a * v.at(x)).sum();
        let rock = boulders.iter().map(|b| b.at(x)).fold(0.0, f64::max);
        let h = (1.0 - w) * (undulation(x) + rough + rock) + w * level;
        writeln!(out, "{h:.5}").map_err(|e| e.to_string())?;
    }
    std::fs::write(&path, out).map_err(|e| format!("{path}: {e}"))?;
    eprintln!("wrote {n} heights to {path}");
    for b in &boulders {
        eprintln!(
            "boulder at x = {:7.2} m: {:.2} m high, {:.2} m wide",
            b.centre,
            b.height,
            2.0 * b.half_width
        );
    }
    Ok(())
}
