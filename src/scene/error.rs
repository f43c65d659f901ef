use thiserror::Error;

/// Everything that can be wrong with a scene or sweep file, located so the user can fix it.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The RON text does not parse or does not fit the schema.
    #[error("{file}:{line}:{col}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What the parser says.
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("{origin}: {} = {value} is out of range: {allowed}", fields.join(", "))]
    Invalid {
        /// The scene.
        origin: String,
        /// Full paths of the fields that together break the rule.
        fields: Vec<String>,
        /// The offending value.
        value: String,
        /// The allowed range, in words.
        allowed: String,
    },
    /// A `--set PATH=VALUE` override or a sweep path that cannot be applied.
    #[error("--set {path}: {message}")]
    Override {
        /// The path as given.
        path: String,
        /// What does not exist or does not fit.
        message: String,
    },
    /// A terrain data file is malformed.
    #[error("{file}:{line}: {message}")]
    TerrainFile {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

impl SceneError {
    pub(crate) fn parse(origin: &str, e: &ron::error::SpannedError) -> SceneError {
        SceneError::Parse {
            file: origin.to_string(),
            line: e.span.start.line,
            col: e.span.start.col,
            message: e.code.to_string(),
        }
    }
}
