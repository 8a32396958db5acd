//! Bounded work and the command line as users type it: inputs that would run for hours, or
//! that cannot mean what they say, are refused at once with one line naming the input and the
//! valid range.

use std::path::Path;
use std::process::Output;

use test_support::assert_clean_error;

fn agent(args: &[&str]) -> Output {
    test_support::run_agent(env!("CARGO_BIN_EXE_agent"), args)
}

fn trial(extra: &[&str]) -> Output {
    test_support::softhand_box_trial(env!("CARGO_BIN_EXE_agent"), extra)
}

/// `agent compete --scene SCENE --hand softhand` with `extra` flags.
fn compete(scene: &str, extra: &[&str]) -> Output {
    agent(&[&["compete", "--scene", scene, "--hand", "softhand"], extra].concat())
}

/// `agent plan --planner topdown --hand softhand --object MESH --json` with `extra` flags.
fn plan_topdown(mesh: &str, extra: &[&str]) -> Output {
    let args = [
        "plan",
        "--planner",
        "topdown",
        "--hand",
        "softhand",
        "--object",
        mesh,
    ];
    agent(&[&args[..], extra, &["--json"]].concat())
}

/// `agent db build --db DB --hand softhand --objects box --progress quiet` with `extra` flags.
fn build_box_database(db: &Path, extra: &[&str]) -> Output {
    let db = db.to_str().unwrap();
    let args = [
        "db",
        "build",
        "--db",
        db,
        "--hand",
        "softhand",
        "--objects",
        "box",
    ];
    agent(&[&args[..], extra, &["--progress", "quiet"]].concat())
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The built-in scene `name` (`scenes/NAME.toml`) with `from` replaced by `to`, written into
/// `dir`; its path.
fn edited_scene(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let text =
        std::fs::read_to_string(test_support::workspace_root().join(format!("scenes/{name}.toml")))
            .unwrap();
    assert!(text.contains(from), "scenes/{name}.toml has no {from:?}");
    let path = dir.join(format!("{name}-edited.toml"));
    std::fs::write(&path, text.replace(from, to)).unwrap();
    path.to_str().unwrap().to_string()
}

/// Asserts that `agent compete` refuses the built-in scene `name` with `from` replaced by `to`
/// (written into `dir`) with an error line mentioning every string of `must_contain`.
fn assert_edited_scene_refused(dir: &Path, name: &str, edit: [&str; 2], must_contain: &[&str]) {
    let scene = edited_scene(dir, name, edit[0], edit[1]);
    assert_clean_error(&compete(&scene, &[]), must_contain);
}

#[test]
fn negative_numbers_after_a_space_reach_the_range_check() {
    for (flag, names) in [
        ("--substep", &["substep", "from 0.00001 to 0.01"][..]),
        ("--control-step", &["control step", "at most 0.1"]),
        ("--threshold", &["success threshold", "above 0"]),
        ("--contact-frequency", &["contact frequency", "positive"]),
        ("--length-unit", &["length unit", "positive"]),
    ] {
        let line = assert_clean_error(&trial(&[flag, "-1"]), names);
        assert!(line.contains("-1"), "{flag}: {line}");
    }
    assert_clean_error(
        &trial(&["--seed", "-1"]),
        &[
            "--seed",
            "-1",
            "whole number from 0 to 18446744073709551615",
        ],
    );
    assert_clean_error(&trial(&["--command", "-0.3"]), &["closure", "from 0 to 1"]);
}

#[test]
fn settings_that_mean_endless_work_are_refused() {
    assert_clean_error(
        &trial(&["--substep", "1e-9", "--control-step", "1e-9"]),
        &["substep", "0.000000001", "from 0.00001 to 0.01"],
    );
    assert_clean_error(
        &trial(&["--solver-iterations", "4294967295"]),
        &["solver iterations", "4294967295", "from 1 to 100"],
    );
    assert_clean_error(
        &trial(&["--max-triangles", "0"]),
        &["--max-triangles", "4 to 1000000"],
    );
}

#[test]
fn scene_counts_out_of_range_are_refused() {
    let dir = test_support::scratch_dir("limits-counts");
    for count in ["0", "10000"] {
        let (line, field) = (format!("count = {count}\n"), format!("count = {count}"));
        for (name, default, words) in [
            ("balls", "count = 10\n", ["balls", &field, "1 to 100"]),
            ("shelf", "count = 3\n", ["objects", &field, "1 to 20"]),
        ] {
            assert_edited_scene_refused(&dir, name, [default, &line], &words);
        }
    }
}

#[test]
fn objects_that_cannot_be_placed_apart_are_refused() {
    let dir = test_support::scratch_dir("limits-placement");
    // Sixteen balls of 10 cm on a 5 cm grid.
    assert_edited_scene_refused(
        &dir,
        "balls",
        ["spread = 0.35", "spread = 0.05"],
        &["balls", "overlap where the scene places them"],
    );
    // A hundred balls stack 0.74 m high, through the hand waiting 0.65 m above the origin.
    assert_edited_scene_refused(
        &dir,
        "balls",
        ["count = 10\n", "count = 100\n"],
        &["balls", "overlaps the hand where it starts"],
    );
}

#[test]
fn a_scene_file_mistake_is_one_line_naming_file_line_and_field() {
    let dir = test_support::scratch_dir("limits-toml");
    let scene = edited_scene(&dir, "balls", "radius = 0.05", "radius = \"big\"");
    let o = compete(&scene, &[]);
    let line = assert_clean_error(&o, &["balls-edited.toml", "balls.radius", "line "]);
    assert_eq!(stderr(&o).trim(), line, "one line only");

    assert_edited_scene_refused(
        &dir,
        "balls",
        ["position = [0.7, 0.0, 0.0]", "position = [nan, 0.0, 0.0]"],
        &["box 'box2'", "position NaN is not finite"],
    );
}

#[test]
fn output_paths_are_checked_before_the_work_starts() {
    let dir = test_support::scratch_dir("limits-outputs");
    let missing = dir.join("no/such/dir/grasp.svg");
    let o = trial(&["--svg", missing.to_str().unwrap()]);
    assert_clean_error(&o, &["--svg", "does not exist"]);
    assert!(o.stdout.is_empty(), "no trial ran: {:?}", o.stdout);

    let file = dir.join("logs");
    std::fs::write(&file, "not a directory").unwrap();
    assert_clean_error(
        &compete("single", &["--log-dir", file.to_str().unwrap()]),
        &["--log-dir", "logs is a file, not a directory"],
    );
}

#[test]
fn a_directory_is_not_called_a_mesh() {
    let dir = test_support::scratch_dir("limits-object-dir");
    assert_clean_error(
        &agent(&[
            "trial",
            "--hand",
            "softhand",
            "--object",
            dir.to_str().unwrap(),
        ]),
        &["--object", "is a directory"],
    );
}

/// A closed UV sphere of 2 × 20 × 40 triangles as a binary STL.
fn sphere_stl(dir: &Path) -> String {
    let path = dir.join("sphere.stl");
    let mesh = grasp_geometry::builtin::mesh_sphere(0.04, 20, 40);
    grasp_geometry::save_stl(&path, &mesh).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn planning_a_mesh_needs_no_mass() {
    let dir = test_support::scratch_dir("limits-plan-mesh");
    let mesh = sphere_stl(&dir);
    let o = plan_topdown(&mesh, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_mesh_above_the_triangle_limit_is_simplified_saying_so_once_without_colour() {
    let dir = test_support::scratch_dir("limits-max-triangles");
    let mesh = sphere_stl(&dir);
    let o = plan_topdown(&mesh, &["--max-triangles", "300"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert_eq!(err.matches("simplified to").count(), 1, "{err}");
    assert!(err.contains("limit of 300"), "{err}");
    assert!(!err.contains('\u{1b}'), "colour codes in a pipe: {err:?}");
}

#[test]
fn a_second_builder_of_a_database_file_is_refused_at_once() {
    let dir = test_support::scratch_dir("limits-db-lock");
    let db = dir.join("grasps.sqlite");
    let _held = grasp_db::BuildLock::acquire(&db).unwrap();
    let o = build_box_database(&db, &[]);
    assert_clean_error(&o, &["grasps.sqlite", "another build is writing"]);
    assert!(!db.exists(), "nothing was written");
}

#[test]
fn a_resume_with_another_seed_names_the_seed() {
    let dir = test_support::scratch_dir("limits-db-seed");
    let db = dir.join("box.sqlite");
    test_support::build_softhand_database(env!("CARGO_BIN_EXE_agent"), &db, "box", 1);
    let o = build_box_database(
        &db,
        &["--planner-params", r#"{"per_box":1}"#, "--seed", "5"],
    );
    let line = assert_clean_error(&o, &["--seed", "--seed 0", "not 5"]);
    assert!(!line.contains("Some("), "{line}");
}
