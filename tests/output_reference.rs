//! docs/outputs.md against the files: every field a run or a sweep writes is named in
//! the reference, and every field the reference names is written (nested fields where
//! their parent is present).

mod common;
mod doc_tables;

use clearance::run::{Event, What};
use common::clearance;
use doc_tables::section_rows;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn reference() -> String {
    std::fs::read_to_string(Path::new(ROOT).join("docs/outputs.md")).unwrap()
}

/// The names in the first cells of the section `heading`'s table rows (a row like
/// "`rd_x`, `rd_y`, `rd_z`" names several).
fn documented(doc: &str, heading: &str) -> BTreeSet<String> {
    section_rows(doc, heading)
        .into_iter()
        .flat_map(|(k, _)| k.split("`, `").map(str::to_string).collect::<Vec<_>>())
        .collect()
}

/// The dotted paths of a JSON value's fields; `leaf(path)` stops the descent (maps
/// keyed by names, percentiles); an array of objects is described by all its elements
/// (an optional field, as `obstacles.environment`, may be in some only).
fn paths(v: &Value, at: &str, leaf: &dyn Fn(&str) -> bool, out: &mut BTreeSet<String>) {
    let join = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    match v {
        Value::Object(m) if at.is_empty() || !leaf(at) => {
            for (k, x) in m {
                let p = join(k);
                out.insert(p.clone());
                paths(x, &p, leaf, out);
            }
        }
        Value::Array(items) if !leaf(at) => {
            for item in items.iter().filter(|i| i.is_object()) {
                paths(item, at, leaf, out);
            }
        }
        _ => {}
    }
}

/// The documented fields whose type column says they are maps, percentiles or pairs:
/// their inner keys are data, not fields.
fn leaves(doc: &str, heading: &str) -> BTreeSet<String> {
    section_rows(doc, heading)
        .into_iter()
        .filter_map(|(k, rest)| {
            let ty = rest.split('|').next()?.trim();
            (ty.starts_with("map") || ty.starts_with("percentiles")).then(|| k.to_string())
        })
        .collect()
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Asserts the fields seen equal the documented ones, apart from documented fields
/// under a parent that was null or absent in every file (`optional` prefixes).
fn assert_same(what: &str, seen: &BTreeSet<String>, doc: &BTreeSet<String>, optional: &[&str]) {
    let undocumented: Vec<_> = seen.difference(doc).collect();
    let unseen: Vec<_> = doc
        .difference(seen)
        .filter(|k| !optional.iter().any(|o| k.starts_with(o)))
        .collect();
    assert!(
        undocumented.is_empty() && unseen.is_empty(),
        "{what}: written but not in docs/outputs.md: {undocumented:?}; in docs/outputs.md \
         but not written: {unseen:?}"
    );
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clearance-outref-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    d
}

/// Runs `world` with `sets` into a fresh folder.
fn run(world: &str, sets: &[&str], name: &str) -> PathBuf {
    let dir = out_dir(name);
    let mut args = vec!["run", world, "--out", dir.to_str().unwrap()];
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = clearance(&args);
    assert!(
        o.status.code().is_some_and(|c| c <= 1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    dir
}

#[test]
fn summary_json_fields_are_the_documented_ones() {
    let doc = reference();
    let heading = "summary.json";
    let documented = documented(&doc, "`clearance run`: summary.json");
    let leaves = leaves(&doc, "`clearance run`: summary.json");
    let leaf = |p: &str| leaves.contains(p);
    let mut seen = BTreeSet::new();
    let mut playback = BTreeSet::new();
    let mut columns = BTreeSet::new();
    let mut events = Vec::new();
    // A contact and a held orientation; a self-contact.
    for (world, sets, name) in [
        (
            "worlds/crossing.toml",
            &[
                "controller.scheme=none",
                "sim.engine=kinematic",
                "task.orientation=hold",
            ][..],
            "contact",
        ),
        (
            "worlds/panda_self.toml",
            &["controller.self_collision=false", "sim.engine=kinematic"][..],
            "self",
        ),
        // Environment bodies (a cuboid, a mesh) and an ignored pair.
        (
            "worlds/table.toml",
            &["sim.engine=kinematic", "sim.duration=0.5"][..],
            "environment",
        ),
    ] {
        let dir = run(world, sets, name);
        paths(&read_json(&dir.join(heading)), "", &leaf, &mut seen);
        // run.json: its fields, and a file entry for each of the run's files.
        let manifest = read_json(&dir.join("run.json"));
        let h = "`clearance run`: run.json";
        let (doc_run, leaves_run) = (self::documented(&doc, h), self::leaves(&doc, h));
        let mut fields = BTreeSet::new();
        paths(&manifest, "", &|p| leaves_run.contains(p), &mut fields);
        assert_same(h, &fields, &doc_run, &[]);
        let named: Vec<&str> = manifest["files"]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        let mut files: Vec<&str> = clearance::run::RUN_FILES.iter().map(|(n, _)| *n).collect();
        files.sort_unstable();
        assert_eq!(named, files, "run.json names every file of the run");
        for (file, entry) in manifest["files"].as_object().unwrap() {
            let bytes = std::fs::read(dir.join(file)).unwrap();
            assert_eq!(entry["bytes"], bytes.len() as u64, "{file}");
            let hash = format!("{:016x}", clearance::run::fnv1a64(&bytes));
            assert_eq!(entry["fnv1a64"], hash.as_str(), "{file}");
        }
        let summary = read_json(&dir.join(heading));
        let joints: Vec<String> = summary["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j.as_str().unwrap().to_string())
            .collect();
        let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        columns.extend(header.iter().map(|c| column_pattern(c, &joints)));
        // The t = 0 row comes first.
        let first: Vec<&str> = lines.next().unwrap().split(',').collect();
        let status = header.iter().position(|c| *c == "status").unwrap();
        assert_eq!((first[0], first[status]), ("0.000000", "start"), "{name}");
        let mut raw = BTreeSet::new();
        paths(
            &read_json(&dir.join("playback.json")),
            "",
            &|_| false,
            &mut raw,
        );
        playback.extend(raw.iter().map(|p| shape_path(p)));
        let text = std::fs::read_to_string(dir.join("events.jsonl")).unwrap();
        events.extend(
            text.lines()
                .map(|l| serde_json::from_str::<Value>(l).unwrap()),
        );
        std::fs::remove_dir_all(&dir).ok();
    }
    // `steered` is written only for a run a caller steered (tests/steering.rs).
    assert_same(heading, &seen, &documented, &["divergence.", "steered"]);
    let h = "`clearance run`: trace.csv";
    assert_same(h, &columns, &self::documented(&doc, h), &[]);
    // The PA10's capsules and the Panda's hulls; a ball obstacle (no cuboid here).
    let h = "`clearance run`: playback.json";
    assert_same(h, &playback, &self::documented(&doc, h), &[]);
    // the runs' events: each line a documented kind with its documented fields
    let kinds = event_kinds(&doc);
    assert!(events.len() > 3, "{events:?}");
    for e in &events {
        let kind = e["kind"].as_str().unwrap();
        let keys: BTreeSet<String> = e.as_object().unwrap().keys().cloned().collect();
        let mut want = kinds
            .get(kind)
            .unwrap_or_else(|| panic!("kind {kind} not in docs/outputs.md"))
            .clone();
        want.extend(["time".to_string(), "kind".to_string()]);
        assert_eq!(keys, want, "{e}");
    }
}

/// The kinds table of events.jsonl: kind → its fields.
fn event_kinds(doc: &str) -> BTreeMap<String, BTreeSet<String>> {
    section_rows(doc, "events.jsonl kinds")
        .into_iter()
        .map(|(kind, rest)| {
            let cell = rest.split('|').next().unwrap().trim();
            let fields = cell
                .split(", ")
                .filter_map(|f| f.strip_prefix('`')?.strip_suffix('`'))
                .map(str::to_string)
                .collect();
            (kind.to_string(), fields)
        })
        .collect()
}

#[test]
fn events_jsonl_kinds_and_fields_are_the_documented_ones() {
    let doc = reference();
    let kinds = event_kinds(&doc);
    let mut fields: BTreeSet<String> = ["time", "kind"].map(String::from).into();
    let mut seen = BTreeSet::new();
    for what in What::examples() {
        let v = serde_json::to_value(Event { time: 0.0, what }).unwrap();
        let kind = v["kind"].as_str().unwrap().to_string();
        let keys: BTreeSet<String> = v
            .as_object()
            .unwrap()
            .keys()
            .filter(|k| *k != "time" && *k != "kind")
            .cloned()
            .collect();
        assert_eq!(
            kinds.get(&kind),
            Some(&keys),
            "{kind}: its fields in docs/outputs.md's kinds table"
        );
        fields.extend(keys);
        seen.insert(kind);
    }
    let documented_kinds: BTreeSet<String> = kinds.keys().cloned().collect();
    assert_same("events.jsonl kinds", &seen, &documented_kinds, &[]);
    let h = "`clearance run`: events.jsonl";
    assert_same(h, &fields, &documented(&doc, h), &[]);
}

/// A trace column as the reference names it: `q[S1]` → `q[JOINT]` for each of the run's
/// joints, `clearance_crosser` → `clearance_OBSTACLE`.
fn column_pattern(c: &str, joints: &[String]) -> String {
    for j in joints {
        if let Some(prefix) = c.strip_suffix(&format!("[{j}]")) {
            return format!("{prefix}[JOINT]");
        }
    }
    match c.strip_prefix("clearance_") {
        Some(_) => "clearance_OBSTACLE".to_string(),
        None => c.to_string(),
    }
}

/// `links.shapes.kind`, `obstacles.margin_shell.kind` → `shapes.kind`: every shape list
/// holds the same shapes, documented once.
fn shape_path(p: &str) -> String {
    for list in [".shapes.", ".margin_shell."] {
        if let Some((_, rest)) = p.split_once(list) {
            return format!("shapes.{rest}");
        }
    }
    p.to_string()
}

#[test]
fn sweep_files_fields_are_the_documented_ones() {
    let doc = reference();
    let dir = out_dir("sweep");
    let o = clearance(&[
        "stress",
        "worlds/stress_moving.toml",
        "--runs",
        "4",
        "--set",
        "sim.duration=0.5",
        "--set",
        "sim.engine=kinematic",
        "--vary",
        "controller.scheme=inequality,none",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let variant = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.join("runs.jsonl").is_file())
        .expect("a variant folder");

    // runs.jsonl: every record.
    let (documented_runs, leaves_runs) = (
        documented(&doc, "### runs.jsonl"),
        leaves(&doc, "### runs.jsonl"),
    );
    let mut seen = BTreeSet::new();
    for line in std::fs::read_to_string(variant.join("runs.jsonl"))
        .unwrap()
        .lines()
    {
        let v: Value = serde_json::from_str(line).unwrap();
        paths(&v, "", &|p| leaves_runs.contains(p), &mut seen);
    }
    // No run in a 0.5 s sweep needs to touch: the contact's fields are documented as
    // summary.json's.
    assert_same("runs.jsonl", &seen, &documented_runs, &["first_contact."]);

    // summary.json of a sweep: its bins are documented once, as `bin.…`.
    let h = "### summary.json of a sweep";
    let (documented_sum, leaves_sum) = (documented(&doc, h), leaves(&doc, h));
    let mut seen = BTreeSet::new();
    let v = read_json(&variant.join("summary.json"));
    let mut raw = BTreeSet::new();
    let bin_leaf = |p: &str| {
        let p = bin_path(p);
        leaves_sum.contains(&p)
    };
    paths(&v, "", &bin_leaf, &mut raw);
    for p in raw {
        seen.insert(bin_path(&p));
        if let Some((parent, _)) = p.split_once('.') {
            seen.insert(parent.to_string());
        }
    }
    assert_same(h, &seen, &documented_sum, &[]);

    // sweep.json.
    let mut top = BTreeSet::new();
    if let Value::Object(m) = read_json(&variant.join("sweep.json")) {
        top.extend(m.keys().cloned());
    }
    // `controllers` is written only for a sweep of a user's controllers (the Python
    // package's tests).
    assert_same(
        "sweep.json",
        &top,
        &documented(&doc, "### sweep.json"),
        &["controllers"],
    );

    // comparison.json: rows documented once, as `row.…`.
    let h = "### comparison.json";
    let (documented_cmp, leaves_cmp) = (documented(&doc, h), leaves(&doc, h));
    let mut raw = BTreeSet::new();
    let row_leaf = |p: &str| leaves_cmp.contains(&row_path(p));
    paths(
        &read_json(&dir.join("comparison.json")),
        "",
        &row_leaf,
        &mut raw,
    );
    let seen: BTreeSet<String> = raw.iter().map(|p| row_path(p)).collect();
    assert_same(h, &seen, &documented_cmp, &[]);
    std::fs::remove_dir_all(&dir).ok();
}

/// `overall.runs`, `by_speed.runs`, `by_count.runs` → `bin.runs`.
fn bin_path(p: &str) -> String {
    for b in ["overall.", "by_speed.", "by_count."] {
        if let Some(rest) = p.strip_prefix(b) {
            return format!("bin.{rest}");
        }
    }
    p.to_string()
}

/// `variants.overall.runs`, `variants.by_speed.runs` → `row.runs`.
fn row_path(p: &str) -> String {
    for b in ["variants.overall.", "variants.by_speed."] {
        if let Some(rest) = p.strip_prefix(b) {
            return format!("row.{rest}");
        }
    }
    p.to_string()
}
