//! `agent db build|merge|query|stats` end to end: what a build stores, interrupted and killed
//! builds resuming to the same rows, shards merged, job counts, the online scenery filter of
//! queries, and refused or damaged files.
//!
//! Builds use one or two built-in objects and one MVBB box with a few variations, a few seconds
//! of simulation each. Rows are compared on everything deterministic (position, outcome, seed),
//! never on wall time or timestamps.

use std::path::{Path, PathBuf};

use std::process::{Child, Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use competition::hand_shapes::{hand_overlaps, open_hand_shapes};
use competition::scene::SceneFile;
use grasp_db::Store;
use grasp_sim::hand::model::{HandModel, RollingJoints};
use hand_api::{HandConfig, HandEmulator, HandPlugin};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use test_support::assert_clean_error;

/// The build every comparison is made against: the box (successes and failures) and the
/// cylinder, one box of the decomposition, 16 candidates each.
const BUILD: &[&str] = &[
    "--hand",
    "softhand",
    "--planner",
    "mvbb",
    "--objects",
    "box",
    "cylinder",
    "--planner-params",
    r#"{"boxes":1,"per_box":16}"#,
    "--progress",
    "quiet",
];

/// The `agent` binary, with no hand path and no array-job variables from the environment
/// (a test run inside a Slurm job must not build a shard).
fn agent_command() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_agent"));
    command.env_remove("GRASP_HAND_PATH");
    for var in [
        grasp_db::SLURM_ARRAY_TASK_ID,
        grasp_db::SLURM_ARRAY_TASK_COUNT,
        grasp_db::SLURM_ARRAY_TASK_MIN,
        grasp_db::SLURM_ARRAY_TASK_STEP,
        grasp_db::JOB_COMPLETION_INDEX,
        grasp_db::JOB_COMPLETION_COUNT,
    ] {
        command.env_remove(var);
    }
    command
}

fn agent(args: &[&str]) -> Output {
    agent_command().args(args).output().expect("run agent")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Asserts exit code 0 and returns stdout.
fn ok(o: Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(0),
        "agent failed: {}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    text(&o.stdout)
}

fn json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

/// The `agent db build` flags of a quiet SoftHand build of the built-in box with the MVBB
/// planner's parameters `planner_params` and `jobs` workers.
fn softhand_box_build_args<'a>(planner_params: &'a str, jobs: &'a str) -> [&'a str; 10] {
    [
        "--hand",
        "softhand",
        "--objects",
        "box",
        "--planner-params",
        planner_params,
        "--progress",
        "quiet",
        "--jobs",
        jobs,
    ]
}

/// `agent db build --db DB` with `args` and `extra`.
fn build_command(db: &Path, args: &[&str], extra: &[&str]) -> Command {
    let mut command = agent_command();
    command
        .args(["db", "build", "--db"])
        .arg(db)
        .args(args)
        .args(extra);
    command
}

fn build(db: &Path, args: &[&str], extra: &[&str]) -> serde_json::Value {
    let o = build_command(db, args, extra)
        .arg("--json")
        .output()
        .expect("run agent");
    json(&ok(o))
}

/// One stored trial, on everything deterministic.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    position: usize,
    object: String,
    candidate: usize,
    success: bool,
    object_dz: f64,
    unstable: bool,
    failure: Option<String>,
    runner_error: bool,
    seed: u64,
    sim_time_s: f64,
}

fn open(path: &Path) -> Store {
    Store::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn rows(path: &Path) -> Vec<Row> {
    let store = open(path);
    store
        .trials()
        .unwrap()
        .into_iter()
        .map(|r| Row {
            position: store.work_list().position(&r.item).expect("listed item"),
            object: r.item.object.name.clone(),
            candidate: r.item.candidate,
            success: r.outcome.success,
            object_dz: r.outcome.object_dz,
            unstable: r.outcome.unstable,
            failure: r.outcome.failure.clone(),
            runner_error: r.runner_error,
            seed: r.seed,
            sim_time_s: r.outcome.sim_time_s,
        })
        .collect()
}

/// Asserts that two files hold the same work list and the same rows.
fn assert_same_database(a: &Path, b: &Path) {
    let (sa, sb) = (open(a), open(b));
    assert_eq!(
        sa.work_list().items(),
        sb.work_list().items(),
        "work lists of {} and {}",
        a.display(),
        b.display()
    );
    let (ra, rb) = (rows(a), rows(b));
    assert_eq!(
        ra.len(),
        sa.work_list().len(),
        "{} is incomplete",
        a.display()
    );
    assert_eq!(ra, rb, "rows of {} and {}", a.display(), b.display());
    let (ta, tb) = (sa.trials().unwrap(), sb.trials().unwrap());
    assert!(ta.iter().zip(&tb).all(|(x, y)| x.same_result(y)));
}

/// The uninterrupted reference build of [`BUILD`] with `--jobs 2`, made once per test run.
fn reference() -> &'static Path {
    static REFERENCE: OnceLock<PathBuf> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let db = test_support::scratch_dir("db-reference").join("reference.sqlite");
        let summary = build(&db, BUILD, &["--jobs", "2"]);
        assert_eq!(summary["remaining"], 0, "{summary}");
        assert_eq!(summary["interrupted"], false, "{summary}");
        db
    })
}

#[test]
fn a_build_stores_successes_and_failures() {
    let db = reference();
    let store = open(db);
    let rows = rows(db);
    let items = store.work_list().len();
    assert!(items > 0);
    assert_eq!(rows.len(), items, "every item has a trial");
    let positions: Vec<usize> = rows.iter().map(|r| r.position).collect();
    assert_eq!(positions, (0..items).collect::<Vec<_>>());
    for object in ["box", "cylinder"] {
        assert!(
            rows.iter().any(|r| r.object == object),
            "no trial of the {object}"
        );
    }
    let successes: Vec<&Row> = rows.iter().filter(|r| r.success).collect();
    let failures: Vec<&Row> = rows.iter().filter(|r| !r.success).collect();
    assert!(!successes.is_empty(), "no success in {rows:#?}");
    assert!(!failures.is_empty(), "no failure in {rows:#?}");
    for r in &successes {
        assert!(r.object_dz > 0.1, "a success rose 0.1 m or more: {r:?}");
        assert!(
            r.failure.is_none() && !r.unstable && r.sim_time_s > 0.0,
            "{r:?}"
        );
    }
    for r in &failures {
        assert!(r.failure.is_some(), "a failure says why: {r:?}");
    }
    // At least one failure is a simulated grasp that did not lift the object.
    assert!(
        failures
            .iter()
            .any(|r| r.sim_time_s > 0.0 && r.object_dz < 0.1),
        "{failures:#?}"
    );
    assert!(rows.iter().all(|r| !r.runner_error), "{rows:#?}");
    // Seeds come from the items and the base seed (0) alone.
    let base_seed = store.base_seed().expect("bound by the build");
    assert_eq!(base_seed, 0);
    for (record, row) in store.trials().unwrap().iter().zip(&rows) {
        assert_eq!(row.seed, record.item.seed(base_seed));
    }
    // `agent db stats --json` counts the same.
    let stats = json(&ok(agent(&[
        "db",
        "stats",
        "--db",
        db.to_str().unwrap(),
        "--json",
    ])));
    assert_eq!(stats["total"]["items"], items);
    assert_eq!(stats["total"]["trials"], rows.len());
    assert_eq!(stats["total"]["successes"], successes.len());
    assert_eq!(stats["per_object"].as_array().unwrap().len(), 2);
    let human = ok(agent(&["db", "stats", "--db", db.to_str().unwrap()]));
    assert!(
        human.contains("hand softhand, planner mvbb") && human.contains("cylinder"),
        "{human}"
    );
    // A second build of the same file has nothing left to do.
    let again = build(db, BUILD, &["--jobs", "2"]);
    assert_eq!(again["executed"], 0, "{again}");
    assert_eq!(again["already_done"], items, "{again}");
}

/// Regression: a single lift trial of the compliant hand is often a lucky one (a stored grasp
/// of a YCB can held it at 4 of 13 headings), so a build can ask for replicas with the object
/// turned under the hand and keep only the grasps that held in three in four of them.
#[test]
fn robustness_replicas_keep_only_grasps_that_hold_with_the_object_turned() {
    let db = test_support::scratch_dir("db-robustness").join("robust.sqlite");
    let summary = build(&db, BUILD, &["--jobs", "2", "--robustness", "2"]);
    assert_eq!(summary["remaining"], 0, "{summary}");
    let single = rows(reference());
    let robust = rows(&db);
    assert_eq!(single.len(), robust.len());
    let mut replicated = 0;
    for (one, many) in single.iter().zip(&robust) {
        assert_eq!((one.position, one.seed), (many.position, many.seed));
        if !one.success {
            // Nothing to replicate: the same trial, the same row.
            assert_eq!(one, many);
            continue;
        }
        replicated += 1;
        // The nominal trial and two replicas, each about as long as the nominal one.
        assert!(
            many.sim_time_s > 2.5 * one.sim_time_s,
            "replicas were simulated: {one:?} {many:?}"
        );
        assert_eq!(one.object_dz, many.object_dz, "the nominal rise is kept");
        if !many.success {
            let why = many.failure.as_deref().unwrap_or_default();
            assert!(why.contains("of 2 replicas"), "{why}");
        }
    }
    assert!(replicated > 0, "no success to replicate in {single:#?}");
    assert!(robust.iter().filter(|r| r.success).count() <= replicated);
    // The replica count is part of the configuration a file is bound to.
    let other = build_command(&db, BUILD, &["--jobs", "2"])
        .output()
        .expect("run agent");
    assert!(
        !other.status.success(),
        "a build without replicas resumed it"
    );
}

/// Waits until the build writing `db` has committed at least `count` trials, then returns
/// how many it had. Panics if the child ends first.
fn wait_for_trials(child: &mut Child, db: &Path, count: usize) -> usize {
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        if let Some(status) = child.try_wait().expect("child status") {
            panic!(
                "the build ended ({status}) before {count} trials were stored in {}",
                db.display()
            );
        }
        // The file appears complete (it is renamed into place); reads wait for the writer.
        if let Ok(store) = Store::open(db)
            && store.done_count() >= count
        {
            return store.done_count();
        }
        assert!(Instant::now() < deadline, "no progress in {}", db.display());
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn an_interrupted_and_a_killed_build_resume_to_the_same_rows() {
    let db = test_support::scratch_dir("db-kill").join("grasps.sqlite");
    let quiet = |mut c: Command| {
        c.stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn agent")
    };
    // Ctrl-C (SIGINT): the trials in flight finish and are committed, exit code 130.
    let mut child = quiet(build_command(&db, BUILD, &["--jobs", "2"]));
    wait_for_trials(&mut child, &db, 2);
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(status.success());
    let o = child.wait_with_output().expect("wait for agent");
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("run the same command again to resume"),
        "{err}"
    );
    let after_interrupt = open(&db).done_count();
    let total = open(&db).work_list().len();
    assert!(
        after_interrupt < total,
        "the build finished before it was interrupted"
    );
    // SIGKILL mid-build: at most the trials in flight are lost; the file stays valid.
    let mut child = quiet(build_command(&db, BUILD, &["--jobs", "2"]));
    wait_for_trials(&mut child, &db, after_interrupt + 2);
    child.kill().expect("SIGKILL");
    child.wait().expect("wait for agent");
    let after_kill = open(&db).done_count();
    assert!(
        after_kill > after_interrupt && after_kill < total,
        "killed with {after_kill} of {total} trials stored (had {after_interrupt})"
    );
    // The same command again runs exactly the missing items.
    let summary = build(&db, BUILD, &["--jobs", "2"]);
    assert_eq!(summary["already_done"], after_kill, "{summary}");
    assert_eq!(summary["executed"], total - after_kill, "{summary}");
    assert_eq!(summary["remaining"], 0, "{summary}");
    assert_same_database(&db, reference());
}

#[test]
fn two_shards_merged_equal_the_unsharded_build() {
    let dir = test_support::scratch_dir("db-shards");
    let files: Vec<PathBuf> = (0..2)
        .map(|i| dir.join(format!("grasps-{i}.sqlite")))
        .collect();
    // Both shards at once, one job each, as two array tasks would.
    let children: Vec<Child> = files
        .iter()
        .enumerate()
        .map(|(i, file)| {
            build_command(file, BUILD, &["--jobs", "1", "--shard", &format!("{i}/2")])
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("spawn agent")
        })
        .collect();
    for child in children {
        ok(child.wait_with_output().expect("wait for agent"));
    }
    for (i, file) in files.iter().enumerate() {
        let store = open(file);
        assert_eq!(store.shard(), grasp_db::Shard::new(i, 2).unwrap());
        let positions: Vec<usize> = rows(file).iter().map(|r| r.position).collect();
        assert!(!positions.is_empty());
        assert!(positions.iter().all(|p| p % 2 == i), "{positions:?}");
    }
    let merged = dir.join("grasps.sqlite");
    let [s0, s1] = [0, 1].map(|i| files[i].to_str().unwrap());
    // One shard alone is not the database.
    let partial = dir.join("partial.sqlite");
    let o = agent(&["db", "merge", partial.to_str().unwrap(), s0]);
    assert_clean_error(&o, &[]);
    assert!(!partial.exists());
    let stdout = ok(agent(&["db", "merge", merged.to_str().unwrap(), s0, s1]));
    assert!(stdout.contains("from 2 files"), "{stdout}");
    assert_eq!(open(&merged).shard(), grasp_db::Shard::ALL);
    assert_same_database(&merged, reference());
}

#[test]
fn array_job_environments_select_the_shard() {
    let dir = test_support::scratch_dir("db-array-env");
    let small = softhand_box_build_args(r#"{"boxes":1,"per_box":4}"#, "1");
    // A Slurm task of --array=1-2 (task 2 is shard 1/2), as agent/deploy/slurm-db-build.sh.
    let slurm = dir.join("grasps-2.sqlite");
    let o = build_command(&slurm, &small, &[])
        .env(grasp_db::SLURM_ARRAY_TASK_ID, "2")
        .env(grasp_db::SLURM_ARRAY_TASK_COUNT, "2")
        .env(grasp_db::SLURM_ARRAY_TASK_MIN, "1")
        .output()
        .unwrap();
    assert!(ok(o).contains("shard 1/2"));
    // Pod 0 of a Kubernetes Indexed Job with 2 completions, as agent/deploy/k8s-db-build.yaml.
    let k8s = dir.join("grasps-0.sqlite");
    let o = build_command(&k8s, &small, &[])
        .env(grasp_db::JOB_COMPLETION_INDEX, "0")
        .env(grasp_db::JOB_COMPLETION_COUNT, "2")
        .output()
        .unwrap();
    assert!(ok(o).contains("shard 0/2"));
    assert_eq!(open(&slurm).shard(), grasp_db::Shard::new(1, 2).unwrap());
    assert_eq!(open(&k8s).shard(), grasp_db::Shard::new(0, 2).unwrap());
    // Without its count, a pod's index is refused rather than guessed.
    let o = build_command(&dir.join("no-count.sqlite"), &small, &[])
        .env(grasp_db::JOB_COMPLETION_INDEX, "0")
        .output()
        .unwrap();
    assert_clean_error(&o, &["JOB_COMPLETION_INDEX", "JOB_COMPLETION_COUNT"]);
    let merged = dir.join("grasps.sqlite");
    ok(agent(&[
        "db",
        "merge",
        merged.to_str().unwrap(),
        k8s.to_str().unwrap(),
        slurm.to_str().unwrap(),
    ]));
    let unsharded = dir.join("unsharded.sqlite");
    build(&unsharded, &small, &[]);
    assert_same_database(&merged, &unsharded);
}

#[test]
fn one_job_and_two_jobs_give_the_same_rows() {
    let db = test_support::scratch_dir("db-jobs").join("grasps.sqlite");
    let summary = build(&db, BUILD, &["--jobs", "1"]);
    assert_eq!(summary["remaining"], 0, "{summary}");
    assert_same_database(&db, reference());
}

/// A lift scene with the built-in box on the ground at the origin and, if `wall` is given,
/// a 3 cm thick, 30 cm high slab whose near face is at x = `wall` (an open-topped box of the
/// scene format, 3 cm wide).
fn scene_file(dir: &Path, wall: Option<f64>) -> PathBuf {
    let mut text = String::from(
        "name = \"wall\"\ntask = \"lift\"\ntime_limit = 20.0\n\n[scoring]\nlifted = 1.0\n\n[ground]\nfriction = 0.5\n\n\
         [objects]\nset = \"builtin\"\nnames = [\"box\"]\ncount = 1\nplacement = \"ground\"\n",
    );
    if let Some(x) = wall {
        text.push_str(&format!(
            "\n[[boxes]]\nname = \"wall\"\nposition = [{}, 0.0, 0.0]\nsize = [0.03, 0.5, 0.3]\n\
             wall = 0.005\nfriction = 0.5\n",
            x + 0.015
        ));
    }
    let path = dir.join(match wall {
        Some(x) => format!("wall-{x}.toml"),
        None => "no-wall.toml".to_string(),
    });
    std::fs::write(&path, text).unwrap();
    path
}

fn query(db: &Path, scene: Option<&Path>) -> serde_json::Value {
    let mut args = vec![
        "db",
        "query",
        "--db",
        db.to_str().unwrap(),
        "--object",
        "box",
    ];
    if let Some(scene) = scene {
        args.extend(["--scene", scene.to_str().unwrap()]);
    }
    args.push("--json");
    json(&ok(agent(&args)))
}

fn isometry(p: &[f64]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(p[6], p[3], p[4], p[5])),
    )
}

fn pose_of(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .expect("pose array")
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

#[test]
fn queries_return_only_grasps_whose_open_hand_clears_a_wall() {
    let dir = test_support::scratch_dir("db-query");
    let db = dir.join("box.sqlite");
    build(
        &db,
        &[
            "--hand",
            "softhand",
            "--objects",
            "box",
            "--planner-params",
            r#"{"boxes":1,"per_box":12}"#,
            "--progress",
            "quiet",
        ],
        &["--jobs", "2"],
    );
    let stored: Vec<grasp_db::TrialRecord> = open(&db)
        .trials()
        .unwrap()
        .into_iter()
        .filter(|r| r.outcome.success)
        .collect();
    assert!(stored.len() >= 2, "too few successes to filter: {stored:?}");

    // No scene: the box at rest on the ground, every stored success comes back.
    let alone = query(&db, None);
    assert_eq!(alone["stored_successes"], stored.len(), "{alone}");
    let free = query(&db, Some(&scene_file(&dir, None)));
    let free_grasps = free["grasps"].as_array().unwrap();
    assert!(
        !free_grasps.is_empty(),
        "nothing clears the bare ground: {free}"
    );
    assert_eq!(free_grasps.len(), alone["grasps"].as_array().unwrap().len());

    // The same check as the filter's, done here from the hand model and the scene file: the
    // open hand at the grasp and every 5 mm of a 0.1 m approach back along its z axis.
    let hand = softhand::SoftHand::create(&HandConfig::default()).unwrap();
    let model =
        HandModel::from_description_with(hand.description(), RollingJoints::Merged).unwrap();
    let shapes = open_hand_shapes(&model);
    let collides = |world: &Isometry3<f64>, scenery: &[competition::scene::SceneryPart]| {
        let approach = world.rotation * Vector3::z();
        (0..=20).any(|k| {
            let back = -approach * 0.1 * k as f64 / 20.0;
            hand_overlaps(&shapes, &(Translation3::from(back) * world), scenery)
        })
    };

    // Walls right next to the box (1 cm away), then further off.
    let mut strictly_fewer = Vec::new();
    let mut selective = false;
    for wall in [0.04, 0.06, 0.08] {
        let path = scene_file(&dir, Some(wall));
        let (scene, source) = SceneFile::load(path.to_str().unwrap()).unwrap();
        let instance = scene.instantiate(&source, 1).unwrap();
        let placed = &instance.objects[0];
        assert_eq!(placed.model.name, "box");
        let environment = instance.environment();
        assert!(environment.iter().any(|p| p.name == "wall"));

        let result = query(&db, Some(&path));
        let grasps = result["grasps"].as_array().unwrap();
        let returned: Vec<u64> = grasps
            .iter()
            .map(|g| g["candidate"].as_u64().unwrap())
            .collect();
        for g in grasps {
            let world = isometry(&pose_of(&g["world_pose"]));
            // Where compete goes: the stored grasp on the placed object, moved back along its
            // approach as far as the open hand needed.
            let back_off = g["back_off"].as_f64().unwrap();
            assert!((0.0..=0.2).contains(&back_off), "{g}");
            let expected = placed.pose
                * isometry(&pose_of(&g["pose"]))
                * Translation3::new(0.0, 0.0, -back_off);
            assert!(
                (world.translation.vector - expected.translation.vector).norm() < 1e-9
                    && world.rotation.angle_to(&expected.rotation) < 1e-9,
                "world_pose is the object's pose times the grasp, backed off: {g}"
            );
            assert!(
                !collides(&world, &environment),
                "wall at {wall}: the open hand of a returned grasp hits the scenery: {g}"
            );
            assert!(
                free_grasps.iter().any(|f| f["candidate"] == g["candidate"]),
                "a grasp blocked without the wall is returned with it: {g}"
            );
        }
        // What was left out does hit the wall (or the ground) somewhere on its approach.
        for r in stored
            .iter()
            .filter(|r| !returned.contains(&(r.item.candidate as u64)))
        {
            let world = placed.pose * isometry(&r.item.pose);
            assert!(
                collides(&world, &environment),
                "wall at {wall}: candidate {} clears the scenery but was filtered out",
                r.item.candidate
            );
        }
        if grasps.len() < free_grasps.len() {
            strictly_fewer.push(wall);
        }
        if !grasps.is_empty() && grasps.len() < free_grasps.len() {
            selective = true;
        }
    }
    assert!(
        strictly_fewer.contains(&0.04),
        "a wall 1 cm from the box blocks some grasps (walls that did: {strictly_fewer:?})"
    );
    assert!(
        selective,
        "no wall keeps some grasps and blocks others (walls that blocked some: {strictly_fewer:?})"
    );
}

#[test]
fn other_configurations_and_damaged_files_are_refused_clearly() {
    let dir = test_support::scratch_dir("db-errors");
    let db = dir.join("grasps.sqlite");
    let small = softhand_box_build_args(r#"{"boxes":1,"per_box":2}"#, "2");
    build(&db, &small, &[]);
    let before = rows(&db);
    let name = db.to_str().unwrap();

    // Another hand, another planner, other planner parameters.
    let mut other_hand = small.to_vec();
    other_hand[1] = "reflex";
    let o = build_command(&db, &other_hand, &[]).output().unwrap();
    assert_clean_error(&o, &[name, "another hand", "softhand", "reflex"]);
    let mut other_planner = small.to_vec();
    other_planner.splice(4..6, ["--planner", "topdown"]);
    let o = build_command(&db, &other_planner, &[]).output().unwrap();
    assert_clean_error(&o, &[name, "another planner", "mvbb", "topdown"]);
    let mut other_params = small.to_vec();
    other_params[5] = r#"{"boxes":1,"per_box":3}"#;
    let o = build_command(&db, &other_params, &[]).output().unwrap();
    assert_clean_error(&o, &[name, "another planner.config", "per_box"]);
    assert_eq!(rows(&db), before, "a refused build leaves the file alone");

    // Damaged files: garbage, a truncated database, an empty file, a missing one.
    let garbage = dir.join("garbage.sqlite");
    let bytes: Vec<u8> = (0..8192u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    std::fs::write(&garbage, bytes).unwrap();
    let truncated = dir.join("truncated.sqlite");
    let full = std::fs::read(&db).unwrap();
    std::fs::write(&truncated, &full[..full.len() / 2]).unwrap();
    let empty = dir.join("empty.sqlite");
    std::fs::write(&empty, b"").unwrap();
    for file in [&garbage, &truncated, &empty] {
        let f = file.to_str().unwrap();
        for args in [
            vec!["db", "stats", "--db", f],
            vec!["db", "query", "--db", f, "--object", "box"],
            vec![
                "db",
                "build",
                "--db",
                f,
                "--hand",
                "softhand",
                "--objects",
                "box",
            ],
        ] {
            let o = agent(&args);
            assert_clean_error(&o, &[f, "not a valid grasp database"]);
        }
        let out = dir.join("merged.sqlite");
        let o = agent(&["db", "merge", out.to_str().unwrap(), f]);
        assert_clean_error(&o, &[f, "not a valid grasp database"]);
        assert!(!out.exists());
    }
    let missing = dir.join("missing.sqlite");
    let o = agent(&["db", "stats", "--db", missing.to_str().unwrap()]);
    assert_clean_error(&o, &[missing.to_str().unwrap(), "no such grasp database"]);
}
