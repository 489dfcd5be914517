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

/// A TOML or serde message in world-file words: keys and tables, numbers and arrays,
/// never Rust type names; an unknown or missing key also names the table it is in.
pub(super) fn in_world_words(message: &str, text: &str, span: Option<&Range<usize>>) -> String {
    let mut m = message.trim().to_string();
    for (from, to) in [
        ("unknown field", "unknown key"),
        ("missing field", "missing key"),
        ("expected f64", "expected a number"),
        ("expected i64", "expected a whole number"),
        ("expected a boolean", "expected true or false"),
        ("invalid type: sequence", "invalid type: an array"),
        ("expected a sequence", "expected an array"),
        ("invalid type: map", "invalid type: a table"),
        ("expected a map", "expected a table"),
        (
            "expected an array of length",
            "expected an array of exactly",
        ),
    ] {
        m = m.replace(from, to);
    }
    if (m.starts_with("unknown key") || m.starts_with("missing key"))
        && let Some(table) = span.and_then(|s| table_at(text, s.start))
    {
        if let Some((head, rest)) = m.split_once(", expected") {
            let hint = did_you_mean(head, rest);
            return format!("{head} in {table}{hint}; expected{rest}");
        }
        return format!("{m} in {table}");
    }
    m
}

/// " (did you mean `x`?)" when the unknown key in `head` (`unknown key `k``) is within
/// two edits of exactly one of the expected keys listed in `expected` (backquoted);
/// empty otherwise.
fn did_you_mean(head: &str, expected: &str) -> String {
    let Some(unknown) = head.split('`').nth(1) else {
        return String::new();
    };
    let near: Vec<&str> = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|k| edit_distance(unknown, k) <= 2.min(k.len() / 2))
        .collect();
    match near.as_slice() {
        [one] => format!(" (did you mean `{one}`?)"),
        _ => String::new(),
    }
}

/// Levenshtein distance with adjacent transpositions counted as one edit.
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

/// The keys of the inline tables still open at the end of `text`, outermost first (an
/// inline table may span lines); braces inside strings and comments do not count.
fn open_inline_tables(text: &str) -> Vec<String> {
    let mut open = Vec::new();
    let (mut quote, mut escaped, mut comment) = (None, false, false);
    for (i, c) in text.char_indices() {
        match (quote, c) {
            _ if comment => comment = c != '\n',
            (Some('"'), '\\') => escaped = !escaped,
            (Some(q), _) if c == q && !escaped => quote = None,
            (Some(_), _) => escaped = false,
            (None, '"' | '\'') => quote = Some(c),
            (None, '#') => comment = true,
            (None, '{') => open.push(
                text[..i]
                    .trim_end()
                    .strip_suffix('=')
                    .and_then(|k| k.rsplit([',', '{', '\n']).next())
                    .map(|k| k.trim().to_string())
                    .unwrap_or_default(),
            ),
            (None, '}') => {
                open.pop();
            }
            _ => {}
        }
    }
    open.retain(|k| !k.is_empty());
    open
}

/// The table a byte offset lies in, as the file writes it: `[controller]`, `[[obstacle]]`,
/// `[[obstacle]] shape` for an inline table.
fn table_at(text: &str, pos: usize) -> Option<String> {
    let pos = pos.min(text.len());
    let before = &text[..pos];
    let line_end = text[pos..].find('\n').map_or(text.len(), |e| pos + e);
    let header = text[..line_end]
        .lines()
        .map(str::trim)
        .rfind(|l| is_header(l))
        .and_then(|l| l.find(']').map(|e| &l[..=e]))
        .map(|h| {
            if h.starts_with("[[") {
                format!("{h}]")
            } else {
                h.to_string()
            }
        });
    let line = before.rsplit('\n').next().unwrap_or("");
    // The whole line: a header's key starts after its `[`, so the part before it alone
    // (`[`) is no header.
    let whole = &text[pos - line.len()..line_end];
    if is_header(whole.trim_start()) {
        let line = whole;
        // The key is a table header itself: it lives in the table its dotted name is in.
        let name = line.trim_start().trim_start_matches('[');
        let name = name.split(']').next().unwrap_or(name);
        return Some(match name.rsplit_once('.') {
            Some((parent, _)) => format!("[{parent}]"),
            None => "the file's top level (a table name)".to_string(),
        });
    }
    let open = open_inline_tables(before);
    let inline = (!open.is_empty()).then(|| open.join(" "));
    // A dotted key (`shape.radius = …`) lies in the table its prefix names.
    let inline = inline.or_else(|| {
        let prefix = line.trim_start().strip_suffix('.')?;
        let bare = |c: char| c.is_ascii_alphanumeric() || "_-.".contains(c);
        (!prefix.is_empty() && prefix.chars().all(bare)).then(|| prefix.replace('.', " "))
    });
    match (header, inline) {
        (Some(h), Some(k)) => Some(format!("{h} {k}")),
        (None, Some(k)) => Some(k),
        (Some(h), None) => Some(h),
        (None, None) => Some("the file's top level (before any table)".to_string()),
    }
}

/// A table header line, `[name]` or `[[name]]` with a key-like name (not a line of a
/// multi-line array such as `[1.0, 0.1, 0.0, 1.0],`).
fn is_header(line: &str) -> bool {
    let name = line.trim_start_matches('[');
    let Some(end) = name.find(']') else {
        return false;
    };
    let name = &name[..end];
    name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_' || c == '"')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '"' | ' '))
}
