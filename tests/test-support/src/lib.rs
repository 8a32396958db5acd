//! Test helpers: the workspace root, scratch directories, running the agent, and the external
//! test data (module [`test_data`]), which every test that reads public models or meshes finds
//! through [`test_data()`] or [`test_data_for`].

use std::path::{Path, PathBuf};

#[cfg(feature = "hand-abi")]
pub mod hand_abi;
pub mod test_data;

pub use test_data::{TestData, required_test_data, test_data, test_data_dir, test_data_for};

/// The workspace root: the nearest ancestor of this crate holding `Cargo.lock`.
pub fn workspace_root() -> PathBuf {
    let mut dir = Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf();
    loop {
        if dir.join("Cargo.lock").exists() {
            return dir;
        }
        assert!(
            dir.pop(),
            "no Cargo.lock above {}",
            env!("CARGO_MANIFEST_DIR")
        );
    }
}

/// A fresh, empty scratch directory under the target directory, unique per call.
pub fn scratch_dir(name: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = workspace_root()
        .join("target/test-scratch")
        .join(format!("{name}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// The `agent` executable's directory for this test build (`target/<profile>`), found from the
/// running test binary (`target/<profile>/deps/<test>`).
pub fn target_profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let deps = exe.parent().expect("deps dir");
    deps.parent().expect("profile dir").to_path_buf()
}

/// The file name of shared library `lib_name` on this platform (`lib<name>.so` on Linux).
pub fn library_file_name(lib_name: &str) -> String {
    format!(
        "{}{lib_name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
}

/// Builds a plugin crate that is not part of the workspace (as a user would build their own
/// hand) into `fixture-plugins` of the target directory, offline, and returns the path of its
/// shared library. Panics with cargo's output if the build fails.
pub fn build_plugin(crate_dir: &Path, lib_name: &str) -> PathBuf {
    let target = target_profile_dir()
        .parent()
        .expect("the target directory")
        .join("fixture-plugins");
    let output = std::process::Command::new(env!("CARGO"))
        .args(["build", "--offline", "--quiet", "--manifest-path"])
        .arg(crate_dir.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target)
        .env_remove("RUSTFLAGS")
        .output()
        .expect("run cargo");
    assert!(
        output.status.success(),
        "building the plugin in {} failed:\n{}",
        crate_dir.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    let path = target.join("debug").join(library_file_name(lib_name));
    assert!(
        path.is_file(),
        "the build did not produce {}",
        path.display()
    );
    path
}

/// A fixture plugin crate under `tests/fixtures/`.
pub fn fixture_crate(name: &str) -> PathBuf {
    workspace_root().join("tests/fixtures").join(name)
}

/// Builds the fixture plugin crate `name` (as [`build_plugin`]), whose library is named after
/// it with underscores; the library's path.
pub fn build_fixture_plugin(name: &str) -> PathBuf {
    build_plugin(&fixture_crate(name), &name.replace('-', "_"))
}

/// Runs the `agent` executable `bin` (a test's `env!("CARGO_BIN_EXE_agent")`) with `args`,
/// with no plugin search path from the environment.
pub fn run_agent(bin: &str, args: &[&str]) -> std::process::Output {
    std::process::Command::new(bin)
        .args(args)
        .env_remove("GRASP_HAND_PATH")
        .output()
        .expect("run agent")
}

/// The built-in shelf scene (`scenes/shelf.toml`) with its time limit cut to `time_limit` s
/// and `(from, to)` replacements made in its text, written into `dir` as `name`; the scene
/// file's path. Panics if a replacement finds nothing to replace.
pub fn shelf_scene(dir: &Path, name: &str, time_limit: f64, edits: &[(&str, &str)]) -> PathBuf {
    let limit = format!("time_limit = {time_limit:.1}");
    let mut shelf = std::fs::read_to_string(workspace_root().join("scenes/shelf.toml"))
        .expect("the built-in shelf scene");
    for (from, to) in [("time_limit = 300.0", limit.as_str())].iter().chain(edits) {
        assert!(shelf.contains(from), "the shelf scene has no '{from}'");
        shelf = shelf.replace(from, to);
    }
    let scene = dir.join(name);
    std::fs::write(&scene, shelf).expect("write the scene");
    scene
}

/// [`shelf_scene`] with its objects drawn from the YCB set of the test data, written into `dir`
/// as `shelf-ycb.toml`.
pub fn ycb_shelf_scene(
    data: &TestData,
    dir: &Path,
    time_limit: f64,
    edits: &[(&str, &str)],
) -> PathBuf {
    let ycb = data.file("objects/ycb-elpis");
    let set = format!("set = {:?}", ycb.to_str().expect("a UTF-8 path"));
    let all: Vec<(&str, &str)> = [("set = \"builtin\"", set.as_str())]
        .into_iter()
        .chain(edits.iter().copied())
        .collect();
    shelf_scene(dir, "shelf-ycb.toml", time_limit, &all)
}

/// The edits to [`ycb_shelf_scene`] that put one named YCB object alone on the shelf, at random
/// in `region` (the x and y ranges of the scene's `region_min` and `region_max`).
pub fn lone_object_edits(object: &str, region: [&str; 2]) -> [(&'static str, String); 3] {
    [
        ("count = 3", format!("count = 1\nnames = [{object:?}]")),
        (
            "region_min = [-0.2, 0.4]",
            format!("region_min = [{}]", region[0]),
        ),
        (
            "region_max = [0.2, 0.8]",
            format!("region_max = [{}]", region[1]),
        ),
    ]
}

/// Builds a SoftHand grasp database of one built-in `object` at `path` with `bin` (as in
/// [`run_agent`]): MVBB candidates, `per_box` of them on each box, 2 jobs. Panics if the build
/// fails.
pub fn build_softhand_database(bin: &str, path: &Path, object: &str, per_box: usize) {
    let params = format!(r#"{{"per_box":{per_box}}}"#);
    let built = run_agent(
        bin,
        &[
            "db",
            "build",
            "--db",
            path.to_str().expect("UTF-8 path"),
            "--hand",
            "softhand",
            "--planner",
            "mvbb",
            "--planner-params",
            &params,
            "--objects",
            object,
            "--jobs",
            "2",
            "--progress",
            "quiet",
        ],
    );
    assert!(
        built.status.success(),
        "{}",
        String::from_utf8_lossy(&built.stderr)
    );
}

/// The JSON report `o` printed on stdout; panics with both streams if stdout is not JSON.
pub fn stdout_json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {} / {}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    })
}

/// `agent trial --hand softhand --object box` with `extra` flags, run with `bin` (as in
/// [`run_agent`]).
pub fn softhand_box_trial(bin: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["trial", "--hand", "softhand", "--object", "box"];
    args.extend_from_slice(extra);
    run_agent(bin, &args)
}

/// The arguments of `agent compete --scene SCENE --hand softhand --seed SEED`, for a test to
/// add its own flags to.
pub fn softhand_compete_args<'a>(scene: &'a Path, seed: &'a str) -> Vec<&'a str> {
    vec![
        "compete",
        "--scene",
        scene.to_str().expect("UTF-8 path"),
        "--hand",
        "softhand",
        "--seed",
        seed,
    ]
}

/// Asserts a clean failure of a user mistake: exit code 1, no panic, and an `error:` line that
/// mentions every string of `must_contain`. Returns the line.
pub fn assert_clean_error(o: &std::process::Output, must_contain: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "expected exit code 1; stderr: {err}"
    );
    assert!(
        // A leaked Rust panic prints "panicked at"; a plugin's caught panic is reported as
        // "the hand plugin panicked (...)", which is the clean error.
        !err.contains("panicked at") && !err.contains("RUST_BACKTRACE"),
        "a panic leaked: {err}"
    );
    let line = err
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("no error line in: {err}"))
        .to_string();
    for s in must_contain {
        assert!(
            line.contains(s),
            "error line {line:?} does not mention {s:?}"
        );
    }
    line
}

/// The median wall time of `runs` calls of `work` (after one call that warms caches and the
/// allocator), in milliseconds: the figure the benchmarks print.
pub fn median_ms(runs: usize, mut work: impl FnMut()) -> f64 {
    work();
    let mut times: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let start = std::time::Instant::now();
            work();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}
