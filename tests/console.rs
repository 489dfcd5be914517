//! What the console says, read as a reader reads it: one unit per quantity (mm for
//! clearances, depths and tracking errors), no scientific notation, no unrounded floats,
//! flags as yes/no, singular counts; a sweep without a terminal prints a line per tenth,
//! not per run; the console and comparison.md name the speed bands alike.

use clearance::stress::SPEED_BANDS;

mod common;

fn stdout(args: &[&str]) -> (Option<i32>, String, String) {
    let o = common::clearance(args);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The numbers of `line` as written (digits with at most one point and a sign), each with
/// the word after it.
fn numbers(line: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let starts = chars[i].is_ascii_digit()
            && (i == 0 || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_'));
        if !starts {
            i += 1;
            continue;
        }
        let from = if i > 0 && chars[i - 1] == '-' {
            i - 1
        } else {
            i
        };
        let mut j = i;
        while j < chars.len() && (chars[j].is_ascii_digit() || chars[j] == '.') {
            j += 1;
        }
        // an exponent glued to the number
        while j < chars.len() && (chars[j].is_ascii_alphanumeric() || chars[j] == '-') {
            j += 1;
        }
        let number: String = chars[from..j].iter().collect();
        let rest: String = chars[j..].iter().collect();
        let word = rest
            .trim_start()
            .split(|c: char| c.is_whitespace() || c == ',' || c == ')' || c == ';')
            .next()
            .unwrap_or("")
            .to_string();
        out.push((number, word));
        i = j;
    }
    out
}

fn decimals(number: &str) -> usize {
    number.split_once('.').map_or(0, |(_, d)| d.len())
}

#[test]
fn a_run_prints_millimetres_words_and_rounded_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("none");
    // no avoidance: a contact, failed expectations (the lines a reader reads closest)
    let (code, text, err) = stdout(&[
        "run",
        "worlds/paper_circle.toml",
        "--set",
        "controller.scheme=none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    let head: Vec<&str> = text
        .lines()
        .take_while(|l| !l.contains("the story"))
        .collect();
    for line in &head {
        for (n, word) in numbers(line) {
            assert!(
                !n.contains('e') && !n.contains('E'),
                "scientific notation '{n}' in: {line}"
            );
            assert!(decimals(&n) <= 4, "'{n}' unrounded in: {line}");
            // no length in metres: clearances, depths and errors are in mm
            assert!(word != "m", "'{n} m' in: {line}");
        }
    }
    let line = |start: &str| {
        head.iter()
            .find(|l| l.trim_start().starts_with(start))
            .unwrap_or_else(|| panic!("no line '{start}' in:\n{text}"))
            .to_string()
    };
    assert!(line("expect collision_free").contains("(expected = yes, got no)"));
    assert!(line("expect task_kept").contains("(expected = yes, got no)"));
    let tracking = line("expect max_tracking_error");
    assert!(
        tracking.contains("expected ≤ 0.600 mm, got 81.3 mm"),
        "{tracking}"
    );
    assert!(line("expect min_clearance").contains(" mm)"));
    for start in ["clearance to O1", "clearance to O2", "tracking error max"] {
        let l = line(start);
        assert!(l.contains(" mm"), "{l}");
    }
    assert!(line("CONTACT at").contains("steps in contact"));
    assert!(line("CONTACT at").contains(" mm, force "));
    // the story's own clearances are in mm too: one unit on the whole page
    assert!(text.contains("(8.1 mm)"), "{text}");
}

#[test]
fn counts_of_one_are_singular() {
    let (code, text, err) = stdout(&["check", "worlds/crossing.toml"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(text.contains("7 joints, 1 obstacle, "), "{text}");
    let (_, text, _) = stdout(&["check", "worlds/paper_circle.toml"]);
    assert!(text.contains("7 joints, 2 obstacles, "), "{text}");
}

#[test]
fn a_sweep_without_a_terminal_prints_a_line_per_tenth_and_bands_as_comparison_md() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    // stdout and stderr are pipes here: no progress bar
    let (code, text, err) = stdout(&[
        "stress",
        "worlds/stress_fast.toml",
        "--runs",
        "40",
        "--jobs",
        "2",
        "--set",
        "sim.duration=0.3",
        "--vary",
        "controller.scheme=inequality,none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let progress: Vec<&str> = err.lines().filter(|l| l.starts_with("stress: ")).collect();
    // two variants of 40 seeds: at most 10 lines each (a tenth: 4 runs), not 40
    assert!(
        (2..=20).contains(&progress.len()),
        "{} progress lines:\n{err}",
        progress.len()
    );
    assert!(
        progress.iter().any(|l| l.contains("40/40 done (100 %)")),
        "{err}"
    );
    assert!(!err.contains("1/40 done"), "a line per run:\n{err}");
    // the console's speed bins are comparison.md's bands, labelled alike
    let md = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    let console_bands: Vec<&str> = text
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            SPEED_BANDS
                .iter()
                .find(|(label, _, _)| l.starts_with(&format!("{label} ")))
                .map(|b| b.0)
        })
        .collect();
    assert!(!console_bands.is_empty(), "no speed band printed:\n{text}");
    for b in &console_bands {
        assert!(
            md.contains(&format!(" {b} |")),
            "'{b}' not a comparison.md band:\n{md}"
        );
    }
    assert!(
        !text.contains("speed ≤") && !text.contains("speed 0."),
        "{text}"
    );
    for l in text.lines() {
        assert!(!l.trim_start().starts_with("1 obstacles"), "{l}");
    }
}
