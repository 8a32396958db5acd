//! Comparisons: competition runs for every hand × grasp source × scene, summarised as one
//! table (Markdown, CSV, JSON) and one plot (SVG).
//!
//! Every cell plays the same scene instances: run k of every cell uses seed S + k. A cell's
//! success rate is over object attempts: the objects (balls, shelf objects, the single object)
//! of all its runs that ended scored (placed in the destination, or lifted), with a 95 % Wilson
//! score interval. Everything that can be checked before the first run (hands, planners, grasp
//! databases, scenes, the output directory) is checked first, so that a typo fails in a second
//! rather than after an hour of runs.

mod plot;
mod stats;
mod tables;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use grasp_sim::hand::model::{HandModel, RollingJoints};
use grasp_sim::world::SimConfig;
use plugin_host::{HandRequest, PlannerChoice};

use crate::compete::{RunParams, RunReport, RunSetup, run_competition};
use crate::error::{CompetitionError, Result};
use crate::grasps::{grasp_source, open_db_for};
use crate::scene::SceneFile;

pub use plot::render_svg;
pub use stats::{CellSummary, Comparison, RunError, RunRecord, Z95, sample_sd, wilson_interval};
pub use tables::{CSV_HEADER, render_csv, render_markdown};

/// What a `--planners` entry means: the fallback source and whether the database comes first.
fn split_planner(entry: &str) -> (&str, bool) {
    match entry {
        "db" => ("top", true),
        _ => match entry.strip_prefix("db:") {
            Some(fallback) => (fallback, true),
            None => (entry, false),
        },
    }
}

fn no_duplicates(option: &str, values: &[String]) -> Result<()> {
    for (i, v) in values.iter().enumerate() {
        if v.trim().is_empty() {
            return Err(CompetitionError::invalid(option, "empty entry"));
        }
        if values[..i].contains(v) {
            return Err(CompetitionError::invalid(
                option,
                format!("'{v}' is listed twice"),
            ));
        }
    }
    Ok(())
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| CompetitionError::Io {
        path: dir.to_path_buf(),
        source: e,
    })
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| CompetitionError::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

/// A file-name-safe version of a label.
fn file_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The runs of one cell: their records and the runs that ended with an error.
type CellRuns = (Vec<RunRecord>, Vec<RunError>);

/// Collision shapes of a hand in its grasp frame.
type HandShapes = Vec<(nalgebra::Isometry3<f64>, grasp_geometry::CollisionShape)>;

struct HandEntry {
    label: String,
    request: HandRequest,
    databases: Vec<PathBuf>,
}

struct SceneEntry {
    label: String,
    file: SceneFile,
    source: String,
}

/// What to compare, and how (the CLI's `agent compare` options).
#[derive(Clone, Debug)]
pub struct CompareRequest {
    /// Hand plugin names.
    pub hands: Vec<String>,
    /// Grasp sources: `top`, a planner plugin, `db` or `db:PLANNER`.
    pub planners: Vec<String>,
    /// Scenes: built-in names or scene files.
    pub scenes: Vec<String>,
    /// Runs per cell; run k of every cell uses seed `seed + k`.
    pub runs: usize,
    pub seed: u64,
    /// Output directory (created): compare.md, compare.csv, compare.json, compare.svg.
    pub out: PathBuf,
    /// Replaces the scenes' object set.
    pub objects: Option<String>,
    pub push_leftovers: bool,
    /// Grasp databases as `HAND=FILE`.
    pub db: Vec<String>,
    pub log_dir: Option<PathBuf>,
    /// Extra plugin directories.
    pub plugin_dirs: Vec<PathBuf>,
    pub sim: SimConfig,
    pub rolling: RollingJoints,
}

/// A finished comparison and the files it wrote.
pub struct CompareOutput {
    pub comparison: Comparison,
    /// The Markdown table (also in `compare.md`).
    pub markdown: String,
    pub files: Vec<PathBuf>,
}

/// Plays every cell's runs and writes the table and the plot into `request.out`.
pub fn run(request: &CompareRequest) -> Result<CompareOutput> {
    let args = request;
    // Everything is checked before the first run.
    if args.runs == 0 {
        return Err(CompetitionError::invalid("--runs", "must be at least 1"));
    }
    no_duplicates("--hands", &args.hands)?;
    no_duplicates("--planners", &args.planners)?;
    no_duplicates("--scenes", &args.scenes)?;
    let sim = args.sim.clone();
    sim.validate()
        .map_err(|e| CompetitionError::invalid("simulation settings", e.to_string()))?;

    let mut dbs: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for entry in &args.db {
        let (hand, file) = entry.split_once('=').ok_or_else(|| {
            CompetitionError::invalid("--db", format!("'{entry}': expected HAND=FILE"))
        })?;
        if !args.hands.iter().any(|h| h == hand) {
            return Err(CompetitionError::invalid(
                "--db",
                format!("'{hand}' is not one of --hands ({})", args.hands.join(", ")),
            ));
        }
        dbs.entry(hand.to_string())
            .or_default()
            .push(PathBuf::from(file));
    }
    let uses_db = args.planners.iter().any(|p| split_planner(p).1);
    if !uses_db && !dbs.is_empty() {
        eprintln!("warning: --db is only used by the `db` and `db:PLANNER` grasp sources");
    }

    let mut hands = Vec::new();
    for name in &args.hands {
        let request = HandRequest {
            plugin_dirs: args.plugin_dirs.clone(),
            ..HandRequest::named(name)
        };
        let emulator = request.create()?;
        let model = HandModel::from_description_with(
            hand_api::HandEmulator::description(emulator.as_ref()),
            args.rolling,
        )?;
        let databases = dbs.get(name).cloned().unwrap_or_default();
        for path in &databases {
            open_db_for(path, &model.description.name)?;
        }
        if databases.is_empty() && uses_db {
            return Err(CompetitionError::invalid(
                "--db",
                format!("the `db` grasp source needs --db {name}=FILE"),
            ));
        }
        hands.push(HandEntry {
            label: name.clone(),
            request,
            databases,
        });
    }

    for entry in &args.planners {
        let (planner, _) = split_planner(entry);
        if planner != "top" {
            PlannerChoice {
                name: planner.to_string(),
                plugin_dirs: args.plugin_dirs.clone(),
                config: serde_json::Map::new(),
            }
            .create()?;
        }
    }

    let mut scenes: Vec<SceneEntry> = Vec::new();
    for name in &args.scenes {
        let (mut file, source) = SceneFile::load(name).map_err(|e| match e {
            CompetitionError::Invalid { what, reason } if what == "--scene" => {
                CompetitionError::invalid("--scenes", reason)
            }
            e => e,
        })?;
        if let (Some(set), Some(objects)) = (&args.objects, file.objects.as_mut()) {
            objects.set = set.clone();
            objects.names = None;
        }
        // Placing the objects checks the object set too.
        file.instantiate(&source, args.seed)?;
        let label = if scenes.iter().any(|s| s.label == file.name) {
            name.clone()
        } else {
            file.name.clone()
        };
        scenes.push(SceneEntry {
            label,
            file,
            source,
        });
    }

    if args.push_leftovers && scenes.iter().all(|s| s.file.shelf.is_none()) {
        eprintln!("{}", crate::compete::PUSH_WITHOUT_SHELF);
    }
    create_dir(&args.out)?;
    if let Some(dir) = &args.log_dir {
        create_dir(dir)?;
    }

    // The runs: every scene instance once, played by every hand and grasp source.
    let total = scenes.len() * args.runs * hands.len() * args.planners.len();
    let mut done = 0;
    // Each hand's closed shape for pushing, taken by its first run that pushes.
    let mut closed_hands: Vec<Option<HandShapes>> = vec![None; hands.len()];
    // Per (scene, hand, grasp source) index: the reports and the errors.
    let mut records: BTreeMap<(usize, usize, usize), CellRuns> = BTreeMap::new();
    for (si, scene) in scenes.iter().enumerate() {
        for k in 0..args.runs {
            let seed = args.seed + k as u64;
            let instance = scene.file.instantiate(&scene.source, seed)?;
            for (hi, hand) in hands.iter().enumerate() {
                for (pi, entry) in args.planners.iter().enumerate() {
                    done += 1;
                    let log = args.log_dir.as_ref().map(|d| {
                        d.join(format!(
                            "{}-{}-{}-seed{seed}.mcap",
                            file_part(&scene.label),
                            file_part(&hand.label),
                            file_part(entry)
                        ))
                    });
                    let result = play_one(
                        hand,
                        &mut closed_hands[hi],
                        entry,
                        &args.plugin_dirs,
                        instance.clone(),
                        RunParams {
                            seed,
                            push_leftovers: args.push_leftovers,
                            ..RunParams::default()
                        },
                        &sim,
                        args.rolling,
                        log,
                    );
                    let slot = records.entry((si, hi, pi)).or_default();
                    let prefix = format!(
                        "[{done}/{total}] {} × {entry} × {} seed {seed}:",
                        hand.label, scene.label
                    );
                    match result {
                        Ok(report) => {
                            let r = RunRecord::of(&report);
                            eprintln!(
                                "{prefix} score {:+.1}, {}/{} objects ({:.1} s simulated in {:.1} s){}",
                                r.score,
                                r.scored,
                                r.objects,
                                r.sim_time_s,
                                r.wall_time_s,
                                r.failure
                                    .as_deref()
                                    .map(|f| format!(" [{f}]"))
                                    .unwrap_or_default()
                            );
                            slot.0.push(r);
                        }
                        Err(e) => {
                            eprintln!("{prefix} error: {e}");
                            slot.1.push(RunError {
                                seed,
                                error: e.to_string(),
                            });
                        }
                    }
                }
            }
        }
    }

    let mut cells = Vec::new();
    for (si, scene) in scenes.iter().enumerate() {
        for (hi, hand) in hands.iter().enumerate() {
            for (pi, planner) in args.planners.iter().enumerate() {
                let (per_run, errors) = records.remove(&(si, hi, pi)).unwrap_or_default();
                cells.push(CellSummary::new(
                    &hand.label,
                    planner,
                    &scene.label,
                    scene.file.task,
                    per_run,
                    errors,
                ));
            }
        }
    }
    let failed: usize = cells.iter().map(|c: &CellSummary| c.errors).sum();
    if failed > 0 {
        eprintln!(
            "warning: {failed} run{} ended with an error and {} left out of the table (see run_errors in compare.json)",
            if failed == 1 { "" } else { "s" },
            if failed == 1 { "is" } else { "are" }
        );
    }
    let comparison = Comparison {
        hands: hands.iter().map(|h| h.label.clone()).collect(),
        planners: args.planners.clone(),
        scenes: scenes.iter().map(|s| s.label.clone()).collect(),
        runs: args.runs,
        seed: args.seed,
        z: Z95,
        agent_version: env!("CARGO_PKG_VERSION").to_string(),
        command_line: std::env::args().collect::<Vec<_>>().join(" "),
        cells,
    };
    let md = render_markdown(&comparison);
    let json = serde_json::to_string_pretty(&comparison).expect("serialisable");
    let files = [
        ("compare.md", md.clone()),
        ("compare.csv", render_csv(&comparison)),
        ("compare.json", json),
        ("compare.svg", render_svg(&comparison)),
    ];
    for (name, text) in &files {
        write_file(&args.out.join(name), text)?;
    }
    Ok(CompareOutput {
        comparison,
        markdown: md,
        files: files.iter().map(|(n, _)| args.out.join(n)).collect(),
    })
}

#[allow(clippy::too_many_arguments)]
fn play_one(
    hand: &HandEntry,
    closed_hand: &mut Option<HandShapes>,
    entry: &str,
    plugin_dirs: &[PathBuf],
    instance: crate::scene::SceneInstance,
    params: RunParams,
    sim: &SimConfig,
    rolling: RollingJoints,
    log: Option<PathBuf>,
) -> Result<RunReport> {
    let emulator = hand.request.create()?;
    let model = HandModel::from_description_with(
        hand_api::HandEmulator::description(emulator.as_ref()),
        rolling,
    )?;
    let (planner, with_db) = split_planner(entry);
    let databases = if with_db {
        hand.databases.as_slice()
    } else {
        &[]
    };
    let way_in = instance.file.way_in();
    let mut grasps = grasp_source(planner, plugin_dirs, &model, way_in, params.seed, databases)?;
    let closed_hand = if params.push_leftovers && instance.file.shelf.is_some() {
        if closed_hand.is_none() {
            let emulator = hand.request.create()?;
            *closed_hand = Some(crate::hand_shapes::closed_hand_shapes(
                emulator, rolling, sim,
            )?);
        }
        closed_hand.clone()
    } else {
        None
    };
    run_competition(RunSetup {
        scene: instance,
        hand: emulator,
        grasps: grasps.as_mut(),
        params,
        sim: sim.clone(),
        rolling,
        log,
        closed_hand,
        closing_sweep: None,
        metadata: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planner_entries() {
        assert_eq!(split_planner("top"), ("top", false));
        assert_eq!(split_planner("mvbb"), ("mvbb", false));
        assert_eq!(split_planner("db"), ("top", true));
        assert_eq!(split_planner("db:mvbb"), ("mvbb", true));
    }
}
