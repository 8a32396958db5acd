//! `agent compete`: scored, seeded runs of a competition scene.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use competition::{CompetitionError, Result};

use crate::args::{ApproachArgs, HandArgs, MeshArgs, SimArgs, create_output_dir, seed};

#[derive(Args)]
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
    log_dir: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    sim: SimArgs,
    #[command(flatten)]
    meshes: MeshArgs,
}

pub fn compete(args: &CompeteArgs) -> Result<ExitCode> {
    use competition::compete::{RunParams, RunSetup, run_competition};
    use competition::scene::SceneFile;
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
    // The fist the shelf agent may push with, the same in every run.
    let closed_hand = if args.push_leftovers && scene.shelf.is_some() {
        let hand = request.create()?;
        let rolling = args.sim.rolling_joints;
        Some(competition::hand_shapes::closed_hand_shapes(
            hand, rolling, &sim,
        )?)
    } else {
        None
    };
    // Where the closing fingers pass, for the guarded approach, the same in every run.
    let closing_sweep = competition::hand_shapes::ClosingSweep::measure(
        request.create()?,
        args.sim.rolling_joints,
        &sim,
    )?;
    let mut reports = Vec::new();
    for run in 0..args.runs {
        let seed = args.seed + run as u64;
        let instance = scene.instantiate(&source, seed)?;
        let hand = request.create()?;
        let model = grasp_sim::HandModel::from_description_with(
            hand_api::HandEmulator::description(hand.as_ref()),
            args.sim.rolling_joints,
        )?;
        let mut grasps = competition::grasps::grasp_source(
            &args.planner,
            &args.hand.plugins.plugin_path,
            &model,
            scene.way_in(),
            seed,
            &args.db,
        )?;
        let log = args.log_dir.as_ref().map(|d| {
            d.join(format!(
                "{}-{}-seed{seed}.mcap",
                scene.name, model.description.name
            ))
        });
        let report = run_competition(RunSetup {
            scene: instance,
            hand,
            grasps: grasps.as_mut(),
            params: RunParams {
                seed,
                push_leftovers: args.push_leftovers,
                approach: args.approach.approach,
                ..RunParams::default()
            },
            sim: sim.clone(),
            rolling: args.sim.rolling_joints,
            log,
            closed_hand: closed_hand.clone(),
            closing_sweep: Some(closing_sweep.clone()),
        })?;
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
    if args.json {
        out!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "scene": scene.name, "runs": reports, "best_score": best, "mean_score": mean,
            }))
            .expect("json")
        );
    } else {
        out!(
            "{}: best score {best:+.1}, mean {mean:+.2} over {} runs",
            scene.name,
            reports.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}
