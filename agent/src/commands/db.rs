//! `agent db`: build, merge, query and summarise the offline grasp database.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use competition::grasps::WayIn;
use competition::trial::TrialParams;
use competition::{CompetitionError, Result};

use crate::args::{ApproachArgs, HandArgs, MeshArgs, PluginArgs, SimArgs, json_object, seed};

#[derive(Subcommand)]
pub enum DbCommand {
    /// Simulate every candidate grasp of every object (close, lift 0.2 m over 1 s, check the
    /// rise) and store the outcomes. Resumes where an interrupted build stopped.
    Build(Box<DbBuildArgs>),
    /// Merge the shard files of one build into one database.
    Merge {
        /// The merged database (must not exist).
        out: PathBuf,
        /// The shard files.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Write the output even if some items have no trial yet.
        #[arg(long = "allow-incomplete")]
        allow_incomplete: bool,
    },
    /// The successful grasps of an object, filtered against a scene's scenery.
    Query(DbQueryArgs),
    /// Items, trials and success rates per object and per box.
    Stats {
        #[arg(long)]
        db: PathBuf,
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
pub struct DbBuildArgs {
    /// The database file (created, or resumed if it exists with the same configuration).
    #[arg(long)]
    db: PathBuf,
    #[command(flatten)]
    hand: HandArgs,
    /// Planner plugin that proposes the candidates.
    #[arg(long, default_value = "mvbb")]
    planner: String,
    /// Planner parameters as a JSON object.
    #[arg(long = "planner-params", value_name = "JSON")]
    planner_params: Option<String>,
    /// Objects: `builtin`, dataset directories (YCB or APC layout), or object files; repeatable.
    #[arg(long, default_value = "builtin", num_args = 1..)]
    objects: Vec<String>,
    /// Mass of every object, kg (required for bare meshes; URDF and built-in objects keep their
    /// own without it). Build with the mass the scenes give their objects (`--mass 0.5` for the
    /// shelf, the competition's 0.5 kg), or the database's grasps are of other models.
    #[arg(long)]
    mass: Option<f64>,
    #[command(flatten)]
    meshes: MeshArgs,
    /// Robustness replicas: a candidate that held is tried again this many times with the
    /// object turned under the hand (±0.3 rad, ±0.6 rad, ...), and stored as a success only if
    /// it held in three in four of them as well. 0: one trial per candidate.
    #[arg(long, default_value_t = 0)]
    robustness: usize,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Build only shard i of n (0-based), e.g. 3/8. Default: from SLURM_ARRAY_TASK_ID or
    /// JOB_COMPLETION_INDEX when set, else everything.
    #[arg(long)]
    shard: Option<grasp_db::Shard>,
    #[arg(long, default_value_t = 0, value_parser = seed, allow_negative_numbers = true)]
    seed: u64,
    #[command(flatten)]
    approach: ApproachArgs,
    /// Progress display: auto, bar, lines or quiet.
    #[arg(long, default_value = "auto")]
    progress: String,
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    sim: SimArgs,
}

#[derive(Args)]
pub struct DbQueryArgs {
    #[arg(long)]
    db: PathBuf,
    /// The object's name (as in `agent db stats`).
    #[arg(long)]
    object: String,
    /// Filter against this scene (built-in or file), with the object where the scene puts it.
    /// Without it: the object at rest on the ground, nothing else around.
    #[arg(long)]
    scene: Option<String>,
    /// Replace the scene's object set (a dataset directory, or `builtin`).
    #[arg(long, value_name = "DIR")]
    objects: Option<String>,
    /// The scene's seed.
    #[arg(long, default_value_t = 1, value_parser = seed, allow_negative_numbers = true)]
    seed: u64,
    #[command(flatten)]
    plugins: PluginArgs,
    #[arg(long)]
    json: bool,
}

pub fn db(command: &DbCommand) -> Result<ExitCode> {
    use competition::database;
    match command {
        DbCommand::Build(args) => {
            let progress = match args.progress.as_str() {
                "auto" => grasp_db::ProgressMode::Auto,
                "bar" => grasp_db::ProgressMode::Bar,
                "lines" => grasp_db::ProgressMode::Lines,
                "quiet" => grasp_db::ProgressMode::Quiet,
                other => {
                    return Err(CompetitionError::invalid(
                        "--progress",
                        format!("'{other}': expected auto, bar, lines or quiet"),
                    ));
                }
            };
            let shard = match args.shard {
                Some(shard) => shard,
                None => grasp_db::Shard::from_process_env(None)
                    .map_err(|e| CompetitionError::invalid("shard environment", e.to_string()))?
                    .unwrap_or(grasp_db::Shard::ALL),
            };
            let sim = args.sim.config()?;
            let inputs = database::BuildInputs {
                hand: args.hand.request()?,
                planner: plugin_host::PlannerChoice {
                    name: args.planner.clone(),
                    plugin_dirs: args.hand.plugins.plugin_path.clone(),
                    config: serde_json::Map::new(),
                },
                planner_params: json_object(&args.planner_params, "--planner-params")?,
                objects: args.objects.clone(),
                mass: args.mass,
                // Recorded as given: the default is not written into the configuration.
                max_triangles: args
                    .meshes
                    .max_triangles
                    .map(|_| args.meshes.limit())
                    .transpose()?,
                seed: args.seed,
                trial: TrialParams {
                    approach: args.approach.approach,
                    ..TrialParams::default()
                },
                robustness: args.robustness,
                sim,
                rolling: args.sim.rolling_joints,
            };
            let jobs = args.jobs.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
            });
            let cancel = grasp_db::install_signal_handlers()?;
            let summary = database::build(&inputs, &args.db, jobs, shard, progress, cancel)?;
            if args.json {
                out!("{}", serde_json::to_string(&summary).expect("json"));
            } else {
                out!(
                    "{}: shard {}/{}: {} trials run ({} successes, {} runner errors), {} already stored, {} remaining, {:.1} s",
                    args.db.display(),
                    shard.index,
                    shard.count,
                    summary.executed,
                    summary.successes,
                    summary.runner_errors,
                    summary.already_done,
                    summary.remaining,
                    summary.elapsed_s
                );
            }
            if summary.interrupted {
                eprintln!("interrupted: run the same command again to resume");
                return Ok(ExitCode::from(130));
            }
            Ok(ExitCode::SUCCESS)
        }
        DbCommand::Merge {
            out,
            shards,
            allow_incomplete,
        } => {
            let summary = grasp_db::merge(
                out,
                shards,
                grasp_db::MergeOptions {
                    allow_incomplete: *allow_incomplete,
                },
            )?;
            out!(
                "{}: {} trials of {} items from {} files ({} duplicates, {} missing)",
                out.display(),
                summary.trials,
                summary.items,
                summary.inputs,
                summary.duplicates,
                summary.missing
            );
            Ok(ExitCode::SUCCESS)
        }
        DbCommand::Query(args) => db_query(args),
        DbCommand::Stats { db, json } => {
            let store = grasp_db::Store::open(db)?;
            let stats = store.stats()?;
            if *json {
                out!("{}", serde_json::to_string(&stats).expect("json"));
                return Ok(ExitCode::SUCCESS);
            }
            let config = store.config();
            out!(
                "{}: hand {}, planner {}, {} items, {} trials, {} successes",
                db.display(),
                config.hand.name,
                config.planner.name,
                stats.total.items,
                stats.total.trials,
                stats.total.successes
            );
            for o in &stats.per_object {
                out!(
                    "  {:<28} {:>4} items {:>4} trials {:>4} successes ({})",
                    o.object,
                    o.counts.items,
                    o.counts.trials,
                    o.counts.successes,
                    o.counts
                        .success_rate()
                        .map_or("-".to_string(), |r| format!("{:.0}%", 100.0 * r))
                );
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

pub fn db_query(args: &DbQueryArgs) -> Result<ExitCode> {
    use competition::database;
    let store = grasp_db::Store::open(&args.db)?;
    let (request, rolling) = database::hand_of(store.config(), &args.plugins.plugin_path)?;
    let hand = request.create()?;
    let model = grasp_sim::HandModel::from_description_with(
        hand_api::HandEmulator::description(hand.as_ref()),
        rolling,
    )?;
    let (object, pose, scenery, way_in) = match &args.scene {
        Some(name) => {
            let (mut scene, source) = competition::scene::SceneFile::load(name)?;
            if let (Some(set), Some(objects)) = (&args.objects, scene.objects.as_mut()) {
                objects.set = set.clone();
                objects.names = None;
            }
            let instance = scene.instantiate(&source, args.seed)?;
            let placed = instance
                .objects
                .iter()
                .find(|o| o.model.name == args.object)
                .ok_or_else(|| {
                    CompetitionError::invalid(
                        "--object",
                        format!(
                            "'{}' is not in scene {} with seed {} (it has: {})",
                            args.object,
                            scene.name,
                            args.seed,
                            instance
                                .objects
                                .iter()
                                .map(|o| o.model.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
            (
                placed.model.clone(),
                placed.pose,
                instance.environment(),
                scene.way_in(),
            )
        }
        None => {
            let item = store
                .work_list()
                .items()
                .iter()
                .find(|i| i.object.name == args.object)
                .ok_or_else(|| {
                    CompetitionError::invalid(
                        "--object",
                        format!("no object '{}' in {}", args.object, args.db.display()),
                    )
                })?;
            let object = competition::scene::ObjectSource::from_recorded(
                &item.object.name,
                &item.object.source,
            )
            .load(None)?;
            let pose = competition::trial::object_rest_pose(&object);
            let ground = competition::scene::SceneryPart::ground(0.5);
            (object, pose, vec![ground], WayIn::FromAbove)
        }
    };
    let records = competition::grasps::grasps_of(&store, &object)?;
    let grasps = database::filter_grasps(&records, &model, &object, &pose, &scenery, way_in);
    if args.json {
        out!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "object": object.name, "stored_successes": records.len(), "grasps": grasps,
            }))
            .expect("json")
        );
    } else {
        out!(
            "{}: {} of {} stored successful grasps are usable here",
            object.name,
            grasps.len(),
            records.len()
        );
        for g in &grasps {
            let p = g.world_pose;
            let backed = if g.back_off > 0.0 {
                format!("  backed off {:.3} m", g.back_off)
            } else {
                String::new()
            };
            out!(
                "  candidate {:>4}  rise {:.3} m  at ({:.3}, {:.3}, {:.3}){backed}",
                g.candidate,
                g.object_dz,
                p[0],
                p[1],
                p[2]
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
