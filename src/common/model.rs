//! The names of the three models: what a study, a sweep file or the command line asks for.

use serde::{Deserialize, Serialize};

/// Which model produced (or is to produce) a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all(serialize = "lowercase"))]
pub enum Model {
    /// Closed-form model of the paper's §3.
    Analytic,
    /// The paper's stride model (Eq 27), integrated.
    Reduced,
    /// The rapier multibody model.
    Engine,
}

impl Model {
    /// The name used on the command line and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Model::Analytic => "analytic",
            Model::Reduced => "reduced",
            Model::Engine => "engine",
        }
    }
}

impl std::fmt::Display for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "analytic" => Ok(Model::Analytic),
            "reduced" => Ok(Model::Reduced),
            "engine" => Ok(Model::Engine),
            _ => Err(format!("unknown model `{s}` (analytic, reduced, engine)")),
        }
    }
}
