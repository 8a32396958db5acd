//! `agent replay`: re-runs a trial or a competition run from its log's `run` record (through
//! the same code as `agent trial` and `agent compete`) and says whether it came out the same,
//! bit for bit: the result, and the whole log.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use competition::{CompetitionError, Result};
use serde_json::Value;
use trial_log::{LogContents, first_log_difference, metadata_names, read_log};

use crate::args::check_output_file;
use crate::commands::compete::{CompeteArgs, Session};
use crate::commands::trial::{self, TrialArgs};
use crate::run_record::{Origin, RUN_RECORD_VERSION};

/// The exit code of a replay that does not come out the same as its log.
pub const DIFFERS: u8 = 4;

#[derive(Args)]
pub struct ReplayArgs {
    /// A log written by `agent trial --log` or `agent compete --log-dir`.
    #[arg(value_name = "LOG.mcap")]
    log: PathBuf,
    /// Keep the replay's own log in this file (default: a temporary file, removed after the
    /// comparison).
    #[arg(long = "log", value_name = "FILE.mcap")]
    out: Option<PathBuf>,
}

/// What a log's `run` record asks to re-run.
enum Recorded {
    Trial(Box<TrialArgs>),
    /// One competition run: its settings make exactly one run, with this seed.
    Compete(Box<CompeteArgs>, u64),
}

pub fn replay(args: &ReplayArgs) -> Result<ExitCode> {
    let bytes = read(&args.log)?;
    let recorded = read_log(&args.log, &bytes).map_err(|e| log_error(&args.log, e))?;
    let (run, origin) = recorded_run(&args.log, &recorded.metadata)?;
    check_output_file("--log", args.out.as_deref())?;
    // The replay runs in the recorded directory, so its own log's path is made absolute first.
    let temporary;
    let out = match &args.out {
        Some(path) => std::path::absolute(path).map_err(|e| io_error(path, e))?,
        None => {
            temporary = tempfile::Builder::new()
                .prefix("agent-replay-")
                .suffix(".mcap")
                .tempfile()
                .map_err(|e| io_error(&std::env::temp_dir(), e))?;
            temporary.path().to_path_buf()
        }
    };
    if !origin.cwd.is_dir() {
        return Err(missing(&args.log, "the run's directory", &origin.cwd));
    }
    std::env::set_current_dir(&origin.cwd).map_err(|e| io_error(&origin.cwd, e))?;
    let paths = match &run {
        Recorded::Trial(settings) => settings.paths(),
        Recorded::Compete(settings, _) => settings.paths(),
    };
    if let Some((flag, path)) = paths.iter().find(|(_, p)| !p.exists()) {
        return Err(missing(&args.log, flag, path));
    }
    match &run {
        Recorded::Trial(settings) => {
            trial::run(&settings.logging_to(Some(out.clone())), &origin)?;
        }
        Recorded::Compete(settings, seed) => {
            Session::prepare(settings)?.run(*seed, Some(out.clone()), &origin)?;
        }
    }
    let replayed_bytes = read(&out)?;
    let replayed = read_log(&out, &replayed_bytes).map_err(|e| log_error(&out, e))?;
    let kept = args
        .out
        .as_ref()
        .map(|p| format!(" (replay's log {})", p.display()))
        .unwrap_or_default();
    if let Some(difference) = result_difference(&recorded, &replayed) {
        out!("replay differs: {difference}{kept}");
        return Ok(ExitCode::from(DIFFERS));
    }
    if let Some(place) = first_log_difference(&bytes, &replayed_bytes) {
        out!("replay differs: the same result, but the logs differ first at {place}{kept}");
        return Ok(ExitCode::from(DIFFERS));
    }
    out!(
        "replay identical: the same result and the same log, {} bytes{kept}",
        bytes.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// What the `run` record of the log at `path` asks to re-run, and where it came from.
fn recorded_run(
    path: &Path,
    metadata: &BTreeMap<String, BTreeMap<String, String>>,
) -> Result<(Recorded, Origin)> {
    let bad = |reason: String| CompetitionError::Log {
        path: path.to_path_buf(),
        reason,
    };
    let record = metadata.get(metadata_names::RUN).ok_or_else(|| {
        bad(format!(
            "not a log of agent trial or agent compete: it has no {:?} metadata record",
            metadata_names::RUN
        ))
    })?;
    let field = |key: &str| {
        record
            .get(key)
            .ok_or_else(|| bad(format!("its run record has no {key:?}")))
    };
    let version = field("version")?;
    if version.parse() != Ok(RUN_RECORD_VERSION) {
        return Err(bad(format!(
            "its run record has version {version:?}, which this agent cannot read (it reads version {RUN_RECORD_VERSION})"
        )));
    }
    let argv: Vec<String> = serde_json::from_str(field("argv")?)
        .map_err(|e| bad(format!("its run record's argv: {e}")))?;
    let origin = Origin {
        argv,
        cwd: PathBuf::from(field("cwd")?),
    };
    let settings = field("settings")?;
    let invalid = |e: serde_json::Error| bad(format!("its run record's settings: {e}"));
    let run = match field("command")?.as_str() {
        "trial" => Recorded::Trial(Box::new(serde_json::from_str(settings).map_err(invalid)?)),
        "compete" => {
            let settings: CompeteArgs = serde_json::from_str(settings).map_err(invalid)?;
            let seed = settings.single_run_seed().ok_or_else(|| {
                bad("its run record's settings are not those of one run".to_string())
            })?;
            Recorded::Compete(Box::new(settings), seed)
        }
        other => {
            return Err(bad(format!(
                "its run record is of command {other:?}; replay re-runs trial and compete"
            )));
        }
    };
    Ok((run, origin))
}

/// How the replay's result differs from the log's, if it does: the first differing field.
fn result_difference(recorded: &LogContents, replayed: &LogContents) -> Option<String> {
    let (before, after) = (recorded.result.as_deref(), replayed.result.as_deref());
    if before == after {
        return None;
    }
    let parse = |bytes: Option<&[u8]>| bytes.and_then(|b| serde_json::from_slice::<Value>(b).ok());
    match (parse(before), parse(after)) {
        (Some(a), Some(b)) => Some(match first_field_difference(&a, &b, "") {
            Some((field, a, b)) => format!("the result's {field} was {a}, now {b}"),
            // Equal as JSON values but not as text: numbers that read back the same.
            None => "the result's text differs (its values read back equal)".into(),
        }),
        (None, _) => Some("the log has no readable /result to compare with".into()),
        (_, None) => Some("the replay wrote no readable /result".into()),
    }
}

/// The first field (`objects[1].score`) at which JSON values `a` and `b` differ, with the two
/// values there.
fn first_field_difference(a: &Value, b: &Value, at: &str) -> Option<(String, String, String)> {
    let join = |key: &str| {
        if at.is_empty() {
            key.to_string()
        } else {
            format!("{at}.{key}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| {
                let (l, r) = (
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                );
                first_field_difference(l, r, &join(k))
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (l, r))| first_field_difference(l, r, &format!("{at}[{i}]"))),
        _ if a == b => None,
        _ => Some((
            if at.is_empty() {
                "value".into()
            } else {
                at.to_string()
            },
            short(a),
            short(b),
        )),
    }
}

/// A JSON value in at most 80 characters.
fn short(value: &Value) -> String {
    let text = value.to_string();
    match text.char_indices().nth(80) {
        Some((end, _)) => format!("{}…", &text[..end]),
        None => text,
    }
}

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| io_error(path, e))
}

fn io_error(path: &Path, source: std::io::Error) -> CompetitionError {
    CompetitionError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn log_error(path: &Path, e: trial_log::LogError) -> CompetitionError {
    match e {
        // Already names the file.
        trial_log::LogError::Read { reason, .. } => CompetitionError::Log {
            path: path.to_path_buf(),
            reason: format!("cannot be read: {reason}"),
        },
        other => CompetitionError::Log {
            path: path.to_path_buf(),
            reason: other.to_string(),
        },
    }
}

/// A path the log records that is gone.
fn missing(log: &Path, what: &str, path: &Path) -> CompetitionError {
    CompetitionError::Log {
        path: log.to_path_buf(),
        reason: format!("{what} {} that it records no longer exists", path.display()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_first_differing_field_is_named_with_its_path_and_values() {
        let a =
            json!({"score": 1.0, "objects": [{"name": "a", "z": 0.1}, {"name": "b", "z": 0.2}]});
        let b =
            json!({"score": 1.0, "objects": [{"name": "a", "z": 0.1}, {"name": "b", "z": 0.25}]});
        assert_eq!(
            first_field_difference(&a, &b, ""),
            Some(("objects[1].z".into(), "0.2".into(), "0.25".into()))
        );
        assert_eq!(first_field_difference(&a, &a, ""), None);
        // A field in one only, and arrays of other lengths, differ as wholes.
        let c = json!({"score": 1.0, "objects": [], "extra": true});
        assert_eq!(
            first_field_difference(&a, &c, ""),
            Some(("extra".into(), "null".into(), "true".into()))
        );
    }
}
