//! The distributions a study draws its varied values from, and the per-sample random stream.
//!
//! Sample i of a study with seed S draws from its own generator: the first word of ChaCha8
//! stream i of `ChaCha8Rng::seed_from_u64(S)` is the sample's seed (the `seed` column of
//! `samples.csv`), and `ChaCha8Rng::seed_from_u64(sample seed)` gives the sample's draws, one
//! varied path after the other in the study file's order. So a sample's values depend on
//! (S, i) only, never on threads, shards or finishing order.

use crate::common::short;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal as StdNormal};

/// How many standard deviations from its mean a Normal draw is checked to stay finite.
const Z_REACH: f64 = 10.0;

/// A distribution of one varied path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Dist {
    /// Gaussian with this mean and standard deviation (> 0).
    Normal {
        /// The mean.
        mean: f64,
        /// The standard deviation, > 0.
        sd: f64,
    },
    /// A Gaussian cut to [from, to], drawn by inverting its CDF (one uniform per draw).
    TruncatedNormal {
        /// The mean of the uncut Gaussian.
        mean: f64,
        /// The standard deviation of the uncut Gaussian, > 0.
        sd: f64,
        /// Lower bound.
        from: f64,
        /// Upper bound, > from.
        to: f64,
    },
    /// Uniform on [from, to).
    Uniform {
        /// Lower bound.
        from: f64,
        /// Upper bound, > from.
        to: f64,
    },
    /// Uniform in log on [from, to), both > 0.
    LogUniform {
        /// Lower bound, > 0.
        from: f64,
        /// Upper bound, > from.
        to: f64,
    },
    /// One of these RON values, applied as overrides: equally likely,
    /// `Choice(["Impulsive", "Constant(torque: 6.0)"])`, or weighted,
    /// `Choice(values: ["Impulsive", "Constant(torque: 6.0)"], weights: [3.0, 1.0])`.
    Choice(Choices),
    /// A fresh seed per sample, uniform on [0, 2⁵³) so that it is exact as a RON number.
    Seed,
}

/// 2⁵³ − 1: a drawn seed's bits, the integers an f64 holds exactly.
pub const SEED_MASK: u64 = (1 << 53) - 1;

/// The values of a [`Dist::Choice`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Choices {
    /// Equally likely RON values.
    Equal(Vec<String>),
    /// RON values with relative weights (≥ 0, a positive sum).
    Weighted {
        /// RON values.
        values: Vec<String>,
        /// One weight per value; they need not sum to 1.
        weights: Vec<f64>,
    },
}

/// One drawn value.
#[derive(Debug, Clone, PartialEq)]
pub enum Draw {
    /// A number, applied with `Override::number`.
    Number(f64),
    /// The index of a `Choice` value.
    Choice(usize),
    /// A 64-bit seed, applied as an exact integer.
    Seed(u64),
}

/// The generator of sample `index` of a study seeded `seed`, and the sample's own seed.
pub fn sample_rng(seed: u64, index: usize) -> (u64, ChaCha8Rng) {
    let mut stream = ChaCha8Rng::seed_from_u64(seed);
    stream.set_stream(index as u64);
    let own = stream.next_u64();
    (own, ChaCha8Rng::seed_from_u64(own))
}

/// A variance-based design's sample layout (Saltelli 2010): base sample j of N is a block of
/// k + 2 consecutive samples, A_j, B_j and A_B^i_j for each of the k varied inputs (A_j with
/// input i taken from B_j). A_j draws from stream 2j, B_j from stream 2j + 1 (see
/// [`sample_rng`]), so that the blocks, like plain samples, depend on (seed, index) only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignRow {
    /// A_j.
    A(usize),
    /// B_j.
    B(usize),
    /// A_B^i_j: (j, i).
    AB(usize, usize),
}

impl DesignRow {
    /// Sample `index` of a design over `k` inputs.
    pub fn of(index: usize, k: usize) -> DesignRow {
        let (j, m) = (index / (k + 2), index % (k + 2));
        match m {
            0 => DesignRow::A(j),
            1 => DesignRow::B(j),
            _ => DesignRow::AB(j, m - 2),
        }
    }
}

/// Sample `index`'s own seed and its draws of `dists`: from its own stream in a plain study,
/// from its design row's in a variance-based design (`sobol`). The row's seed is the
/// stream's whose draws it takes (B_j's for B_j, A_j's otherwise).
pub fn sample_draws(dists: &[Dist], seed: u64, index: usize, sobol: bool) -> (u64, Vec<Draw>) {
    let stream = |i: usize| {
        let (own, mut rng) = sample_rng(seed, i);
        (
            own,
            dists.iter().map(|d| d.draw(&mut rng)).collect::<Vec<_>>(),
        )
    };
    if !sobol {
        return stream(index);
    }
    match DesignRow::of(index, dists.len()) {
        DesignRow::A(j) => stream(2 * j),
        DesignRow::B(j) => stream(2 * j + 1),
        DesignRow::AB(j, i) => {
            let (own, mut a) = stream(2 * j);
            let (_, b) = stream(2 * j + 1);
            a[i] = b[i].clone();
            (own, a)
        }
    }
}

impl Dist {
    /// Checks the parameters; the message names the broken one.
    pub fn check(&self) -> Result<(), String> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match self {
            // A draw is mean + sd z with |z| under 10 in practice (P < 1e-23): that too must
            // be finite, or a sample would fail on an infinite value no one wrote.
            Dist::Normal { mean, sd }
                if !finite(&[*mean, *sd, mean.abs() + Z_REACH * sd]) || *sd <= 0.0 =>
            {
                Err(format!(
                    "Normal needs a finite mean and sd > 0 with |mean| + {Z_REACH} sd finite, \
                     not mean = {}, sd = {}",
                    short(*mean),
                    short(*sd)
                ))
            }
            Dist::TruncatedNormal { mean, sd, from, to } => {
                if !finite(&[*mean, *sd, *from, *to]) || *sd <= 0.0 || from >= to {
                    return Err(format!(
                        "TruncatedNormal needs sd > 0 and from < to, not sd = {}, from = {}, to = {}",
                        short(*sd),
                        short(*from),
                        short(*to)
                    ));
                }
                let (a, b) = truncated_cdf_span(*mean, *sd, *from, *to);
                if b - a < 1e-12 {
                    return Err(format!(
                        "TruncatedNormal: [{from}, {to}] holds almost none ({:.1e}) of Normal(mean: {mean}, sd: {sd})",
                        b - a
                    ));
                }
                Ok(())
            }
            // The draw is from + u (to − from): the span must be finite too.
            Dist::Uniform { from, to } if !finite(&[*from, *to, to - from]) || from >= to => {
                Err(format!(
                    "Uniform needs finite from < to with a finite span to − from, \
                     not from = {}, to = {}",
                    short(*from),
                    short(*to)
                ))
            }
            Dist::LogUniform { from, to }
                if !finite(&[*from, *to]) || *from <= 0.0 || from >= to =>
            {
                Err(format!(
                    "LogUniform needs 0 < from < to, not from = {}, to = {}",
                    short(*from),
                    short(*to)
                ))
            }
            Dist::Choice(Choices::Equal(values)) if values.is_empty() => {
                Err("Choice needs at least one value".into())
            }
            Dist::Choice(Choices::Weighted { values, weights }) => {
                if values.is_empty() || values.len() != weights.len() {
                    return Err(format!(
                        "Choice needs one weight per value ({} values, {} weights)",
                        values.len(),
                        weights.len()
                    ));
                }
                // The draw scales a uniform by the sum: an infinite sum would draw no value
                // but the first infinite weight's.
                let sum = weights.iter().sum::<f64>();
                if weights.iter().any(|w| !w.is_finite() || *w < 0.0)
                    || !(sum > 0.0 && sum.is_finite())
                {
                    return Err(format!(
                        "Choice needs weights ≥ 0 with a positive, finite sum, not {weights:?}"
                    ));
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }

    /// One draw from `rng`. Continuous draws use one standard normal or one uniform each, so
    /// a [`Dist::recentred`] copy fed the same stream moves every draw by the same amount
    /// (common random numbers).
    pub fn draw(&self, rng: &mut ChaCha8Rng) -> Draw {
        match self {
            Dist::Normal { mean, sd } => {
                let z: f64 = StandardNormal.sample(rng);
                Draw::Number(mean + sd * z)
            }
            Dist::TruncatedNormal { mean, sd, from, to } => {
                let (a, b) = truncated_cdf_span(*mean, *sd, *from, *to);
                let u: f64 = rng.random();
                let x = mean + sd * standard_normal().inverse_cdf(a + u * (b - a));
                Draw::Number(x.clamp(*from, *to))
            }
            Dist::Uniform { from, to } => {
                let u: f64 = rng.random();
                Draw::Number(from + u * (to - from))
            }
            Dist::LogUniform { from, to } => {
                let u: f64 = rng.random();
                let x = (from.ln() + u * (to.ln() - from.ln())).exp();
                Draw::Number(x.clamp(*from, *to))
            }
            Dist::Choice(Choices::Equal(values)) => Draw::Choice(rng.random_range(0..values.len())),
            Dist::Choice(Choices::Weighted { weights, .. }) => {
                let total: f64 = weights.iter().sum();
                let u: f64 = rng.random::<f64>() * total;
                let mut acc = 0.0;
                let last = weights.iter().rposition(|w| *w > 0.0).unwrap_or(0);
                let pick = weights
                    .iter()
                    .position(|w| {
                        acc += w;
                        *w > 0.0 && u < acc
                    })
                    .unwrap_or(last);
                Draw::Choice(pick)
            }
            // The low 53 bits: exact as an f64, so the cell reads back as the seed in any tool
            // (a seed that was below 2⁵³ as a full word keeps its value).
            Dist::Seed => Draw::Seed(rng.next_u64() & SEED_MASK),
        }
    }

    /// The RON values of a choice (empty for the numeric distributions).
    pub fn choices(&self) -> &[String] {
        match self {
            Dist::Choice(Choices::Equal(values) | Choices::Weighted { values, .. }) => values,
            _ => &[],
        }
    }

    /// The value the distribution is centred on: the mean, the middle of a uniform, the
    /// geometric middle of a log-uniform; None for choices and seeds.
    pub fn centre(&self) -> Option<f64> {
        match self {
            Dist::Normal { mean, .. } | Dist::TruncatedNormal { mean, .. } => Some(*mean),
            Dist::Uniform { from, to } => Some(0.5 * (from + to)),
            Dist::LogUniform { from, to } => Some((from * to).sqrt()),
            _ => None,
        }
    }

    /// The same spread around a new centre `aim`: shifted (Normal, TruncatedNormal with its
    /// bounds, Uniform) or scaled (LogUniform, whose spread is a ratio).
    pub fn recentred(&self, aim: f64) -> Option<Dist> {
        let shift = aim - self.centre()?;
        Some(match self {
            Dist::Normal { sd, .. } => Dist::Normal { mean: aim, sd: *sd },
            Dist::TruncatedNormal { sd, from, to, .. } => Dist::TruncatedNormal {
                mean: aim,
                sd: *sd,
                from: from + shift,
                to: to + shift,
            },
            Dist::Uniform { from, to } => Dist::Uniform {
                from: from + shift,
                to: to + shift,
            },
            Dist::LogUniform { from, to } => {
                let ratio = aim / self.centre()?;
                Dist::LogUniform {
                    from: from * ratio,
                    to: to * ratio,
                }
            }
            _ => return None,
        })
    }
}

fn standard_normal() -> StdNormal {
    StdNormal::standard()
}

/// Φ((from − mean)/sd) and Φ((to − mean)/sd).
fn truncated_cdf_span(mean: f64, sd: f64, from: f64, to: f64) -> (f64, f64) {
    let n = standard_normal();
    (n.cdf((from - mean) / sd), n.cdf((to - mean) / sd))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_depend_on_seed_and_index_only() {
        let (s0, mut a) = sample_rng(7, 3);
        let (s1, mut b) = sample_rng(7, 3);
        assert_eq!(s0, s1);
        assert_eq!(a.next_u64(), b.next_u64());
        assert_ne!(sample_rng(7, 4).0, s0);
        assert_ne!(sample_rng(8, 3).0, s0);
    }

    #[test]
    fn recentred_draws_move_by_the_shift() {
        let d = Dist::TruncatedNormal {
            mean: 1.0,
            sd: 0.5,
            from: 0.0,
            to: 2.5,
        };
        let e = d.recentred(3.0).unwrap();
        for i in 0..100 {
            let (Draw::Number(x), Draw::Number(y)) = (
                d.draw(&mut sample_rng(1, i).1),
                e.draw(&mut sample_rng(1, i).1),
            ) else {
                panic!("numbers expected")
            };
            // One uniform through the same inverse CDF: the same draw, shifted (to rounding).
            assert!((y - x - 2.0).abs() < 1e-12, "{x} {y}");
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        assert!(
            Dist::Normal { mean: 0.0, sd: 0.0 }
                .check()
                .unwrap_err()
                .contains("sd")
        );
        assert!(
            Dist::LogUniform {
                from: -1.0,
                to: 2.0
            }
            .check()
            .is_err()
        );
        let far = Dist::TruncatedNormal {
            mean: 0.0,
            sd: 1.0,
            from: 50.0,
            to: 51.0,
        };
        assert!(far.check().unwrap_err().contains("almost none"));
        let w = Dist::Choice(Choices::Weighted {
            values: vec!["A".into()],
            weights: vec![1.0, 2.0],
        });
        assert!(w.check().is_err());
    }
}
