//! `agent compete` end to end: seeded runs replay exactly, the ball task scores, every run
//! writes a log, and a grasp database drives the shelf agent.

use std::path::Path;
use std::process::Output;

use test_support::TestData;

fn agent(args: &[&str]) -> Output {
    test_support::run_agent(env!("CARGO_BIN_EXE_agent"), args)
}

fn json(o: &Output) -> serde_json::Value {
    assert!(
        o.status.success(),
        "agent failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {} / {}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    })
}

/// Scores and per-object outcomes of a `--json` report (the wall times differ run to run).
fn outcomes(report: &serde_json::Value) -> Vec<(f64, Vec<String>)> {
    report["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let objects = r["objects"]
                .as_array()
                .unwrap()
                .iter()
                .map(|o| format!("{} {} {}", o["name"], o["placement"], o["position"]))
                .collect();
            (r["score"].as_f64().unwrap(), objects)
        })
        .collect()
}

#[test]
fn the_same_seed_replays_the_same_shelf_runs() {
    let args = [
        "compete", "--scene", "shelf", "--hand", "softhand", "--runs", "2", "--seed", "1", "--json",
    ];
    let first = json(&agent(&args));
    let second = json(&agent(&args));
    assert_eq!(outcomes(&first), outcomes(&second));
    // Another seed draws other objects or places them elsewhere.
    let other = json(&agent(&[
        "compete", "--scene", "shelf", "--hand", "softhand", "--runs", "1", "--seed", "7", "--json",
    ]));
    assert_ne!(outcomes(&other)[0].1, outcomes(&first)[0].1);
}

#[test]
fn balls_replay_and_score_with_the_robotiq_hand() {
    let dir = test_support::scratch_dir("compete-balls");
    let args = [
        "compete",
        "--scene",
        "balls",
        "--hand",
        "robotiq",
        "--runs",
        "1",
        "--seed",
        "1",
        "--json",
        "--log-dir",
        dir.to_str().unwrap(),
    ];
    let first = json(&agent(&args));
    let second = json(&agent(&args));
    assert_eq!(outcomes(&first), outcomes(&second));
    let score = first["runs"][0]["score"].as_f64().unwrap();
    assert!(score > 0.0, "{first}");
    let log = first["runs"][0]["log"].as_str().expect("a log per run");
    assert!(Path::new(log).is_file(), "{log}");
}

#[test]
fn a_grasp_database_drives_the_agent_and_must_match_the_hand() {
    let dir = test_support::scratch_dir("compete-db");
    let db = dir.join("box.sqlite");
    test_support::build_softhand_database(env!("CARGO_BIN_EXE_agent"), &db, "box", 6);
    let db = db.to_str().unwrap();
    let report = json(&agent(&[
        "compete", "--scene", "single", "--hand", "softhand", "--db", db, "--json",
    ]));
    assert_eq!(report["runs"][0]["score"].as_f64(), Some(1.0), "{report}");
    // Several databases: each one's grasps of an object in turn. One without the box passes
    // it on to the next, so the run is the same as with the box's database alone.
    let other = dir.join("cylinder.sqlite");
    test_support::build_softhand_database(env!("CARGO_BIN_EXE_agent"), &other, "cylinder", 2);
    let other = other.to_str().unwrap();
    let chained = json(&agent(&[
        "compete", "--scene", "single", "--hand", "softhand", "--db", other, "--db", db, "--json",
    ]));
    assert_eq!(outcomes(&chained), outcomes(&report), "{chained}");
    assert_eq!(chained["runs"][0]["grasps"], "db:mvbb+db:mvbb+top");
    let wrong = agent(&[
        "compete", "--scene", "single", "--hand", "reflex", "--db", db, "--json",
    ]);
    assert_eq!(wrong.status.code(), Some(1));
    let err = String::from_utf8_lossy(&wrong.stderr);
    assert!(err.contains("built for hand 'softhand'"), "{err}");
}

/// Regression: the Robotiq hand's open fingers reach past the MVBB planner's palm clearance,
/// so every planned top grasp of the box put them through the ground and the agent skipped
/// the object; planned grasps are now backed off along their approach until the hand clears.
#[test]
fn planned_grasps_of_long_fingers_are_backed_off_the_ground() {
    let report = json(&agent(&[
        "compete",
        "--scene",
        "single",
        "--hand",
        "robotiq",
        "--planner",
        "mvbb",
        "--json",
    ]));
    let run = &report["runs"][0];
    assert_eq!(run["objects"][0]["attempts"].as_u64(), Some(1), "{run}");
    assert_eq!(run["objects"][0]["handling"], "lifted", "{run}");
    assert_eq!(run["score"].as_f64(), Some(1.0), "{run}");
}

/// The built-in box alone on the ground, with `extra` TOML appended (scenery, a time limit).
fn single_box_scene(dir: &Path, name: &str, time_limit: f64, extra: &str) -> String {
    let text = format!(
        "name = \"{name}\"\ntask = \"lift\"\ntime_limit = {time_limit}\n\n[scoring]\nlifted = 1.0\n\n[ground]\n\
         friction = 0.5\n\n[objects]\nset = \"builtin\"\nnames = [\"box\"]\ncount = 1\n\
         placement = \"ground\"\n{extra}"
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn every_object_says_how_the_agent_s_turn_with_it_ended() {
    let dir = test_support::scratch_dir("compete-handling");
    let run = |scene: &str| {
        let report = json(&agent(&[
            "compete", "--scene", scene, "--hand", "robotiq", "--json",
        ]));
        report["runs"][0]["objects"][0].clone()
    };
    // Walls 1.5 cm from every side of the 6 cm box and 20 cm high: the open hand fits nowhere.
    let walls: String = [
        ([0.06, 0.0], [0.03, 0.15]),
        ([-0.06, 0.0], [0.03, 0.15]),
        ([0.0, 0.06], [0.15, 0.03]),
        ([0.0, -0.06], [0.15, 0.03]),
    ]
    .iter()
    .enumerate()
    .map(|(i, ([x, y], [w, d]))| {
        format!(
            "\n[[boxes]]\nname = \"wall_{i}\"\nposition = [{x}, {y}, 0.0]\n\
             size = [{w}, {d}, 0.2]\nwall = 0.005\nfriction = 0.5\n"
        )
    })
    .collect();
    let boxed_in = run(&single_box_scene(&dir, "boxed-in", 20.0, &walls));
    assert_eq!(boxed_in["handling"], "no_usable_grasp", "{boxed_in}");
    assert_eq!(boxed_in["attempts"].as_u64(), Some(0), "{boxed_in}");
    // The time limit ends the run during the first attempt (objects settle for 0.5 s first).
    let hurried = run(&single_box_scene(&dir, "hurried", 0.8, ""));
    assert_eq!(hurried["handling"], "not_reached", "{hurried}");
    assert_eq!(hurried["attempts"].as_u64(), Some(1), "{hurried}");
}

/// One SoftHand run (`agent compete --json`) of the shelf scene with random YCB objects from the
/// test data, the scene's time limit cut to `time_limit` s, `(from, to)` replacements made in
/// the scene file and `extra` arguments to `agent compete`: the run's report and the agent's
/// debug log (its events).
fn softhand_ycb_shelf_run_with(
    data: &TestData,
    name: &str,
    time_limit: f64,
    seed: u64,
    edits: &[(&str, &str)],
    extra: &[&str],
) -> (serde_json::Value, String) {
    let dir = test_support::scratch_dir(name);
    let scene = test_support::ycb_shelf_scene(data, &dir, time_limit, edits);
    let seed = seed.to_string();
    let mut args = test_support::softhand_compete_args(&scene, &seed);
    args.push("--json");
    args.extend_from_slice(extra);
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_agent"))
        .args(&args)
        .env_remove("GRASP_HAND_PATH")
        .env("AGENT_LOG", "competition=debug")
        .output()
        .expect("run agent");
    let report = json(&output);
    let events = String::from_utf8_lossy(&output.stderr).into_owned();
    (report["runs"][0].clone(), events)
}

/// A SoftHand whose motor stalls at a third of its free-closing tendon force: its grasps hold
/// nothing, so every object is left on the shelf for the open hand to push.
const MOTOR_TOO_WEAK_TO_HOLD: [&str; 2] = ["--hand-params", r#"{"tendon_force_max":[0.2]}"#];

/// One named YCB object alone on the shelf, placed at random in `region` (x and y ranges of
/// the scene's `region_min` and `region_max`), with the leftovers pushed off (and `extra`
/// arguments), on seed 1: the run and its events, after asserting that the object was pushed
/// off the shelf and scored. `None` without the test data.
fn lone_object_pushed_and_scored(
    name: &str,
    object: &str,
    region: [&str; 2],
    extra: &[&str],
) -> Option<(serde_json::Value, String)> {
    let (run, events) = lone_object_run(name, object, region, 1, extra)?;
    let entry = object_named(&run, object);
    assert_eq!(entry["handling"], "pushed", "{entry}");
    assert_eq!(entry["placement"], "scored", "{entry}");
    Some((run, events))
}

/// One named YCB object alone on the shelf, placed at random in `region`, with the leftovers
/// pushed off (and `extra` arguments), on `seed`: the run and its events. `None` without the
/// test data.
fn lone_object_run(
    name: &str,
    object: &str,
    region: [&str; 2],
    seed: u64,
    extra: &[&str],
) -> Option<(serde_json::Value, String)> {
    let data = test_support::test_data()?;
    let edits = test_support::lone_object_edits(object, region);
    let edits: Vec<(&str, &str)> = edits.iter().map(|(f, t)| (*f, t.as_str())).collect();
    let args: Vec<&str> = ["--push-leftovers"].iter().chain(extra).copied().collect();
    Some(softhand_ycb_shelf_run_with(
        &data, name, 120.0, seed, &edits, &args,
    ))
}

/// [`lone_object_run`] on each of `seeds`: (seed, run, events). `None` without the test data.
fn lone_object_runs(
    name: &str,
    object: &str,
    region: [&str; 2],
    seeds: &[u64],
    extra: &[&str],
) -> Option<Vec<(u64, serde_json::Value, String)>> {
    seeds
        .iter()
        .map(|&seed| {
            lone_object_run(name, object, region, seed, extra)
                .map(|(run, events)| (seed, run, events))
        })
        .collect()
}

/// Whether an object's entry of a run report says it ended off the shelf: in the box or
/// beside it.
fn left_the_shelf(entry: &serde_json::Value) -> bool {
    ["scored", "dropped"].contains(&entry["placement"].as_str().unwrap_or(""))
}

/// A ball the hand cannot lift is pushed off the shelf's open side by the open hand and lands
/// in the box.
#[test]
fn a_ball_the_hand_cannot_lift_is_pushed_off_the_shelf_into_the_box() {
    let Some((run, _)) = lone_object_pushed_and_scored(
        "push-orange",
        "orange",
        ["-0.1, 0.5", "0.1, 0.7"],
        &MOTOR_TOO_WEAK_TO_HOLD,
    ) else {
        return;
    };
    assert_eq!(run["score"].as_f64(), Some(5.0), "{run}");
}

/// The mini soccer ball (12.6 cm) is too tall for the open SoftHand to pass over under the
/// shelf's roof (its thumb reaches 7 cm below its palm): where it is still on the shelf after
/// the grasp attempts (which may knock it off), the hand pushes it off closed.
#[test]
fn a_ball_too_tall_for_the_open_hand_to_pass_over_is_pushed_off_with_the_hand_closed() {
    let Some(runs) = lone_object_runs(
        "push-soccer-ball",
        "mini_soccer_ball",
        ["-0.1, 0.45", "0.1, 0.55"],
        &[1, 2],
        &[],
    ) else {
        return;
    };
    let mut pushed = 0;
    for (seed, run, events) in runs {
        if !events.contains("push mini_soccer_ball:") {
            continue;
        }
        pushed += 1;
        assert!(
            events.contains("push mini_soccer_ball: in behind it, the hand closed"),
            "seed {seed}: {events}"
        );
        let entry = object_named(&run, "mini_soccer_ball");
        assert_eq!(entry["handling"], "pushed", "seed {seed}: {entry}");
        assert!(
            left_the_shelf(entry),
            "seed {seed}: still on the shelf: {entry}"
        );
    }
    assert!(pushed > 0, "no run pushed the ball");
}

/// A flat object against the back wall leaves the hand no room behind it: it is dragged
/// forward under the palm first, then pushed off into the box.
#[test]
fn an_object_against_the_back_wall_is_dragged_forward_then_pushed_off() {
    // Where a push happens it comes after the drag and the marker ends nearer the open side
    // than where it was placed (y 0.7 to 0.8); whether the push takes it off the shelf, and
    // where it lands, is the push's physics: at least one of the runs takes it off.
    let Some(runs) = lone_object_runs(
        "drag-marker",
        "large_marker",
        ["-0.1, 0.7", "0.1, 0.8"],
        &[1, 4],
        &MOTOR_TOO_WEAK_TO_HOLD,
    ) else {
        return;
    };
    let mut off_the_shelf = 0;
    for (seed, run, events) in runs {
        let entry = object_named(&run, "large_marker");
        let Some(push) = events.find("push large_marker: off the shelf") else {
            continue;
        };
        let drag = events.find("dragged large_marker").expect("a drag");
        assert!(drag < push, "seed {seed}: {events}");
        assert_eq!(entry["handling"], "pushed", "seed {seed}: {entry}");
        let y = entry["position"][1].as_f64().unwrap();
        assert!(y < 0.7, "seed {seed}: not brought forward: {entry}");
        if left_the_shelf(entry) {
            off_the_shelf += 1;
        }
    }
    assert!(off_the_shelf > 0, "no run pushed the marker off the shelf");
}

/// `--push-leftovers` in a scene without a shelf is said to do nothing there, and the run goes
/// on as without it.
#[test]
fn pushing_the_leftovers_without_a_shelf_is_warned_about() {
    let out = agent(&[
        "compete",
        "--scene",
        "single",
        "--hand",
        "reflex",
        "--push-leftovers",
        "--json",
    ]);
    let report = json(&out);
    assert_eq!(report["runs"].as_array().map(Vec::len), Some(1), "{report}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning: --push-leftovers is only used in scenes with a shelf"),
        "{stderr}"
    );
}

/// The outcome of the object called `name` in a run's report.
fn object_named<'a>(run: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    run["objects"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["name"] == name)
        .unwrap_or_else(|| panic!("the run drew no {name}: {run}"))
}

/// Shelf runs of the SoftHand with the named YCB objects alone on the shelf, placed at random
/// in `region`, the time limit cut to `time_limit` s: one run per seed in `seeds`.
fn softhand_shelf_runs_of(
    data: &TestData,
    name: &str,
    objects: &[&str],
    region: [&str; 2],
    time_limit: f64,
    seeds: std::ops::RangeInclusive<u64>,
) -> Vec<serde_json::Value> {
    let [names, low, high] = test_support::lone_object_edits(objects[0], region);
    let names = (
        names.0,
        format!("count = {}\nnames = {objects:?}", objects.len()),
    );
    let edits = [names, low, high];
    let edits: Vec<(&str, &str)> = edits.iter().map(|(f, t)| (*f, t.as_str())).collect();
    seeds
        .map(|seed| {
            let run_name = format!("{name}-{seed}");
            softhand_ycb_shelf_run_with(data, &run_name, time_limit, seed, &edits, &[]).0
        })
        .collect()
}

/// Thin convex parts lying against each other (the scissors and the spatula side by side) do
/// not end a run as unstable: a deep contact manifold point between such parts is confirmed by
/// an exact query of the pair before it counts as an overlap.
#[test]
fn thin_parts_in_contact_do_not_end_a_shelf_run() {
    let Some(data) = test_support::test_data() else {
        return;
    };
    let region = ["-0.05, 0.55", "0.05, 0.65"];
    let runs = softhand_shelf_runs_of(
        &data,
        "thin-parts",
        &["scissors", "spatula"],
        region,
        1.0,
        1..=4,
    );
    for run in &runs {
        assert_eq!(run["unstable"].as_bool(), Some(false), "{run}");
    }
}

/// An object taller than the room under the shelf's roof allows a top grasp of the open hand
/// (the 21 cm cracker box) never drives the hand into the roof: a failed attempt backs out at
/// the height it lifted to, which the grasp filter checked.
#[test]
fn a_tall_object_under_the_shelf_roof_never_drives_the_hand_into_it() {
    let Some(data) = test_support::test_data() else {
        return;
    };
    let runs = softhand_shelf_runs_of(
        &data,
        "shelf-roof",
        &["cracker_box"],
        ["-0.15, 0.45", "0.15, 0.7"],
        30.0,
        1..=2,
    );
    for run in &runs {
        assert_eq!(run["unstable"].as_bool(), Some(false), "{run}");
        assert!(
            object_named(run, "cracker_box")["attempts"].as_u64() >= Some(1),
            "{run}"
        );
    }
}

/// An object that comes out of the shelf with the hand is held and carried to the box, however
/// it settled in the compliant grasp on the way (the agent does not judge it lost by where its
/// centre is relative to its start).
#[test]
fn an_object_lifted_out_of_the_shelf_is_carried_to_the_box() {
    let Some(data) = test_support::test_data() else {
        return;
    };
    let runs = softhand_shelf_runs_of(
        &data,
        "shelf-carry",
        &["large_clamp"],
        ["-0.1, 0.45", "0.1, 0.6"],
        25.0,
        1..=3,
    );
    // A run that ends unstable ends with the object wherever it was (the clamp's jaws can end
    // inside the palm's base during the carry: docs/limitations.md).
    for run in runs.iter().filter(|run| run["unstable"] == false) {
        let clamp = object_named(run, "large_clamp");
        if clamp["handling"] == "lifted" {
            assert_eq!(clamp["placement"], "scored", "{clamp}");
        }
    }
}
