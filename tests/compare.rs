//! `agent compare` end to end: two hands × two grasp sources × two scenes, one run each, and
//! the up-front validation that fails before any run.

use std::path::Path;
use std::process::Output;

fn agent(args: &[&str]) -> Output {
    test_support::run_agent(env!("CARGO_BIN_EXE_agent"), args)
}

/// `agent compare --out OUT --hands HANDS --planners PLANNERS --scenes SCENES` with `extra`
/// flags.
fn compare(out: &Path, [hands, planners, scenes]: [&str; 3], extra: &[&str]) -> Output {
    let out = out.to_str().unwrap();
    let grid = ["--hands", hands, "--planners", planners, "--scenes", scenes];
    agent(&[&["compare", "--out", out][..], &grid, extra].concat())
}

fn read(path: &std::path::Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn compare_writes_the_table_and_the_plot() {
    let dir = test_support::scratch_dir("compare");
    let out = dir.join("out");
    let o = compare(
        &out,
        ["softhand,reflex", "top,topdown", "single,balls"],
        &["--runs", "1", "--seed", "3", "--json"],
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    for name in ["compare.md", "compare.csv", "compare.json", "compare.svg"] {
        assert!(out.join(name).is_file(), "{name} missing; stderr: {stderr}");
    }

    // --json prints the same table compare.json holds.
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let j: serde_json::Value = serde_json::from_str(&read(&out.join("compare.json"))).unwrap();
    assert_eq!(printed["cells"].as_array().unwrap().len(), 8);
    assert_eq!(j["runs"], 1);
    assert_eq!(j["seed"], 3);
    assert_eq!(j["hands"], serde_json::json!(["softhand", "reflex"]));
    assert_eq!(j["planners"], serde_json::json!(["top", "topdown"]));
    assert_eq!(j["scenes"], serde_json::json!(["single", "balls"]));
    let cells = j["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2 * 2 * 2);
    for c in cells {
        for key in [
            "hand",
            "planner",
            "scene",
            "task",
            "runs",
            "errors",
            "objects",
            "successes",
            "success_rate",
            "ci_low",
            "ci_high",
            "mean_score",
            "sd_score",
            "grasped",
            "mean_time_to_grasp_s",
            "mean_wall_time_s",
            "rtf",
            "per_run",
        ] {
            assert!(c.get(key).is_some(), "cell without {key}: {c}");
        }
        assert_eq!(c["runs"], 1, "{c}");
        assert_eq!(c["errors"], 0, "{c}");
        let objects = c["objects"].as_u64().unwrap();
        match c["scene"].as_str().unwrap() {
            "single" => assert_eq!(objects, 1),
            "balls" => assert_eq!(objects, 10),
            other => panic!("scene {other}"),
        }
        let rate = c["success_rate"].as_f64().unwrap();
        let (lo, hi) = (
            c["ci_low"].as_f64().unwrap(),
            c["ci_high"].as_f64().unwrap(),
        );
        assert!(
            0.0 <= lo && lo <= rate && rate <= hi && hi <= 1.0,
            "{rate} not in [{lo}, {hi}]"
        );
        assert_eq!(c["per_run"][0]["seed"], 3);
        // Every object's turn ended one way or another, and only one.
        let handled: u64 = c["handling"]
            .as_object()
            .expect("cell without handling counts")
            .values()
            .map(|n| n.as_u64().unwrap())
            .sum();
        assert_eq!(handled, objects, "{c}");
    }

    let csv = read(&out.join("compare.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 8, "{csv}");
    assert!(lines[0].starts_with("hand,planner,scene,task,runs,"));
    let columns = lines[0].split(',').count();
    assert!(
        lines.iter().all(|l| l.split(',').count() == columns),
        "{csv}"
    );

    let md = read(&out.join("compare.md"));
    assert_eq!(md.lines().filter(|l| l.starts_with("| ")).count(), 1 + 8);

    let svg = read(&out.join("compare.svg"));
    assert!(svg.starts_with("<svg"), "{svg}");
    assert!(svg.trim_end().ends_with("</svg>"));
    for label in ["softhand", "reflex", "top", "topdown", "single", "balls"] {
        assert!(svg.contains(label), "the plot does not name {label}");
    }
}

/// `--push-leftovers` reaches the shelf agent of every cell, and the pushed objects are
/// counted: a lone orange of 10 kg, twenty times the competition's mass, which the SoftHand's
/// top grasps do not lift, pushed off the shelf into the box.
#[test]
fn compare_pushes_the_leftovers_off_the_shelf_when_asked() {
    let Some(data) = test_support::test_data() else {
        return;
    };
    let dir = test_support::scratch_dir("compare-push");
    let edits = test_support::lone_object_edits("orange", ["-0.1, 0.5", "0.1, 0.7"]);
    let edits: Vec<(&str, &str)> = edits
        .iter()
        .map(|(f, t)| (*f, t.as_str()))
        .chain([("mass = 0.5", "mass = 10.0")])
        .collect();
    let scene = test_support::ycb_shelf_scene(&data, &dir, 120.0, &edits);
    let out = dir.join("out");
    let o = compare(
        &out,
        ["softhand", "top", scene.to_str().unwrap()],
        &["--runs", "1", "--seed", "1", "--push-leftovers"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let column = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(column("pushed"), "1", "{csv}");
    assert_eq!(column("successes"), "1", "{csv}");
}

#[test]
fn compare_checks_everything_before_running() {
    let dir = test_support::scratch_dir("compare-bad");
    let out = dir.join("out");
    for (args, mentions) in [
        (
            vec!["--hands", "softhand", "--planners", "top,nope"],
            "nope",
        ),
        (vec!["--hands", "softhand,nohand"], "nohand"),
        (
            vec!["--hands", "softhand", "--scenes", "single,nowhere"],
            "nowhere",
        ),
        (vec!["--hands", "softhand", "--planners", "db"], "--db"),
        (vec!["--hands", "softhand", "--runs", "0"], "--runs"),
    ] {
        let mut all = vec!["compare", "--out", out.to_str().unwrap()];
        all.extend(args.iter().copied());
        let started = std::time::Instant::now();
        let o = agent(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        let line = err
            .lines()
            .find(|l| l.starts_with("error: "))
            .unwrap_or_else(|| panic!("{args:?}: no error line in {err}"));
        assert!(line.contains(mentions), "{args:?}: {line}");
        // No run started: nothing was written and the error came at once.
        assert!(!err.contains("[1/"), "{args:?}: a run started: {err}");
        assert!(!out.exists(), "{args:?} created the output directory");
        assert!(started.elapsed().as_secs() < 30);
    }
}

/// A hand may have several databases (chained, as `agent compete --db A --db B`); every one
/// is checked before the first run.
#[test]
fn every_database_of_a_hand_is_checked_before_running() {
    let dir = test_support::scratch_dir("compare-dbs");
    let db = dir.join("box.sqlite");
    test_support::build_softhand_database(env!("CARGO_BIN_EXE_agent"), &db, "box", 2);
    let out = dir.join("out");
    let first = format!("softhand={}", db.display());
    let second = format!("softhand={}", dir.join("missing.sqlite").display());
    let o = compare(
        &out,
        ["softhand", "db", "single"],
        &["--db", &first, "--db", &second],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("missing.sqlite"), "{err}");
    assert!(!err.contains("[1/"), "a run started: {err}");
    assert!(!out.exists());
}
