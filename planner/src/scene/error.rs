//! Errors of scene files: each names the file, the line and column, the field and the reason.

use std::path::PathBuf;

/// One problem found in a scene file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// 1-based line of the offending value (or of its nearest enclosing key).
    pub line: usize,
    /// 1-based column, in bytes.
    pub column: usize,
    /// Dotted path of the field, e.g. `obstacle[1].polygon` (empty when the file itself is
    /// at fault, e.g. a syntax error).
    pub field: String,
    /// What is wrong, in words.
    pub reason: String,
}

/// Why a scene could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read at all.
    #[error("{}: cannot read scene file: {source}", file.display())]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file was read but is not a valid scene; every problem found is listed.
    #[error("{}", render(file, diagnostics))]
    Invalid {
        file: PathBuf,
        diagnostics: Vec<Diagnostic>,
    },
}

impl SceneError {
    /// The problems, one line each as `file:line:column: field: reason`.
    pub fn lines(&self) -> Vec<String> {
        match self {
            SceneError::Io { .. } => vec![self.to_string()],
            SceneError::Invalid { file, diagnostics } => {
                diagnostics.iter().map(|d| line(file, d)).collect()
            }
        }
    }
}

fn line(file: &std::path::Path, d: &Diagnostic) -> String {
    let mut s = format!("{}:{}:{}: ", file.display(), d.line, d.column);
    if !d.field.is_empty() {
        s.push_str(&d.field);
        s.push_str(": ");
    }
    s.push_str(&d.reason);
    s
}

fn render(file: &std::path::Path, diagnostics: &[Diagnostic]) -> String {
    let lines: Vec<String> = diagnostics.iter().map(|d| line(file, d)).collect();
    lines.join("\n")
}
