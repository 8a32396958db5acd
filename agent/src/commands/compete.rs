//! `agent compete`: scored, seeded runs of a competition scene.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use competition::compete::{RunParams, RunReport, RunSetup, run_competition};
use competition::hand_shapes::ClosingSweep;
use competition::scene::SceneFile;
use competition::{CompetitionError, Result};
use grasp_geometry::PosedShape;
use grasp_sim::SimConfig;
use plugin_host::HandRequest;
use serde::{Deserialize, Serialize};

use crate::args::{ApproachArgs, HandArgs, MeshArgs, SimArgs, create_output_dir, file_like, seed};
use crate::run_record::{Origin, run_record};

/// The options of `agent compete`; also the settings of its logs' `run` records, without the
/// outputs (`--log-dir`, `--json`).
#[derive(Args, Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompeteArgs {
    /// Scene: a built-in (balls, shelf, single) or a scene file.
    #[arg(long, default_value = "shelf")]
    scene: String,
    #[command(flatten)]
    hand: HandArgs,
    /// Where grasps come from: `top` (a top grasp over each object) or a planner plugin.
    #[arg(long, default_value = "top")]
    planner: String,
    /// Take grasps from this grasp database (built with `agent db build` for the same hand),
    /// filtered online against the scene; repeatable: each database's grasps of an object in
    /// the order given, then --planner's.
    #[arg(long, value_name = "FILE")]
    db: Vec<PathBuf>,
    /// Replace the scene's object set (a dataset directory, or `builtin`).
    #[arg(long, value_name = "DIR")]
    objects: Option<String>,
    /// Shelf: after the grasp attempts, push the objects left on the shelf off its open side
    /// toward the box with the open hand.
    #[arg(long = "push-leftovers")]
    push_leftovers: bool,
    #[command(flatten)]
    approach: ApproachArgs,
    /// Number of runs; run k uses seed S + k.
    #[arg(long, default_value_t = 1)]
    runs: usize,
    #[arg(long, default_value_t = 1, value_parser = seed, allow_negative_numbers = true)]
    seed: u64,
    /// Write one MCAP log per run into this directory.
    #[arg(long = "log-dir", value_name = "DIR")]
    #[serde(skip)]
    log_dir: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    #[serde(skip)]
    json: bool,
    #[command(flatten)]
    sim: SimArgs,
    #[command(flatten)]
    meshes: MeshArgs,
}

impl CompeteArgs {
    /// The seed of the only run these settings make, when they make one run.
    pub fn single_run_seed(&self) -> Option<u64> {
        (self.runs == 1).then_some(self.seed)
    }

    /// The paths among the settings, each with its flag, for a replay to check.
    pub fn paths(&self) -> Vec<(&'static str, PathBuf)> {
        let mut paths = self.hand.paths();
        paths.extend(file_like("--scene", &self.scene));
        paths.extend(self.db.iter().map(|p| ("--db", p.clone())));
        paths.extend(
            self.objects
                .as_deref()
                .and_then(|o| file_like("--objects", o)),
        );
        paths
    }
}

pub fn compete(args: &CompeteArgs) -> Result<ExitCode> {
    let origin = Origin::current()?;
    let session = Session::prepare(args)?;
    let mut reports = Vec::new();
    for run in 0..args.runs {
        let seed = args.seed + run as u64;
        let log = (args.log_dir.as_ref()).map(|d| d.join(session.log_name(seed)));
        let report = session.run(seed, log, &origin)?;
        if !args.json {
            let placed = report.objects.iter().filter(|o| o.scored()).count();
            out!(
                "run {}/{} (seed {seed}): score {:+.1}  {placed}/{} objects  ({:.1} s simulated in {:.1} s, {:.1}x){}",
                run + 1,
                args.runs,
                report.score,
                report.objects.len(),
                report.sim_time_s,
                report.wall_time_s,
                report.rtf,
                report
                    .failure
                    .as_deref()
                    .map(|f| format!("  [{f}]"))
                    .unwrap_or_default()
            );
        }
        reports.push(report);
    }
    let scores: Vec<f64> = reports.iter().map(|r| r.score).collect();
    let best = scores.iter().copied().fold(f64::MIN, f64::max);
    let mean = scores.iter().sum::<f64>() / scores.len() as f64;
    let scene = &session.scene.name;
    if args.json {
        out!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "scene": scene, "runs": reports, "best_score": best, "mean_score": mean,
            }))
            .expect("json")
        );
    } else {
        out!(
            "{scene}: best score {best:+.1}, mean {mean:+.2} over {} runs",
            reports.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// What every run of one `agent compete` shares: the scene, the hand, the physics and what is
/// measured of the hand once.
pub struct Session<'a> {
    args: &'a CompeteArgs,
    scene: SceneFile,
    source: String,
    sim: SimConfig,
    request: HandRequest,
    hand_name: String,
    /// The fist the shelf agent may push with, the same in every run.
    closed_hand: Option<Vec<PosedShape>>,
    /// Where the closing fingers pass, for the guarded approach, the same in every run.
    closing_sweep: ClosingSweep,
}

impl<'a> Session<'a> {
    /// Loads and checks everything `args` names.
    pub fn prepare(args: &'a CompeteArgs) -> Result<Session<'a>> {
        let (mut scene, source) = SceneFile::load(&args.scene)?;
        if let (Some(set), Some(objects)) = (&args.objects, scene.objects.as_mut()) {
            objects.set = set.clone();
            objects.names = None;
        }
        let max_triangles = args.meshes.limit()?;
        if let Some(objects) = scene.objects.as_mut()
            && args.meshes.max_triangles.is_some()
        {
            objects.max_triangles = Some(max_triangles);
        }
        if args.runs == 0 {
            return Err(CompetitionError::invalid("--runs", "must be at least 1"));
        }
        create_output_dir("--log-dir", args.log_dir.as_deref())?;
        let sim = args.sim.config()?;
        let request = args.hand.request()?;
        if args.push_leftovers && scene.shelf.is_none() {
            eprintln!("{}", competition::compete::PUSH_WITHOUT_SHELF);
        }
        let rolling = args.sim.rolling_joints;
        let closed_hand = if args.push_leftovers && scene.shelf.is_some() {
            let hand = request.create()?;
            Some(competition::hand_shapes::closed_hand_shapes(
                hand, rolling, &sim,
            )?)
        } else {
            None
        };
        let hand = request.create()?;
        let hand_name = hand_api::HandEmulator::description(hand.as_ref())
            .name
            .clone();
        let closing_sweep = ClosingSweep::measure(hand, rolling, &sim)?;
        Ok(Session {
            args,
            scene,
            source,
            sim,
            request,
            hand_name,
            closed_hand,
            closing_sweep,
        })
    }

    /// The file name of the log of the run with `seed`.
    pub fn log_name(&self, seed: u64) -> String {
        format!("{}-{}-seed{seed}.mcap", self.scene.name, self.hand_name)
    }

    /// Plays the run with `seed`, logged to `log`; the log's `run` record names `origin` as
    /// the command line.
    pub fn run(&self, seed: u64, log: Option<PathBuf>, origin: &Origin) -> Result<RunReport> {
        let args = self.args;
        let instance = self.scene.instantiate(&self.source, seed)?;
        let hand = self.request.create()?;
        let model = grasp_sim::HandModel::from_description_with(
            hand_api::HandEmulator::description(hand.as_ref()),
            args.sim.rolling_joints,
        )?;
        let mut grasps = competition::grasps::grasp_source(
            &args.planner,
            &args.hand.plugins.plugin_path,
            &model,
            self.scene.way_in(),
            seed,
            &args.db,
        )?;
        let metadata = match &log {
            Some(_) => {
                let settings = CompeteArgs {
                    runs: 1,
                    seed,
                    ..args.clone()
                };
                vec![run_record("compete", origin, &settings, &self.request)?]
            }
            None => Vec::new(),
        };
        run_competition(RunSetup {
            scene: instance,
            hand,
            grasps: grasps.as_mut(),
            params: RunParams {
                seed,
                push_leftovers: args.push_leftovers,
                approach: args.approach.approach,
                ..RunParams::default()
            },
            sim: self.sim.clone(),
            rolling: args.sim.rolling_joints,
            log,
            closed_hand: self.closed_hand.clone(),
            closing_sweep: Some(self.closing_sweep.clone()),
            metadata,
        })
    }
}
