//! A paired comparison of two traverse studies run on the same draws (common random numbers:
//! the same seed and `vary`, another aim), from their `samples.csv`.
//!
//! `cargo run --release --example paired_traverse -- DIR_A DIR_B`
//!
//! Prints, over the samples neither run failed: each study's P(reach), the paired difference
//! P(B) − P(A) with its Wald interval for paired proportions ((b − c)/n ± z √(b + c − (b − c)²/n)
//! / n, b and c the discordant counts), and the paired difference of the hops needed where
//! both reached, its mean with a Student-t 95 % interval.

use hopsim::montecarlo::{t975, wilson95, z975};
use std::collections::BTreeMap;
use std::path::Path;

/// (seed, reached, hops) of each successful sample, by sample index.
fn read(dir: &Path) -> Result<BTreeMap<usize, (String, bool, f64)>, String> {
    let path = dir.join("samples.csv");
    let mut r = csv::Reader::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let header = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |name: &str| {
        header.iter().position(|h| h == name).ok_or(format!(
            "{}: no column `{name}` (a traverse study?)",
            path.display()
        ))
    };
    let (sample, seed, reached, hops, error) = (
        col("sample")?,
        col("seed")?,
        col("reached")?,
        col("hops")?,
        col("error")?,
    );
    let mut rows = BTreeMap::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        if !rec[error].is_empty() {
            continue;
        }
        let i: usize = rec[sample].parse().map_err(|_| "bad sample index")?;
        let h: f64 = rec[hops].parse().map_err(|_| "bad hops")?;
        rows.insert(i, (rec[seed].to_string(), &rec[reached] == "true", h));
    }
    Ok(rows)
}

/// (reached by A, hops of A, reached by B, hops of B).
type Pair = (bool, f64, bool, f64);

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [a, b] = args.as_slice() else {
        return Err("usage: paired_traverse DIR_A DIR_B".into());
    };
    let (ra, rb) = (read(Path::new(a))?, read(Path::new(b))?);
    let mut pairs: Vec<Pair> = Vec::new();
    for (i, (seed, reach_a, hops_a)) in &ra {
        if let Some((seed_b, reach_b, hops_b)) = rb.get(i) {
            if seed != seed_b {
                return Err(format!(
                    "sample {i} has seeds {seed} and {seed_b}: not paired"
                ));
            }
            pairs.push((*reach_a, *hops_a, *reach_b, *hops_b));
        }
    }
    let n = pairs.len();
    if n < 2 {
        return Err(format!("{n} paired samples: too few"));
    }
    let count = |f: &dyn Fn(&Pair) -> bool| pairs.iter().filter(|p| f(p)).count();
    let (hits_a, hits_b) = (count(&|p| p.0), count(&|p| p.2));
    let (only_a, only_b) = (count(&|p| p.0 && !p.2), count(&|p| !p.0 && p.2));
    let show = |name: &str, hits: usize| {
        let ci = wilson95(hits, n).unwrap_or([f64::NAN; 2]);
        println!(
            "{name}: reached {hits}/{n} = {:.3}, Wilson 95 % [{:.3}, {:.3}]",
            hits as f64 / n as f64,
            ci[0],
            ci[1]
        );
    };
    show(a, hits_a);
    show(b, hits_b);
    let (nb, nc, nf) = (only_b as f64, only_a as f64, n as f64);
    let d = (nb - nc) / nf;
    let half = z975() * (nb + nc - (nb - nc).powi(2) / nf).max(0.0).sqrt() / nf;
    println!(
        "P(B) − P(A) = {d:.3}, paired 95 % [{:.3}, {:.3}] (reached by A only {only_a}, by B only {only_b}, of {n} pairs)",
        d - half,
        d + half
    );
    let diffs: Vec<f64> = pairs
        .iter()
        .filter(|p| p.0 && p.2)
        .map(|p| p.3 - p.1)
        .collect();
    let m = diffs.len();
    if m >= 2 {
        let mean = diffs.iter().sum::<f64>() / m as f64;
        let sd = (diffs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m - 1) as f64).sqrt();
        let half = t975(m - 1) * sd / (m as f64).sqrt();
        let fewer = diffs.iter().filter(|x| **x < 0.0).count();
        let more = diffs.iter().filter(|x| **x > 0.0).count();
        println!(
            "hops(B) − hops(A) where both reached ({m} pairs): mean {mean:.3}, t 95 % [{:.3}, {:.3}]; B fewer in {fewer}, more in {more}",
            mean - half,
            mean + half
        );
    } else {
        println!("hops(B) − hops(A): {m} pairs reached by both, too few for an interval");
    }
    Ok(())
}
