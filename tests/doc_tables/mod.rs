//! The reference pages' tables (docs/worlds.md, docs/outputs.md), for the tests that
//! hold them against the code.

/// The table rows of the section whose heading holds `heading`, up to the next heading:
/// each row's first cell (the backticked name) and the rest of the row.
pub(crate) fn section_rows<'a>(doc: &'a str, heading: &str) -> Vec<(&'a str, &'a str)> {
    let start = doc
        .lines()
        .position(|l| l.starts_with('#') && l.contains(heading))
        .unwrap_or_else(|| panic!("no section {heading} in the reference"));
    doc.lines()
        .skip(start + 1)
        .take_while(|l| !l.starts_with('#'))
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once("` |"))
        .collect()
}
