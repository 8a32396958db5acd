//! `agent bench`: real-time factors of the hand simulations, one thread; with `--db`, the
//! throughput of a grasp database build on `--jobs` threads; with `--grasps`, the grasp
//! benchmark (success rates and failure kinds per hand and object class).
//!
//! Each scenario runs `--repeat` times and the median is reported, because the machines are
//! shared and noisy. The real-time factor (RTF) is simulated seconds per wall second, for the
//! whole trial (model building included); for a database build, the simulated seconds of all
//! its trials over the build's wall time (planning and commits included).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use serde::Serialize;

use competition::database::{BuildInputs, build};
use competition::grasp_bench::cases::{DEFAULT_HANDS, MassChoice};
use competition::grasp_bench::run::RunSettings;
use competition::grasp_bench::{
    APPROACHES, BenchInputs, bench_objects, object_entries, run_benchmark, tables,
};
use competition::objects::ObjectRequest;
use competition::trial::{TrialParams, TrialSetup, run_trial};
use competition::{CompetitionError, Result};
use grasp_sim::{RollingJoints, SimConfig};
use plugin_host::{HandRequest, PlannerChoice};

use crate::args::{PluginArgs, SimArgs};

#[derive(Args, Clone)]
pub struct BenchArgs {
    /// Hand plugins to measure, repeatable or comma-separated (default: softhand; with
    /// `--grasps`, the shipped hands softhand, reflex and robotiq).
    #[arg(
        long = "hand",
        alias = "hands",
        value_delimiter = ',',
        value_name = "NAME"
    )]
    pub hands: Vec<String>,
    /// A URDF-only hand (run through the generic adaptive-synergy emulator, as `agent trial
    /// --hand-urdf` without `--hand`); repeatable.
    #[arg(long = "hand-urdf", value_name = "PATH")]
    pub hand_urdf: Vec<PathBuf>,
    /// Adaptive-synergy sidecar of each `--hand-urdf`, in the same order (default:
    /// `<urdf stem>.synergy.toml` next to the URDF); repeatable.
    #[arg(long = "hand-sidecar", value_name = "PATH")]
    pub hand_sidecar: Vec<PathBuf>,
    /// Directory that `package://NAME/...` mesh paths resolve against; repeatable.
    #[arg(long = "package-path", value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
    /// Runs per scenario (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Instead of the trial scenarios: build a fresh grasp database (`agent db build`, in a
    /// temporary directory) of 200 MVBB candidates of the built-in box (one box, 200
    /// variations) and report wall time, trials per second and the real-time factor.
    #[arg(long, conflicts_with = "grasps")]
    pub db: bool,
    /// Instead of the real-time factors: the grasp benchmark, a fixed, versioned set of trials
    /// (the built-in objects and those of `--objects` × the hands × their own mass and 0.5 kg)
    /// summed up per hand and object class (docs/grasp-benchmark.md).
    #[arg(long)]
    pub grasps: bool,
    /// A dataset directory whose objects (`*.urdf`, or `<name>/meshes/poisson.stl`) join the
    /// built-ins of `--grasps`; repeatable.
    #[arg(long = "objects", value_name = "DIR", requires = "grasps")]
    pub objects: Vec<PathBuf>,
    /// Only this object of the `--grasps` set (by name); repeatable. The figures of a subset
    /// are not the benchmark's: the report says so.
    #[arg(long = "only", value_name = "OBJECT", requires = "grasps")]
    pub only: Vec<String>,
    /// Only this mass of the `--grasps` set: `own` or `competition` (0.5 kg); repeatable.
    #[arg(long = "mass", value_name = "MASS", value_parser = ["own", "competition"], requires = "grasps")]
    pub masses: Vec<String>,
    /// Only this grasp procedure of the `--grasps` set: `fixed` or `guarded` (as `agent trial
    /// --approach`); repeatable.
    #[arg(long = "approach", value_name = "APPROACH", value_parser = ["fixed", "guarded"], requires = "grasps")]
    pub approaches: Vec<String>,
    /// List the objects of the `--grasps` set with their extents, fill ratio, class and
    /// whether they are hand-sized, and run nothing.
    #[arg(long = "list-objects", requires = "grasps")]
    pub list_objects: bool,
    /// Also write the `--grasps` summary as a Markdown table to this file.
    #[arg(long, value_name = "FILE", requires = "grasps")]
    pub markdown: Option<PathBuf>,
    /// Worker threads of the `--db` build (default 2) and of `--grasps` (default: the available
    /// cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub plugins: PluginArgs,
    // The physics of every mode. The real-time factors measure both rolling-joint settings of a
    // hand that has rolling joints, whatever `--rolling-joints` says.
    #[command(flatten)]
    pub sim: SimArgs,
}

impl BenchArgs {
    /// The hands to measure: the named plugins (or `default` when none are named and no URDF
    /// is given), then the URDF-only hands.
    fn hand_requests(&self, default: &[&str]) -> Result<Vec<HandRequest>> {
        if !self.hand_sidecar.is_empty() && self.hand_sidecar.len() != self.hand_urdf.len() {
            return Err(CompetitionError::invalid(
                "--hand-sidecar",
                format!(
                    "{} given for {} --hand-urdf: give one per URDF, in the same order, or none",
                    self.hand_sidecar.len(),
                    self.hand_urdf.len()
                ),
            ));
        }
        let names: Vec<String> = if self.hands.is_empty() && self.hand_urdf.is_empty() {
            default.iter().map(|n| n.to_string()).collect()
        } else {
            self.hands.clone()
        };
        let named = names.iter().map(|name| HandRequest {
            package_paths: self.package_path.clone(),
            plugin_dirs: self.plugins.plugin_path.clone(),
            ..HandRequest::named(name)
        });
        let urdf_only = self
            .hand_urdf
            .iter()
            .enumerate()
            .map(|(i, urdf)| HandRequest {
                urdf: Some(urdf.clone()),
                sidecar: self.hand_sidecar.get(i).cloned(),
                package_paths: self.package_path.clone(),
                plugin_dirs: self.plugins.plugin_path.clone(),
                ..HandRequest::default()
            });
        Ok(named.chain(urdf_only).collect())
    }
}

/// The object and candidates of `agent bench --db`.
pub const DB_OBJECT: &str = "box";
pub const DB_CANDIDATES: usize = 200;
/// Worker threads of `agent bench --db` unless `--jobs` says otherwise.
pub const DB_JOBS: usize = 2;

#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub hand: String,
    pub scenario: String,
    pub substep_s: f64,
    pub sim_time_s: f64,
    /// Median wall time of one run, s.
    pub wall_time_s: f64,
    /// Median real-time factor.
    pub rtf: f64,
    pub runs: Vec<f64>,
    /// Whether the trial succeeded in every run (grasp scenarios).
    pub success: bool,
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// Runs one scenario `repeat` times.
pub fn measure(
    hand: &HandRequest,
    object: &str,
    sim: &SimConfig,
    rolling: RollingJoints,
    repeat: usize,
) -> Result<BenchResult> {
    let object_model = ObjectRequest::parse(object, None)?.load(&[])?;
    let mut rtfs = Vec::new();
    let mut walls = Vec::new();
    let mut sim_time = 0.0;
    let mut success = true;
    let mut name = String::new();
    for _ in 0..repeat.max(1) {
        let report = run_trial(TrialSetup {
            hand: hand.create()?,
            object: object_model.clone(),
            grasp_pose: None,
            closing_sweep: None,
            params: TrialParams::default(),
            sim: sim.clone(),
            rolling,
            log: None,
            sketch: None,
            metadata: Vec::new(),
        })?;
        success &= report.success || object == "none";
        sim_time = report.sim_time_s;
        rtfs.push(report.rtf);
        walls.push(report.wall_time_s);
        name = report.hand;
    }
    let scenario = if object == "none" {
        "free closing in the air".to_string()
    } else {
        format!("grasp and lift of the built-in {object}")
    };
    Ok(BenchResult {
        hand: name,
        scenario,
        substep_s: sim.substep,
        sim_time_s: sim_time,
        wall_time_s: median(&mut walls.clone()),
        rtf: median(&mut rtfs.clone()),
        runs: rtfs,
        success,
    })
}

/// One grasp database build of `agent bench --db` (medians over `--repeat` builds).
#[derive(Clone, Debug, Serialize)]
pub struct DbBenchResult {
    pub hand: String,
    pub scenario: String,
    pub jobs: usize,
    /// Candidates asked of the planner.
    pub candidates: usize,
    /// Trials stored (the work list: the planner's ranked candidates).
    pub trials: usize,
    /// Of those, trials that were simulated (the others are stored without simulating).
    pub simulated: usize,
    pub successes: usize,
    /// Simulated time of all trials, s.
    pub sim_time_s: f64,
    /// Median wall time of the whole build (hand model, planning, trials, commits), s.
    pub wall_time_s: f64,
    pub trials_per_s: f64,
    pub simulated_per_s: f64,
    /// Simulated seconds of all trials per wall second (all jobs together).
    pub rtf: f64,
    /// Wall time of each build, s.
    pub runs: Vec<f64>,
}

fn remove_database(path: &Path) {
    for p in [
        path.to_path_buf(),
        PathBuf::from(format!("{}-journal", path.display())),
    ] {
        let _ = std::fs::remove_file(p);
    }
}

/// Builds a fresh database of [`DB_CANDIDATES`] candidates of [`DB_OBJECT`] `repeat` times.
pub fn measure_db(
    hand: &HandRequest,
    sim: &SimConfig,
    rolling: RollingJoints,
    jobs: usize,
    repeat: usize,
) -> Result<DbBenchResult> {
    let inputs = BuildInputs {
        hand: hand.clone(),
        planner: PlannerChoice {
            plugin_dirs: hand.plugin_dirs.clone(),
            ..PlannerChoice::named("mvbb")
        },
        planner_params: serde_json::json!({ "boxes": 1, "per_box": DB_CANDIDATES })
            .as_object()
            .expect("object")
            .clone(),
        objects: vec![DB_OBJECT.to_string()],
        mass: None,
        max_triangles: None,
        seed: 0,
        trial: TrialParams::default(),
        robustness: 0,
        sim: sim.clone(),
        rolling,
    };
    let dir = std::env::temp_dir();
    let mut walls = Vec::new();
    let mut last = None;
    for k in 0..repeat.max(1) {
        let path = dir.join(format!("agent-bench-db-{}-{k}.sqlite", std::process::id()));
        remove_database(&path);
        let started = Instant::now();
        let built = build(
            &inputs,
            &path,
            jobs,
            grasp_db::Shard::ALL,
            grasp_db::ProgressMode::Quiet,
            Default::default(),
        );
        walls.push(started.elapsed().as_secs_f64());
        let store = built.and_then(|_| Ok(grasp_db::Store::open(&path)?));
        let trials = store.and_then(|s| Ok((s.config().hand.name.clone(), s.trials()?)));
        remove_database(&path);
        last = Some(trials?);
    }
    let (name, trials) = last.expect("at least one run");
    let simulated = trials.iter().filter(|t| t.outcome.sim_time_s > 0.0).count();
    let sim_time_s: f64 = trials.iter().map(|t| t.outcome.sim_time_s).sum();
    let wall = median(&mut walls.clone());
    Ok(DbBenchResult {
        hand: name,
        scenario: format!(
            "grasp database: {DB_CANDIDATES} MVBB candidates of the built-in {DB_OBJECT}"
        ),
        jobs,
        candidates: DB_CANDIDATES,
        trials: trials.len(),
        simulated,
        successes: trials.iter().filter(|t| t.outcome.success).count(),
        sim_time_s,
        wall_time_s: wall,
        trials_per_s: trials.len() as f64 / wall,
        simulated_per_s: simulated as f64 / wall,
        rtf: sim_time_s / wall,
        runs: walls,
    })
}

fn run_db(args: &BenchArgs) -> Result<ExitCode> {
    let jobs = args.jobs.unwrap_or(DB_JOBS);
    if jobs == 0 {
        return Err(CompetitionError::invalid("--jobs", "must be at least 1"));
    }
    let sim = args.sim.config()?;
    let mut results = Vec::new();
    for request in args.hand_requests(&["softhand"])? {
        let r = measure_db(&request, &sim, args.sim.rolling_joints, jobs, args.repeat)?;
        if !args.json {
            println!(
                "{:10} {}, {} jobs: {:.1} s wall, {} trials ({} simulated, {} stored without simulating, {} successes), \
                 {:.2} trials/s, {:.2} simulated trials/s, {:.1}x real time ({:.0} s simulated; median of {})",
                r.hand,
                r.scenario,
                r.jobs,
                r.wall_time_s,
                r.trials,
                r.simulated,
                r.trials - r.simulated,
                r.successes,
                r.trials_per_s,
                r.simulated_per_s,
                r.rtf,
                r.sim_time_s,
                r.runs.len()
            );
        }
        results.push(r);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&results).expect("json"));
    }
    Ok(ExitCode::SUCCESS)
}

/// `--grasps`: the grasp benchmark, its summary as Markdown (stdout unless `--json`, and
/// `--markdown FILE`), every case and the summary as JSON with `--json`.
fn run_grasps(args: &BenchArgs) -> Result<ExitCode> {
    let jobs = match args.jobs {
        Some(jobs) => jobs,
        None => std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get),
    };
    if let Some(path) = &args.markdown
        && let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(CompetitionError::invalid(
            "--markdown",
            format!("directory {} does not exist", parent.display()),
        ));
    }
    let inputs = BenchInputs {
        hands: args.hand_requests(&DEFAULT_HANDS)?,
        datasets: args.objects.clone(),
        only: args.only.clone(),
        masses: MassChoice::ALL
            .into_iter()
            .filter(|m| args.masses.is_empty() || args.masses.iter().any(|k| k == m.key()))
            .collect(),
        approaches: APPROACHES
            .into_iter()
            .filter(|a| args.approaches.is_empty() || args.approaches.contains(&a.to_string()))
            .collect(),
        settings: RunSettings {
            sim: args.sim.config()?,
            rolling: args.sim.rolling_joints,
        },
        jobs,
    };
    if args.list_objects {
        let objects = object_entries(&bench_objects(&inputs)?);
        if args.json {
            out!("{}", serde_json::to_string_pretty(&objects).expect("json"));
        }
        for o in objects.iter().filter(|_| !args.json) {
            out!(
                "{:24} {:8} {:5.1} x {:5.1} x {:5.1} cm  fill {:.2}  mean thickness {:4.1} cm  {:12}  {}",
                o.name,
                o.dataset,
                100.0 * o.extents[0],
                100.0 * o.extents[1],
                100.0 * o.extents[2],
                o.fill,
                100.0 * o.mean_thickness,
                o.class.label(),
                if o.hand_sized {
                    "hand-sized"
                } else {
                    "not hand-sized"
                }
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    // A progress line per tenth of the cases, on stderr.
    let report = run_benchmark(&inputs, |done, total| {
        if done == total || done * 10 / total != (done - 1) * 10 / total {
            eprintln!("grasp benchmark: {done} of {total} cases");
        }
    })?;
    let table = tables::markdown(&report.title(), &report.summary);
    if let Some(path) = &args.markdown {
        std::fs::write(path, &table).map_err(|e| CompetitionError::Io {
            path: path.clone(),
            source: e,
        })?;
    }
    if args.json {
        out!("{}", serde_json::to_string_pretty(&report).expect("json"));
    } else {
        out!("{table}");
    }
    Ok(ExitCode::SUCCESS)
}

pub fn run(args: &BenchArgs) -> Result<ExitCode> {
    if args.repeat == 0 {
        return Err(CompetitionError::invalid("--repeat", "must be at least 1"));
    }
    if cfg!(debug_assertions) {
        eprintln!(
            "warning: this is a debug build; benchmark figures come from `cargo run --release`"
        );
    }
    if args.db {
        return run_db(args);
    }
    if args.grasps {
        return run_grasps(args);
    }
    let sim = args.sim.config()?;
    let mut results = Vec::new();
    for request in args.hand_requests(&["softhand"])? {
        // The exact rolling joints only for a hand that has any: for the others both settings
        // build the same model.
        let emulator = request.create()?;
        let model = grasp_sim::HandModel::from_description_with(
            hand_api::HandEmulator::description(emulator.as_ref()),
            RollingJoints::Merged,
        )?;
        let has_rolling = model.joints.iter().any(|j| j.merged_into.is_some());
        let settings = if has_rolling {
            &[RollingJoints::Merged, RollingJoints::Exact][..]
        } else {
            &[RollingJoints::Merged][..]
        };
        for (&rolling, object) in settings.iter().flat_map(|r| [(r, "none"), (r, "box")]) {
            let r = measure(&request, object, &sim, rolling, args.repeat)?;
            let r = BenchResult {
                scenario: if has_rolling {
                    format!(
                        "{} ({} rolling joints)",
                        r.scenario,
                        format!("{rolling:?}").to_lowercase()
                    )
                } else {
                    r.scenario
                },
                ..r
            };
            if !args.json {
                println!(
                    "{:10} {:56} {:6.1}x real time  ({:.2} s simulated in {:.3} s, dt {} ms, median of {}){}",
                    r.hand,
                    r.scenario,
                    r.rtf,
                    r.sim_time_s,
                    r.wall_time_s,
                    r.substep_s * 1000.0,
                    r.runs.len(),
                    if r.success { "" } else { "  [grasp failed]" }
                );
            }
            results.push(r);
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&results).expect("json"));
    }
    Ok(ExitCode::SUCCESS)
}
