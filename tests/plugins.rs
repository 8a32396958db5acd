//! Hand plugins as shared libraries: discovery, `agent hands`, and libraries that do not fit.

use std::path::Path;
use std::process::Output;

use test_support::assert_clean_error;

fn agent(args: &[&str]) -> Output {
    test_support::run_agent(env!("CARGO_BIN_EXE_agent"), args)
}

/// `agent hands --json` with the plugin search path `hand_path`: the output and its listing.
fn hands_from(hand_path: &Path) -> (Output, serde_json::Value) {
    let o = agent(&[
        "hands",
        "--json",
        "--hand-path",
        hand_path.to_str().unwrap(),
    ]);
    let listing = serde_json::from_slice(&o.stdout).unwrap();
    (o, listing)
}

/// `agent trial` of `hand` on the built-in box, the hand searched at `hand_path`.
fn box_trial_from(hand: &str, hand_path: &Path) -> Output {
    let path = hand_path.to_str().unwrap();
    agent(&[
        "trial",
        "--hand",
        hand,
        "--hand-path",
        path,
        "--object",
        "box",
    ])
}

/// Asserts that `agent hands` lists the library at `library` as rejected for a reason that
/// mentions every string of `reason`, and that a trial of `hand` from it fails with an error
/// line that mentions every string of `error`.
fn assert_rejected_library(library: &Path, hand: &str, reason: &[&str], error: &[&str]) {
    let (o, v) = hands_from(library);
    assert!(o.status.success(), "{}", stderr(&o));
    let rejected = v["rejected"].to_string();
    assert!(reason.iter().all(|r| rejected.contains(r)), "{rejected}");
    assert_clean_error(&box_trial_from(hand, library), error);
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn hands_lists_the_softhand_plugin_from_its_shared_library() {
    let o = agent(&["hands", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let hands = v["hands"].as_array().unwrap();
    let softhand = hands
        .iter()
        .find(|h| h["name"] == "softhand")
        .expect("softhand listed");
    let library = softhand["library"].as_str().unwrap();
    assert!(
        library.ends_with(&format!(
            "{}softhand{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        )),
        "{library}"
    );
    let joints = &softhand["joints"];
    assert_eq!(joints["underactuated"].as_array().unwrap().len(), 19);
    assert_eq!(joints["matched"].as_array().unwrap().len(), 14);
    assert_eq!(joints["synergy"].as_array().unwrap().len(), 1);
    assert_eq!(softhand["actuators"].as_array().unwrap().len(), 1);
    assert_eq!(softhand["commands"][0]["name"], "synergy");
    // The human-readable listing too.
    let o = agent(&["hands"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("softhand") && text.contains("19 underactuated, 14 matched, 1 synergy"),
        "{text}"
    );
}

#[test]
fn a_file_that_is_not_a_shared_library_is_rejected_with_the_reason() {
    let dir = test_support::scratch_dir("not-a-library");
    let fake = dir.join("libnothand.so");
    std::fs::write(&fake, "this is not an ELF file").unwrap();
    let (o, v) = hands_from(&fake);
    assert!(o.status.success());
    let rejected = v["rejected"].as_array().unwrap();
    assert!(
        rejected
            .iter()
            .any(|r| r.as_str().unwrap().contains("libnothand.so")
                && r.as_str().unwrap().contains("cannot load")),
        "{rejected:?}"
    );
    assert_clean_error(
        &box_trial_from("nothand", &fake),
        &["libnothand.so", "cannot load"],
    );
}

#[test]
fn a_shared_library_without_a_plugin_abi_is_refused() {
    let library = test_support::build_fixture_plugin("not-a-plugin");
    assert_rejected_library(
        &library,
        "not_a_plugin",
        &["not a plugin", "grasp_hand_abi_version"],
        &["not_a_plugin", "not a plugin"],
    );
}

#[test]
fn a_library_in_a_plugin_directory_that_is_no_plugin_is_listed_with_its_reason() {
    let library = test_support::build_fixture_plugin("not-a-plugin");
    let dir = test_support::scratch_dir("not-a-plugin-dir");
    std::fs::copy(&library, dir.join("libnot_a_plugin.so")).unwrap();
    let (o, v) = hands_from(&dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let listed = v["not_plugins"].as_array().unwrap();
    assert!(
        listed.iter().any(|r| {
            let r = r.as_str().unwrap();
            r.contains("libnot_a_plugin.so")
                && r.contains("not a plugin")
                && r.contains("export_hand!")
        }),
        "{listed:?}"
    );
    let log = stderr(&o);
    let warning: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("libnot_a_plugin.so"))
        .collect();
    assert!(
        warning.len() == 1 && warning[0].starts_with("warning: ") && warning[0].contains("skipped"),
        "{warning:?}"
    );
}

#[test]
fn a_plugin_built_for_another_abi_version_is_refused_before_anything_is_called() {
    let library = test_support::build_fixture_plugin("abi-v2-hand");
    assert_rejected_library(
        &library,
        "abi_v2_hand",
        &["built for hand ABI version 2", "version 1"],
        &["abi_v2_hand", "ABI version 2"],
    );
}

#[test]
fn an_unknown_hand_names_the_hands_that_exist() {
    let o = agent(&["trial", "--hand", "nosuchhand", "--object", "box"]);
    assert_clean_error(&o, &["nosuchhand", "softhand"]);
}

#[test]
fn plugin_faults_end_the_trial_with_an_error_not_a_crash() {
    let library = test_support::build_fixture_plugin("faulty-hand");
    let path = library.to_str().unwrap();
    let run = |fault: &str| {
        let params = format!("{{\"fault\":\"{fault}\"}}");
        agent(&[
            "trial",
            "--hand",
            "faulty",
            "--hand-path",
            path,
            "--hand-params",
            &params,
            "--object",
            "none",
        ])
    };
    // A healthy instance runs.
    let o = run("none");
    assert!(
        matches!(o.status.code(), Some(0) | Some(3)),
        "{}",
        stderr(&o)
    );
    assert_clean_error(
        &run("panic"),
        &["panicked", "deliberate panic in substep", "lib.rs"],
    );
    assert_clean_error(
        &run("panic_in_create"),
        &["panicked", "deliberate panic in create"],
    );
    assert_clean_error(&run("nan"), &["non-finite torque", "proximal_joint"]);
    assert_clean_error(&run("infinite"), &["non-finite tendon force"]);
    assert_clean_error(&run("wrong_length"), &["q has"]);
    assert_clean_error(&run("error"), &["deliberate error"]);
}
