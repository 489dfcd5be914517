//! Errors that point the way: a near-miss key names the key meant, a top-level table that
//! does not exist is not said to be inside itself, and `--set` into an array the world
//! does not have says so instead of a type error on a line the file does not hold.

mod common;

use clearance::World;

fn paper() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml").to_string()
}

fn refused(path: &str, sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::load_with(path, &sets)
        .expect_err("refused")
        .to_string()
}

#[test]
fn a_near_miss_key_names_the_key_meant() {
    for (set, meant) in [
        ("controller.shceme=none", "scheme"),
        ("controller.solvr=dnn", "solver"),
        ("sim.dtt=0.01", "dt"),
        ("sim.latency_step=2", "latency_steps"),
    ] {
        let e = refused(&paper(), &[set]);
        assert!(
            e.contains(&format!("(did you mean `{meant}`?)")),
            "{set}: {e}"
        );
    }
    // far from every key: no guess
    let e = refused(&paper(), &["controller.colour=1"]);
    assert!(
        e.contains("unknown key `colour`") && !e.contains("did you mean"),
        "{e}"
    );
}

#[test]
fn an_unknown_top_level_table_is_placed_at_the_top_level() {
    let e = refused(&paper(), &["sensing.latency_steps=2"]);
    assert!(
        e.contains("unknown key `sensing` in the file's top level"),
        "{e}"
    );
    assert!(!e.contains("in [sensing]"), "{e}");
}

#[test]
fn set_into_an_array_the_world_lacks_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(paper()).unwrap();
    let start = text.find("[[obstacle]]").unwrap();
    let end = text[start..]
        .match_indices("\n[")
        .map(|(i, _)| start + i)
        .find(|&i| !text[i + 1..].starts_with("[[obstacle]]"))
        .unwrap_or(text.len());
    let bare = format!("{}{}", &text[..start], &text[end..])
        .replace("../urdf/", concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/"));
    assert!(!bare.contains("[[obstacle]]"));
    let path = dir.path().join("bare.toml");
    std::fs::write(&path, bare).unwrap();
    let path = path.to_str().unwrap();
    World::load(path).expect("the world without obstacles loads");
    let e = refused(path, &["obstacle.0.position=[0, 0, 1]"]);
    assert!(
        e.contains("'0' is not an index of 'obstacle': the world has no 'obstacle' entries"),
        "{e}"
    );
    assert!(!e.contains("invalid type"), "{e}");
    // The CLI: exit 2, the same words.
    let out = common::clearance(&["check", path, "--set", "obstacle.0.radius=0.1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has no 'obstacle' entries"));
}
