//! Logs are byte-identical across runs of the same command, and `agent replay` re-runs a
//! trial or a competition run from its log alone and comes out the same, bit for bit.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn agent(args: &[&str]) -> Output {
    test_support::run_agent(env!("CARGO_BIN_EXE_agent"), args)
}

fn succeeded(o: &Output) -> &Output {
    assert!(
        o.status.success(),
        "agent failed: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The error line of a command that must fail with exit code 1 and one line.
fn one_error_line(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// The built-in shelf scene with its time limit cut to 20 s, written into `dir` as `name`.
fn short_shelf_scene(dir: &Path, name: &str) -> PathBuf {
    test_support::shelf_scene(dir, name, 20.0, &[])
}

fn trial_args(log: &Path) -> Vec<String> {
    [
        "trial", "--hand", "softhand", "--object", "box", "--seed", "7", "--log",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([log.display().to_string()])
    .collect()
}

fn strs(args: &[String]) -> Vec<&str> {
    args.iter().map(String::as_str).collect()
}

#[test]
fn the_same_trial_twice_writes_the_same_bytes_and_replays_identically() {
    let dir = test_support::scratch_dir("replay-trial");
    let log = dir.join("box.mcap");
    let args = trial_args(&log);
    succeeded(&agent(&strs(&args)));
    let first = std::fs::read(&log).unwrap();
    succeeded(&agent(&strs(&args)));
    assert!(first == std::fs::read(&log).unwrap(), "the logs differ");

    let out = dir.join("again.mcap");
    let replay = agent(&[
        "replay",
        log.to_str().unwrap(),
        "--log",
        out.to_str().unwrap(),
    ]);
    let text = stdout(succeeded(&replay));
    assert!(text.starts_with("replay identical"), "{text}");
    assert!(
        first == std::fs::read(&out).unwrap(),
        "the replay's log differs"
    );
}

#[test]
fn a_short_shelf_run_twice_writes_the_same_bytes_and_replays_identically() {
    let dir = test_support::scratch_dir("replay-shelf");
    let scene = short_shelf_scene(&dir, "shelf-20s.toml");
    let logs = dir.join("logs");
    let mut args = test_support::softhand_compete_args(&scene, "3");
    args.extend(["--log-dir", logs.to_str().unwrap()]);
    succeeded(&agent(&args));
    let log = logs.join("shelf-softhand-seed3.mcap");
    let first = std::fs::read(&log).unwrap();
    succeeded(&agent(&args));
    assert!(first == std::fs::read(&log).unwrap(), "the logs differ");

    let replay = agent(&["replay", log.to_str().unwrap()]);
    let text = stdout(succeeded(&replay));
    assert!(text.starts_with("replay identical"), "{text}");

    // A scene file edited since: the replay says what came out otherwise, exit code 4.
    let edited = std::fs::read_to_string(&scene).unwrap().replacen(
        "name = \"shelf\"",
        "name = \"edited-shelf\"",
        1,
    );
    std::fs::write(&scene, edited).unwrap();
    let replay = agent(&["replay", log.to_str().unwrap()]);
    assert_eq!(replay.status.code(), Some(4));
    let text = stdout(&replay);
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(
        text.contains("the result's scene was \"shelf\", now \"edited-shelf\""),
        "{text}"
    );

    // The scene file gone: one line naming it.
    std::fs::remove_file(&scene).unwrap();
    let err = one_error_line(&agent(&["replay", log.to_str().unwrap()]));
    assert!(
        err.contains(scene.to_str().unwrap()) && err.contains("no longer exists"),
        "{err}"
    );
}

/// The second of several runs replays alone, from the directory it ran in, with relative
/// paths in its command line.
#[test]
fn one_run_of_several_replays_from_its_own_directory() {
    let dir = test_support::scratch_dir("replay-runs");
    short_shelf_scene(&dir, "short.toml");
    let run = Command::new(env!("CARGO_BIN_EXE_agent"))
        .args([
            "compete",
            "--scene",
            "short.toml",
            "--hand",
            "softhand",
            "--runs",
            "2",
            "--seed",
            "5",
            "--log-dir",
            "logs",
        ])
        .current_dir(&dir)
        .env_remove("GRASP_HAND_PATH")
        .output()
        .unwrap();
    succeeded(&run);
    let log = dir.join("logs/shelf-softhand-seed6.mcap");
    let replay = agent(&["replay", log.to_str().unwrap()]);
    let text = stdout(succeeded(&replay));
    assert!(text.starts_with("replay identical"), "{text}");
}

#[test]
fn a_trial_of_a_ycb_object_replays_identically() {
    let Some(data) = test_support::test_data() else {
        return;
    };
    let dir = test_support::scratch_dir("replay-ycb");
    let log = dir.join("mug.mcap");
    // A relative object path: the replay runs where the trial ran.
    let run = Command::new(env!("CARGO_BIN_EXE_agent"))
        .args([
            "trial",
            "--hand",
            "softhand",
            "--object",
            "objects/ycb-elpis/ycb/mug.urdf",
            "--approach",
            "guarded",
            "--log",
        ])
        .arg(&log)
        .current_dir(data.root())
        .env_remove("GRASP_HAND_PATH")
        .output()
        .unwrap();
    // Exit 3 is a failed grasp, which replays as well as a success.
    assert!(matches!(run.status.code(), Some(0 | 3)), "{run:?}");
    let replay = agent(&["replay", log.to_str().unwrap()]);
    let text = stdout(succeeded(&replay));
    assert!(text.starts_with("replay identical"), "{text}");
}

/// An MCAP file holding only the given metadata records.
fn mcap_with_metadata(path: &Path, records: &[(&str, &[(&str, &str)])]) {
    let mut writer = mcap::Writer::new(std::fs::File::create(path).unwrap()).unwrap();
    for (name, entries) in records {
        writer
            .write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata: entries
                    .iter()
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect(),
            })
            .unwrap();
    }
    writer.finish().unwrap();
}

#[test]
fn logs_that_cannot_be_replayed_get_one_line_saying_why() {
    let dir = test_support::scratch_dir("replay-bad");
    let text = dir.join("notes.mcap");
    std::fs::write(&text, "not a log\n").unwrap();
    let err = one_error_line(&agent(&["replay", text.to_str().unwrap()]));
    assert!(
        err.contains("notes.mcap") && err.contains("not an MCAP file"),
        "{err}"
    );

    let missing = dir.join("nothing.mcap");
    let err = one_error_line(&agent(&["replay", missing.to_str().unwrap()]));
    assert!(err.contains("nothing.mcap"), "{err}");

    let bare = dir.join("bare.mcap");
    mcap_with_metadata(&bare, &[("trial", &[("seed", "1")])]);
    let err = one_error_line(&agent(&["replay", bare.to_str().unwrap()]));
    assert!(err.contains("no \"run\" metadata record"), "{err}");

    let future = dir.join("future.mcap");
    mcap_with_metadata(
        &future,
        &[("run", &[("version", "99"), ("command", "trial")])],
    );
    let err = one_error_line(&agent(&["replay", future.to_str().unwrap()]));
    assert!(
        err.contains("version \"99\"") && err.contains("reads version 1"),
        "{err}"
    );

    // A real log cut short, as by a killed run.
    let log = dir.join("box.mcap");
    succeeded(&agent(&strs(&trial_args(&log))));
    let bytes = std::fs::read(&log).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let err = one_error_line(&agent(&["replay", cut.to_str().unwrap()]));
    assert!(
        err.contains("cut.mcap") && err.contains("truncated"),
        "{err}"
    );

    // Settings this agent does not know (a newer agent's) are refused, naming the field.
    let newer = dir.join("newer.mcap");
    let argv = r#"["agent"]"#;
    let cwd = dir.to_str().unwrap();
    mcap_with_metadata(
        &newer,
        &[(
            "run",
            &[
                ("version", "1"),
                ("command", "trial"),
                ("argv", argv),
                ("cwd", cwd),
                ("settings", r#"{"warp_drive": true}"#),
            ],
        )],
    );
    let err = one_error_line(&agent(&["replay", newer.to_str().unwrap()]));
    assert!(
        err.contains("settings") && err.contains("warp_drive"),
        "{err}"
    );
}
