//! A world-file error: the file, the byte span it points at, and what was expected.

use miette::{NamedSource, SourceSpan};
use std::ops::Range;
use std::path::Path;

/// What is wrong in a world file, and where.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[error("{location}: {message}")]
pub struct WorldError {
    /// `file:line:column` (or just the file when no place is known).
    pub location: String,
    /// What was found and what was expected.
    pub message: String,
    /// The file name and text, for rendering a snippet.
    #[source_code]
    pub source_code: NamedSource<String>,
    /// The offending span.
    #[label("here")]
    pub span: Option<SourceSpan>,
}

impl WorldError {
    pub(crate) fn at(file: &Path, text: &str, span: Option<Range<usize>>, message: String) -> Self {
        let location = match &span {
            Some(r) => {
                let before = &text[..r.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                format!("{}:{line}:{col}", file.display())
            }
            None => file.display().to_string(),
        };
        WorldError {
            location,
            message,
            source_code: NamedSource::new(file.display().to_string(), text.to_string()),
            span: span.map(|r| SourceSpan::from(r.start..r.end)),
        }
    }
}
