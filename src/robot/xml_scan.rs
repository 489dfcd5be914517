//! One linear pass over raw XML text (a URDF, a COLLADA mesh) before any parser sees it:
//! element nesting, element count and attribute count within their limits, so that
//! neither a recursive parser's stack nor a tree parser's memory depends on what the
//! file claims.

/// Deepest element nesting accepted. urdf-rs's parser recurses once per level, so a
/// pathological file could overflow the stack; real URDFs and COLLADA files are under
/// 20 deep.
pub const MAX_XML_DEPTH: usize = 256;

/// Most elements an XML file (URDF or COLLADA) may hold: a parsed element takes about
/// 100 bytes in a tree parser and several times that once urdf-rs has made it a
/// struct, whatever the file's size. A 1000-joint URDF has about 15 000.
pub const MAX_XML_ELEMENTS: usize = 1_000_000;

/// Most attributes an XML file may hold, for the same reason.
pub const MAX_XML_ATTRIBUTES: usize = 4_000_000;

/// What the pass found over a limit, and the 1-based line where.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum XmlLimit {
    /// Nesting deeper than [`MAX_XML_DEPTH`].
    Depth { line: usize },
    /// More than [`MAX_XML_ELEMENTS`] elements.
    Elements { line: usize },
    /// More than [`MAX_XML_ATTRIBUTES`] attributes.
    Attributes { line: usize },
}

impl XmlLimit {
    /// The line, what was too many, and the limit.
    pub(super) fn parts(self) -> (usize, &'static str, usize) {
        match self {
            XmlLimit::Depth { line } => (line, "levels of element nesting", MAX_XML_DEPTH),
            XmlLimit::Elements { line } => (line, "elements", MAX_XML_ELEMENTS),
            XmlLimit::Attributes { line } => (line, "attributes", MAX_XML_ATTRIBUTES),
        }
    }
}

/// The first limit the text passes, if any. Comments, CDATA, processing instructions
/// and declarations are skipped and quoted attribute values may hold `>` or `=`, so only
/// real elements and attributes count; malformed text is left to the parser.
pub(super) fn check(text: &str) -> Result<(), XmlLimit> {
    check_with(text, MAX_XML_DEPTH, MAX_XML_ELEMENTS, MAX_XML_ATTRIBUTES)
}

/// One tag of the text: where it starts (byte offset of its `<`), and what it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Tag<'t> {
    at: usize,
    /// `None` for an end tag; for a start tag, its name.
    name: Option<&'t str>,
    /// `=` signs outside quoted values: the start tag's attribute count.
    attributes: usize,
    /// A start tag that closes itself (`<a/>`).
    closed: bool,
}

/// The element tags of `text` in order, skipping comments, CDATA, processing
/// instructions and declarations; stops at the first unterminated construct.
fn tags(text: &str) -> impl Iterator<Item = Tag<'_>> {
    let b = text.as_bytes();
    let find = move |from: usize, pat: &[u8]| -> Option<usize> {
        b.get(from..)?
            .windows(pat.len())
            .position(|w| w == pat)
            .map(|p| from + p + pat.len())
    };
    let mut i = 0usize;
    std::iter::from_fn(move || {
        loop {
            let at = i + b.get(i..)?.iter().position(|&c| c == b'<')?;
            let rest = &b[at..];
            if rest.starts_with(b"<!--") {
                i = find(at + 4, b"-->")?;
            } else if rest.starts_with(b"<![CDATA[") {
                i = find(at + 9, b"]]>")?;
            } else if rest.starts_with(b"<?") {
                i = find(at + 2, b"?>")?;
            } else if rest.starts_with(b"<!") {
                // <!DOCTYPE …>, possibly with an internal subset in brackets
                let mut brackets = 0usize;
                let end = rest.iter().enumerate().position(|(k, &c)| match c {
                    b'[' => {
                        brackets += 1;
                        false
                    }
                    b']' => {
                        brackets = brackets.saturating_sub(1);
                        false
                    }
                    b'>' => brackets == 0 && k > 0,
                    _ => false,
                })?;
                i = at + end + 1;
            } else if rest.starts_with(b"</") {
                i = find(at + 2, b">")?;
                return Some(Tag {
                    at,
                    name: None,
                    attributes: 0,
                    closed: false,
                });
            } else {
                // start tag: its '>' outside quoted attribute values, counting '='s
                let mut quote = None;
                let mut equals = 0usize;
                let end = 1 + rest.iter().skip(1).position(|&c| {
                    match quote {
                        Some(q) if c == q => quote = None,
                        Some(_) => {}
                        None if c == b'"' || c == b'\'' => quote = Some(c),
                        None if c == b'=' => equals += 1,
                        None => return c == b'>',
                    }
                    false
                })?;
                i = at + end + 1;
                let name_len = rest[1..end]
                    .iter()
                    .position(|c| c.is_ascii_whitespace() || *c == b'/')
                    .unwrap_or(end - 1);
                return Some(Tag {
                    at,
                    name: Some(text.get(at + 1..at + 1 + name_len).unwrap_or("")),
                    attributes: equals,
                    closed: rest[end - 1] == b'/',
                });
            }
        }
    })
}

fn line_at(text: &str, at: usize) -> usize {
    1 + text.as_bytes()[..at]
        .iter()
        .filter(|&&c| c == b'\n')
        .count()
}

fn check_with(
    text: &str,
    max_depth: usize,
    max_elements: usize,
    max_attributes: usize,
) -> Result<(), XmlLimit> {
    let (mut depth, mut elements, mut attributes) = (0usize, 0usize, 0usize);
    for tag in tags(text) {
        if tag.name.is_none() {
            depth = depth.saturating_sub(1);
            continue;
        }
        elements += 1;
        attributes += tag.attributes;
        if elements > max_elements {
            return Err(XmlLimit::Elements {
                line: line_at(text, tag.at),
            });
        }
        if attributes > max_attributes {
            return Err(XmlLimit::Attributes {
                line: line_at(text, tag.at),
            });
        }
        if !tag.closed {
            depth += 1;
            if depth > max_depth {
                return Err(XmlLimit::Depth {
                    line: line_at(text, tag.at),
                });
            }
        }
    }
    Ok(())
}

/// The root element's name and line, if the text has a start tag.
pub(super) fn root(text: &str) -> Option<(&str, usize)> {
    tags(text)
        .find(|t| t.name.is_some())
        .map(|t| (t.name.unwrap_or(""), line_at(text, t.at)))
}

/// The first element whose name starts with `prefix` (`"xacro:"`), and its line.
pub(super) fn first_with_prefix<'t>(text: &'t str, prefix: &str) -> Option<(&'t str, usize)> {
    tags(text)
        .find(|t| t.name.is_some_and(|n| n.starts_with(prefix)))
        .map(|t| (t.name.unwrap_or(""), line_at(text, t.at)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_only_real_elements_and_attributes() {
        let text = "<?xml version=\"1.0\"?>\n<!-- <a b=\"1\"> -->\n<r x='a>b=c'>\n<![CDATA[<c d=1>]]>\n<e f=\"1\" g=\"2\"/>\n</r>";
        assert_eq!(check_with(text, 2, 2, 3), Ok(()));
        assert_eq!(
            check_with(text, 2, 1, 3),
            Err(XmlLimit::Elements { line: 5 })
        );
        assert_eq!(
            check_with(text, 2, 2, 2),
            Err(XmlLimit::Attributes { line: 5 })
        );
        assert_eq!(check_with(text, 0, 2, 3), Err(XmlLimit::Depth { line: 3 }));
        // a self-closing element does not nest
        assert_eq!(check_with("<a><b/><b/></a>", 1, 3, 0), Ok(()));
    }

    #[test]
    fn finds_the_root_and_prefixed_elements_outside_comments() {
        let text = "<?xml version=\"1.0\"?>\n<!-- <robot> -->\n<mujoco model=\"x\">\n<!-- <xacro:macro/> -->\n<xacro:include filename=\"a\"/>\n</mujoco>";
        assert_eq!(root(text), Some(("mujoco", 3)));
        assert_eq!(
            first_with_prefix(text, "xacro:"),
            Some(("xacro:include", 5))
        );
        assert_eq!(root("no tags"), None);
    }
}
