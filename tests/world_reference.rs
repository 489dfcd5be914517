//! docs/worlds.md against the parser: every key the reference names is one the parser
//! takes, in the same table, and every key the parser takes is named; its complete
//! example is a valid world that names every key (the alternatives in comments).

mod doc_tables;

use clearance::World;
use doc_tables::section_rows;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn reference() -> String {
    std::fs::read_to_string(Path::new(ROOT).join("docs/worlds.md")).unwrap()
}

/// The reference's complete example (its one ```toml block).
fn example(doc: &str) -> String {
    let start = doc.find("```toml\n").expect("a ```toml example") + "```toml\n".len();
    let len = doc[start..]
        .find("```")
        .expect("the example's closing fence");
    doc[start..start + len].to_string()
}

/// Where the example is parsed: as if it were worlds/example.toml of the checkout, so
/// its `../urdf/pa10.urdf` resolves.
fn example_path() -> PathBuf {
    Path::new(ROOT).join("worlds/example.toml")
}

/// The tables the reference documents: (heading token, where a probe key goes).
const TABLES: [(&str, Probe); 12] = [
    ("The top level", Probe::Top),
    ("`[robot]`", Probe::After("[robot]")),
    ("`[task]`", Probe::After("[task]")),
    ("`[controller]`", Probe::After("[controller]")),
    ("`[sim]`", Probe::After("[sim]")),
    ("`[[obstacle]]`", Probe::After("[[obstacle]]")),
    ("`shape`", Probe::Inline("shape = {")),
    ("`motion`", Probe::Inline("motion = {")),
    ("`[[environment]]`", Probe::After("[[environment]]")),
    ("`[expect]`", Probe::After("[expect]")),
    ("`[judge]`", Probe::After("[judge]")),
    ("`[stress]`", Probe::After("[stress]")),
];

#[derive(Clone, Copy)]
enum Probe {
    /// A key before the first table.
    Top,
    /// A key on the line after this table header.
    After(&'static str),
    /// A key first inside this inline table.
    Inline(&'static str),
}

/// The keys the reference's section `heading` lists: the first cell of its table rows.
fn documented(doc: &str, heading: &str) -> BTreeSet<String> {
    section_rows(doc, heading)
        .into_iter()
        .map(|(k, _)| k.to_string())
        .collect()
}

/// The keys the parser takes in a table: its "expected one of" list when a key it
/// does not know is put there.
fn parsed(text: &str, probe: Probe) -> BTreeSet<String> {
    let bogus = "zz_not_a_key";
    let probed = match probe {
        Probe::Top => format!("{bogus} = 1\n{text}"),
        Probe::After(header) => {
            let at = text.find(&format!("\n{header}")).expect("the table") + 1;
            let eol = at + text[at..].find('\n').unwrap();
            format!("{}\n{bogus} = 1{}", &text[..eol], &text[eol..])
        }
        Probe::Inline(open) => text.replacen(open, &format!("{open} {bogus} = 1,"), 1),
    };
    let e = World::from_str_with(&probed, &example_path(), &[])
        .expect_err("a key the parser does not know");
    let msg = e.message;
    assert!(
        msg.starts_with(&format!("unknown key `{bogus}`")),
        "not an unknown-key error: {msg}"
    );
    // "expected one of `a`, `b`, …", or "expected `a` or `b`" for a table of two keys
    let list = msg.split_once("expected").expect("the list").1;
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

#[test]
fn the_example_is_a_valid_world() {
    let text = example(&reference());
    let w = World::from_str_with(&text, &example_path(), &[]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(w.name, "example");
    assert_eq!(w.obstacles.len(), 3);
    assert_eq!(w.environment.len(), 2);
    assert_eq!(w.ignore, [("base_link".to_string(), "table".to_string())]);
    assert!(w.stress.is_some());
}

#[test]
fn every_parsed_key_is_documented_and_every_documented_key_parses() {
    let doc = reference();
    let text = example(&doc);
    for (heading, probe) in TABLES {
        let documented = documented(&doc, heading);
        let parsed = parsed(&text, probe);
        let undocumented: Vec<_> = parsed.difference(&documented).collect();
        let unknown: Vec<_> = documented.difference(&parsed).collect();
        assert!(
            undocumented.is_empty() && unknown.is_empty(),
            "{heading}: taken by the parser but not in docs/worlds.md: {undocumented:?}; \
             in docs/worlds.md but not taken by the parser: {unknown:?}"
        );
    }
}

#[test]
fn the_example_uses_every_key() {
    let doc = reference();
    let text = example(&doc);
    // Comments count: they give the task types and motions the example does not use.
    let lines: Vec<&str> = text
        .lines()
        .map(|l| l.trim_start().trim_start_matches('#'))
        .collect();
    for (heading, _) in TABLES {
        for key in documented(&doc, heading) {
            let as_table = [format!("[{key}]"), format!("[[{key}]]")];
            let assigned = |l: &str| {
                l.match_indices(key.as_str()).any(|(i, _)| {
                    let before = l[..i].chars().next_back();
                    let after = l[i + key.len()..].trim_start();
                    before.is_none_or(|c| !(c.is_alphanumeric() || c == '_'))
                        && after.starts_with('=')
                })
            };
            assert!(
                lines
                    .iter()
                    .any(|l| assigned(l) || as_table.iter().any(|t| l.starts_with(t.as_str()))),
                "{heading}: `{key}` is not in the example"
            );
        }
    }
}

#[test]
fn errors_speak_world_file_words() {
    let base = example(&reference());
    let cases = [
        // A stress motion name where a world motion table belongs.
        (
            "motion = { type = \"linear\", velocity = [0.0, -0.05, 0.0] }",
            "motion = \"crossing\"",
            &["expected a motion table", "[stress] motions"][..],
        ),
        (
            "motion = { type = \"linear\", velocity = [0.0, -0.05, 0.0] }",
            "motion = { type = \"crossing\" }",
            &["unknown motion type 'crossing'", "[stress] motions"][..],
        ),
        (
            "shape = { type = \"ball\", radius = 0.05 }",
            "shape = \"ball\"",
            &["expected a shape table"][..],
        ),
        ("c = 5e-4 ", "c = \"small\" ", &["expected a number"][..]),
        (
            "dt = 0.005 ",
            "dt = [0.005] ",
            &["an array, expected a number"][..],
        ),
        (
            "collision_free = true",
            "collision_free = 1",
            &["expected true or false"][..],
        ),
        (
            "safety_margin = 0.04 ",
            "safety_margn = 0.04 ",
            &["unknown key `safety_margn` in [controller]"][..],
        ),
        (
            "shape = { type = \"ball\", radius = 0.05 }",
            "shape = { type = \"ball\", raduis = 0.05 }",
            &["unknown key `raduis` in [[obstacle]] shape"][..],
        ),
        // A dotted key lies in the table its prefix names.
        (
            "shape = { type = \"ball\", radius = 0.05 }",
            "shape.type = \"ball\"\nshape.raduis = 0.05",
            &["unknown key `raduis` in [[obstacle]] shape (did you mean `radius`?);"][..],
        ),
        // So does a key of an inline table that spans lines; a brace in a comment or a
        // string does not open one.
        (
            "shape = { type = \"ball\", radius = 0.05 }",
            "# was = { in a comment\nshape = {\n  type = \"ball\",\n  raduis = 0.05\n}",
            &["unknown key `raduis` in [[obstacle]] shape (did you mean `radius`?);"][..],
        ),
        (
            "safety_margin = 0.04 ",
            "# old = { not a table\nsafety_margn = 0.04 ",
            &["unknown key `safety_margn` in [controller] (did you mean `safety_margin`?);"][..],
        ),
        (
            "type = \"circle\" ",
            "kind = \"circle\" ",
            &["unknown key `kind` in [task]"][..],
        ),
        // The rows of a multi-line array are not table headers.
        (
            "orientation = \"free\" ",
            "points = [\n  [1.0, 0.1, 0.0, 1.0],\n]\nbogus_key = 1\norientation = \"free\" ",
            &["unknown key `bogus_key` in [task]"][..],
        ),
    ];
    for (from, to, wanted) in cases {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        let e = World::from_str_with(&text, &example_path(), &[]).expect_err(to);
        let msg = e.message;
        for w in wanted {
            assert!(msg.contains(w), "{to}: {msg:?} lacks {w:?}");
        }
        for internal in ["Raw", "struct", "f64", "i64", "sequence", "field"] {
            assert!(!msg.contains(internal), "{to}: {msg:?} says {internal:?}");
        }
    }
}
