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

    /// [`SceneError::parse`] for an error in `text`: trailing characters are placed where they
    /// start, not at the end of the value before them (ron's span).
    pub(crate) fn parse_in(text: &str, origin: &str, e: &ron::error::SpannedError) -> SceneError {
        let mut error = SceneError::parse(origin, e);
        if e.code == ron::Error::TrailingCharacters
            && let SceneError::Parse { line, col, .. } = &mut error
            && let Some((l, c)) = first_token_after(text, *line, *col)
        {
            (*line, *col) = (l, c);
        }
        error
    }
}

/// RON text read as a `T` by `options`, a UTF-8 byte-order mark skipped (editors on Windows
/// write one), with errors located in `origin` as [`SceneError::parse_in`] places them. The
/// one parse of scene, sweep and study files.
pub(crate) fn from_ron<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
    options: &ron::Options,
) -> Result<T, SceneError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    options
        .from_str(text)
        .map_err(|e| SceneError::parse_in(text, origin, &e))
}

/// The 1-based line and column of the first character after (line, col) that is neither
/// white space nor inside a comment.
fn first_token_after(text: &str, line: usize, col: usize) -> Option<(usize, usize)> {
    let line_start = if line <= 1 {
        0
    } else {
        text.match_indices('\n').nth(line - 2)?.0 + 1
    };
    let start = line_start
        + text[line_start..]
            .char_indices()
            .nth(col.saturating_sub(1))
            .map_or(text.len() - line_start, |(i, _)| i);
    let mut rest = &text[start..];
    loop {
        let trimmed = rest.trim_start();
        rest = if let Some(after) = trimmed.strip_prefix("//") {
            after.find('\n').map_or("", |i| &after[i..])
        } else if let Some(after) = trimmed.strip_prefix("/*") {
            after.find("*/").map_or("", |i| &after[i + 2..])
        } else {
            trimmed
        };
        if rest.len() == trimmed.len() {
            break;
        }
    }
    if rest.is_empty() {
        return None;
    }
    let before = &text[..text.len() - rest.len()];
    let line = 1 + before.matches('\n').count();
    let col = 1 + before.chars().rev().take_while(|&c| c != '\n').count();
    Some((line, col))
}
