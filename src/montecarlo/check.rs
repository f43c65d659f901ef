//! What a study reads back from disk — a shard's `manifest.json` and `samples.csv`, a
//! journal's lines — checked as untrusted input: every manifest field against the ranges a
//! run could have written, every cell against what its column can hold. A row's seed and
//! varied cells are drawn again from (seed, index) and must be those of its sample, so a
//! merged or resumed table is the one a single run writes, byte for byte.

use super::dist::sample_draws;
use super::failure::FailureKind;
use super::output::Manifest;
use super::run::{MAX_SAMPLES, SampleRow, shard_range};
use super::study::{Vary, check_plots, label_of};
use crate::summary::KeyKind;

/// The model names a manifest may hold.
const MODELS: [&str; 4] = ["analytic", "reduced", "engine", "traverse"];

impl Manifest {
    /// Checks every field against what a run writes; the message names the field and its
    /// value. Nothing is allocated from a field before it passes.
    pub fn check(&self) -> Result<(), String> {
        if !MODELS.contains(&self.model.as_str()) {
            return Err(format!(
                "model `{}` is not one of {}",
                self.model,
                MODELS.join(", ")
            ));
        }
        if (self.model == "traverse") != self.traverse.is_some() {
            return Err(format!(
                "model `{}` {} traverse options",
                self.model,
                if self.traverse.is_some() {
                    "has"
                } else {
                    "lacks"
                }
            ));
        }
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(format!(
                "samples = {} is out of range: 1 … {MAX_SAMPLES}",
                self.samples
            ));
        }
        if let Some((k, n)) = self.shard
            && !(1 <= k && k <= n && n <= self.samples)
        {
            return Err(format!(
                "shard = [{k}, {n}] is out of range: [K, N] with 1 ≤ K ≤ N ≤ samples ({})",
                self.samples
            ));
        }
        if let Some(rule) = &self.stop {
            if self.shard.is_some() {
                return Err(
                    "stop: a study with a stop rule is not sharded (its samples are decided \
                     from all of them)"
                        .into(),
                );
            }
            rule.check(
                &super::convergence::outputs(self),
                self.samples,
                &self.design,
                self.vary.len(),
            )
            .map_err(|(field, m)| format!("{field}: {m}"))?;
        }
        if self.distributions.len() != self.vary.len() {
            return Err(format!(
                "vary names {} paths but distributions holds {}",
                self.vary.len(),
                self.distributions.len()
            ));
        }
        for (path, dist) in self.vary.iter().zip(&self.distributions) {
            dist.check()
                .map_err(|m| format!("distributions (vary `{path}`): {m}"))?;
        }
        let columns = self.columns();
        if let Some((i, c)) = columns
            .iter()
            .enumerate()
            .find(|(i, c)| columns[..*i].contains(c))
        {
            return Err(format!("column `{c}` appears twice (column {})", i + 1));
        }
        let numeric: Vec<String> = self
            .vary
            .iter()
            .cloned()
            .chain(self.keys().iter().map(|k| k.to_string()))
            .collect();
        for t in &self.targets {
            if !numeric.contains(&t.key) || t.from.is_nan() || t.to.is_nan() || t.from > t.to {
                return Err(format!(
                    "targets `{}`: needs a summary key or varied path and from ≤ to (key `{}`, \
                     from {}, to {})",
                    t.name,
                    t.key,
                    crate::common::short(t.from),
                    crate::common::short(t.to)
                ));
            }
        }
        check_plots(&self.plots, &numeric).map_err(|(field, m)| format!("{field}: {m}"))?;
        super::study::check_design(&self.design, self.vary.len(), self.samples)?;
        if !(0.0..=1.0).contains(&self.max_failed_share) {
            return Err(format!(
                "max_failed_share = {} is out of range: 0 … 1",
                self.max_failed_share
            ));
        }
        if let Some(spec) = &self.traverse
            && !(1..=crate::study::MAX_HOPS).contains(&spec.max_hops)
        {
            return Err(format!(
                "traverse.max_hops = {} is out of range: 1 … {}",
                spec.max_hops,
                crate::study::MAX_HOPS
            ));
        }
        Ok(())
    }

    /// The kind of each summary-key column, in the order of [`Manifest::keys`].
    fn key_kinds(&self) -> &'static [KeyKind] {
        super::traverse::key_kinds(self.traverse.is_some())
    }

    /// Checks a row read back for this run: its sample is in this share, its seed and
    /// varied cells are that sample's draws, and every other cell is one its column can hold
    /// (a failed sample's keys empty). The message names the column.
    pub fn check_row(&self, row: &SampleRow) -> Result<(), String> {
        let range = shard_range(self.samples, self.shard);
        if !range.contains(&row.sample) {
            return Err(format!(
                "column `sample`: {} is not a sample of this run ({}..{})",
                row.sample, range.start, range.end
            ));
        }
        let columns = self.columns();
        if row.cells.len() + 2 != columns.len() {
            return Err(format!(
                "{} cells, but the run's columns are {}",
                row.cells.len() + 2,
                columns.len()
            ));
        }
        let (own, draws) = sample_draws(
            &self.distributions,
            self.seed,
            row.sample,
            self.design.sobol().is_some(),
        );
        if row.seed != own {
            return Err(format!(
                "column `seed`: {} is not sample {}'s seed ({own})",
                row.seed, row.sample
            ));
        }
        for (i, ((path, dist), draw)) in self
            .vary
            .iter()
            .zip(&self.distributions)
            .zip(&draws)
            .enumerate()
        {
            let vary = Vary {
                path: path.clone(),
                dist: dist.clone(),
            };
            let want = label_of(&vary, draw);
            if row.cells[i] != want {
                return Err(format!(
                    "column `{path}`: `{}` is not sample {}'s draw (`{want}`)",
                    row.cells[i], row.sample
                ));
            }
        }
        let failed = row.failed();
        let n = row.cells.len();
        let (kind, field) = (&row.cells[n - 2], &row.cells[n - 1]);
        match FailureKind::from_name(kind) {
            None if failed || !kind.is_empty() => {
                return Err(format!(
                    "column `error_kind`: `{kind}` is not one of {}{}",
                    FailureKind::ALL.map(FailureKind::name).join(", "),
                    if failed { "" } else { " (or empty)" }
                ));
            }
            Some(_) if !failed => {
                return Err(format!(
                    "column `error_kind`: `{kind}` in a successful sample's row (it is empty)"
                ));
            }
            Some(k) if !k.has_field() && !field.is_empty() => {
                return Err(format!(
                    "column `error_field`: `{field}`, but a failure of kind `{kind}` names no field"
                ));
            }
            None if !field.is_empty() => {
                return Err(format!(
                    "column `error_field`: `{field}` in a successful sample's row (it is empty)"
                ));
            }
            _ => {}
        }
        let keys = row.key_cells(self.vary.len());
        let named = columns[2 + self.vary.len()..].iter();
        let kinds = self
            .key_kinds()
            .iter()
            .map(Some)
            .chain(std::iter::repeat(None));
        for ((cell, name), kind) in keys.iter().zip(named).zip(kinds) {
            if cell.is_empty() {
                continue;
            }
            if failed {
                return Err(format!(
                    "column `{name}`: `{cell}` in a failed sample's row (its keys are empty)"
                ));
            }
            let ok = match (kind, name.as_str()) {
                (Some(KeyKind::Number), _) => cell
                    .parse::<f64>()
                    .is_ok_and(|x| x.is_finite() && crate::common::short(x) == *cell),
                (Some(KeyKind::Count), _) => {
                    cell.parse::<usize>().is_ok_and(|n| n.to_string() == *cell)
                }
                (Some(KeyKind::Flag), _) => cell == "true" || cell == "false",
                (None, "rest_pose") => crate::RestPose::ALL.iter().any(|p| p.name() == cell),
                (None, _) => true,
            };
            if !ok {
                let wants = match (kind, name.as_str()) {
                    (Some(KeyKind::Number), _) => {
                        "a finite number in shortest round-trip form".to_string()
                    }
                    (Some(KeyKind::Count), _) => "a whole count".into(),
                    (Some(KeyKind::Flag), _) => "true or false".into(),
                    _ => format!(
                        "one of {}",
                        crate::RestPose::ALL
                            .iter()
                            .map(|p| p.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                };
                return Err(format!(
                    "column `{name}`: `{cell}` is not {wants} (or empty)"
                ));
            }
        }
        Ok(())
    }
}
