//! The `agent` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use agent::convert::parse_pose;
use agent::error::{AgentError, Result};
use agent::hand_model::RollingJoints;
use agent::hands::HandRequest;
use agent::objects::ObjectRequest;
use agent::plugin_host::discover;
use agent::trial::{TrialParams, TrialReport, TrialSetup, run_trial};
use agent::world::SimConfig;

/// `println!` that ends the program quietly when stdout is a closed pipe.
macro_rules! out {
    ($($arg:tt)*) => {
        emit(&format!($($arg)*))
    };
}

/// Prints to stdout; a closed pipe (`agent ... | head`) ends the program quietly instead of
/// panicking.
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if writeln!(out, "{text}").and_then(|()| out.flush()).is_err() {
        std::process::exit(0);
    }
}

#[derive(Parser)]
#[command(
    name = "agent",
    version,
    about = "Grasp simulator and competition agent for compliant underactuated hands"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the hand plugins found on the search path.
    Hands {
        #[command(flatten)]
        plugins: PluginArgs,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run one scored grasp trial: close, lift 0.2 m over 1 s, hold, score the object's rise.
    Trial(TrialArgs),
    /// Plan grasps of an object with a planner plugin.
    Plan(PlanArgs),
    /// List the planner plugins found on the search path.
    Planners {
        #[command(flatten)]
        plugins: PluginArgs,
        #[arg(long)]
        json: bool,
    },
    /// Play a competition scene: scored, seeded runs.
    Compete(CompeteArgs),
    /// The offline grasp database: build it by simulating every candidate, merge shards,
    /// query it for a scene, show its statistics.
    #[command(subcommand)]
    Db(DbCommand),
    /// Measure real-time factors (simulated seconds per wall second, one thread).
    Bench(agent::bench::BenchArgs),
    /// Compare hands × grasp sources × scenes over seeded runs: success rates with 95 % Wilson
    /// intervals, scores and times as Markdown, CSV and JSON tables and an SVG plot.
    Compare(agent::compare::CompareArgs),
}

#[derive(Subcommand)]
enum DbCommand {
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
struct DbBuildArgs {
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
    /// Simplify object meshes above this many triangles (quadric edge collapse) before
    /// planning.
    #[arg(long = "max-triangles")]
    max_triangles: Option<usize>,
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
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Progress display: auto, bar, lines or quiet.
    #[arg(long, default_value = "auto")]
    progress: String,
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    sim: SimArgs,
}

#[derive(Args)]
struct DbQueryArgs {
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
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    plugins: PluginArgs,
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct PlanArgs {
    /// Planner plugin: mvbb, topdown, normals (see `agent planners`).
    #[arg(long, default_value = "mvbb")]
    planner: String,
    /// Object: a built-in name, a URDF or a mesh path (with --mass).
    #[arg(long)]
    object: String,
    #[arg(long)]
    mass: Option<f64>,
    #[command(flatten)]
    hand: HandArgs,
    /// MVBB: the split acceptance ratio t in (0, 1].
    #[arg(long)]
    t: Option<f64>,
    /// MVBB: boxes to align the hand to.
    #[arg(long)]
    boxes: Option<usize>,
    /// MVBB: pose variations per box.
    #[arg(long = "per-box")]
    per_box: Option<usize>,
    /// Other planner parameters as a JSON object.
    #[arg(long = "planner-params", value_name = "JSON")]
    planner_params: Option<String>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print the plan as JSON (boxes, candidates, counts, planning time).
    #[arg(long)]
    json: bool,
    /// Draw the decomposition and the candidate frames.
    #[arg(long, value_name = "FILE.svg")]
    svg: Option<PathBuf>,
    /// Write the plan to an MCAP log (boxes as SceneUpdate, candidates as PosesInFrame).
    #[arg(long, value_name = "FILE.mcap")]
    log: Option<PathBuf>,
}

fn json_object(
    text: &Option<String>,
    what: &str,
) -> Result<serde_json::Map<String, serde_json::Value>> {
    match text {
        Some(text) => match serde_json::from_str::<serde_json::Value>(text) {
            Ok(serde_json::Value::Object(map)) => Ok(map),
            Ok(_) => Err(AgentError::invalid(what, "must be a JSON object")),
            Err(e) => Err(AgentError::invalid(what, e.to_string())),
        },
        None => Ok(serde_json::Map::new()),
    }
}

fn plan(args: &PlanArgs) -> Result<ExitCode> {
    use agent::planning::{PlannerChoice, log_plan, plan, plan_json, plan_sketch};
    let mut params = json_object(&args.planner_params, "--planner-params")?;
    if let Some(t) = args.t {
        params.insert("t".into(), serde_json::json!(t));
    }
    if let Some(b) = args.boxes {
        params.insert("boxes".into(), serde_json::json!(b));
    }
    if let Some(p) = args.per_box {
        params.insert("per_box".into(), serde_json::json!(p));
    }
    let object = ObjectRequest::parse(&args.object, args.mass)?
        .load(&args.hand.package_path)?
        .ok_or_else(|| AgentError::invalid("--object", "planning needs an object"))?;
    let hand = args.hand.request()?.create()?;
    let model = agent::hand_model::HandModel::from_description(
        hand_api::HandEmulator::description(hand.as_ref()),
    )?;
    let choice = PlannerChoice {
        name: args.planner.clone(),
        plugin_dirs: args.hand.plugins.hand_path.clone(),
        config: serde_json::Map::new(),
    };
    let mut planner = choice.create()?;
    let pose = agent::trial::object_rest_pose(&object);
    let plan = plan(
        &mut planner,
        &args.planner,
        &model,
        &object,
        pose,
        params,
        args.seed,
    )?;
    if let Some(path) = &args.svg {
        std::fs::write(path, plan_sketch(&plan, &object, 3).render()).map_err(|e| {
            AgentError::Io {
                path: path.clone(),
                source: e,
            }
        })?;
    }
    if let Some(path) = &args.log {
        log_plan(path, &plan, &object)?;
    }
    let report = plan_json(&plan);
    if args.json {
        out!("{}", serde_json::to_string(&report).expect("json"));
    } else {
        let c = &report["counts"];
        out!(
            "{} on {} for {}: {} boxes, {} candidates, {} collision-free, {:.1} ms",
            args.planner,
            object.name,
            model.description.name,
            c["boxes"],
            c["generated"],
            c["collision_free"],
            plan.response.planning_time_s * 1000.0
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn planners(plugins: &PluginArgs, json: bool) -> Result<ExitCode> {
    let mut dirs = plugins.hand_path.clone();
    dirs.extend(agent::plugin_host::default_search_path());
    let found = discover(&dirs);
    let names: Vec<serde_json::Value> = found
        .planners
        .iter()
        .map(|p| serde_json::json!({"name": p.name, "library": p.path}))
        .collect();
    if json {
        out!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({"planners": names})).expect("json")
        );
    } else {
        for p in &found.planners {
            out!("{}  {}", p.name, p.path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Args)]
struct CompeteArgs {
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
    /// Number of runs; run k uses seed S + k.
    #[arg(long, default_value_t = 1)]
    runs: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write one MCAP log per run into this directory.
    #[arg(long = "log-dir", value_name = "DIR")]
    log_dir: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    sim: SimArgs,
}

#[derive(Args, Clone, Default)]
struct PluginArgs {
    /// Extra directory (or file) to search for plugins (hands and planners); repeatable.
    #[arg(long = "hand-path", alias = "plugin-path", value_name = "DIR")]
    hand_path: Vec<PathBuf>,
}

#[derive(Args)]
struct HandArgs {
    /// Hand plugin name (see `agent hands`).
    #[arg(long)]
    hand: Option<String>,
    /// A hand URDF: given to the plugin, or run through the generic adaptive-synergy emulator
    /// when no --hand is given.
    #[arg(long = "hand-urdf", value_name = "PATH")]
    hand_urdf: Option<PathBuf>,
    /// Adaptive-synergy sidecar file for a URDF without transmission blocks (default:
    /// `<urdf stem>.synergy.toml` next to the URDF).
    #[arg(long = "hand-sidecar", value_name = "PATH")]
    hand_sidecar: Option<PathBuf>,
    /// Directory that `package://NAME/...` mesh paths resolve against; repeatable.
    #[arg(long = "package-path", value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Hand parameter overrides as a JSON object, e.g. '{"sigma_scaling":[7.0]}'.
    #[arg(long = "hand-params", value_name = "JSON")]
    hand_params: Option<String>,
    #[command(flatten)]
    plugins: PluginArgs,
}

impl HandArgs {
    fn request(&self) -> Result<HandRequest> {
        let parameters = match &self.hand_params {
            Some(text) => match serde_json::from_str::<serde_json::Value>(text) {
                Ok(serde_json::Value::Object(map)) => map,
                Ok(_) => {
                    return Err(AgentError::invalid(
                        "--hand-params",
                        "must be a JSON object",
                    ));
                }
                Err(e) => return Err(AgentError::invalid("--hand-params", e.to_string())),
            },
            None => serde_json::Map::new(),
        };
        Ok(HandRequest {
            name: self.hand.clone(),
            urdf: self.hand_urdf.clone(),
            sidecar: self.hand_sidecar.clone(),
            package_paths: self.package_path.clone(),
            plugin_dirs: self.plugins.hand_path.clone(),
            parameters,
        })
    }
}

#[derive(Args)]
struct TrialArgs {
    #[command(flatten)]
    hand: HandArgs,
    /// Object: a built-in name (box, cylinder, sphere, mug, bottle, ball), a URDF or mesh path,
    /// or `none` for free closing in the air (no object and no ground).
    #[arg(long)]
    object: String,
    /// Mass of the object, kg (required for a bare mesh; replaces a URDF or built-in object's
    /// own).
    #[arg(long, allow_negative_numbers = true)]
    mass: Option<f64>,
    /// World pose of the hand's grasp frame, x,y,z,roll,pitch,yaw (m, rad). Default: a top grasp
    /// with the palm 5 mm above the object.
    #[arg(long, allow_hyphen_values = true)]
    pose: Option<String>,
    /// Hand closure, 0 open to 1 closed.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    command: f64,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Rise of the object's centre of mass that counts as success, m.
    #[arg(long, default_value_t = 0.1)]
    threshold: f64,
    /// Write the trial to this MCAP file (opens in Foxglove).
    #[arg(long, value_name = "FILE.mcap")]
    log: Option<PathBuf>,
    /// Draw the grasp (at the end of closing) to this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    svg: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    sim: SimArgs,
}

#[derive(Args, Clone)]
pub struct SimArgs {
    /// Physics substep, s.
    #[arg(long, default_value_t = 0.001)]
    substep: f64,
    /// Control step, s.
    #[arg(long = "control-step", default_value_t = 0.01)]
    control_step: f64,
    /// rapier solver iterations per substep.
    #[arg(long = "solver-iterations", default_value_t = 1)]
    solver_iterations: usize,
    /// Natural frequency of rapier's soft contacts, Hz.
    #[arg(long = "contact-frequency", default_value_t = 250.0)]
    contact_frequency: f64,
    /// rapier's length unit, m (scales its contact tolerances).
    #[arg(long = "length-unit", default_value_t = 0.1)]
    length_unit: f64,
    /// Rolling-contact joints: `merged` (one joint at the midpoint of the two axes, exact link
    /// orientations and synergy maths, about twice as fast) or `exact` (two axes and an exact
    /// coupling).
    #[arg(long = "rolling-joints", default_value = "merged")]
    rolling_joints: RollingJoints,
}

impl SimArgs {
    fn config(&self) -> SimConfig {
        SimConfig {
            substep: self.substep,
            control_step: self.control_step,
            solver_iterations: self.solver_iterations,
            length_unit: self.length_unit,
            contact_frequency: self.contact_frequency,
            ..SimConfig::default()
        }
    }
}

fn hands(plugins: &PluginArgs, json: bool) -> Result<ExitCode> {
    let request = HandRequest {
        plugin_dirs: plugins.hand_path.clone(),
        ..HandRequest::default()
    };
    let found = discover(&request.search_path());
    let mut listing = Vec::new();
    for library in &found.hands {
        let hand = library.create(&hand_api::HandConfig::default())?;
        let d = hand_api::HandEmulator::description(&hand);
        let by_role = |label: &str| -> Vec<String> {
            d.joints
                .iter()
                .filter(|j| j.role.label() == label)
                .map(|j| j.name.clone())
                .collect()
        };
        listing.push(serde_json::json!({
            "name": d.name,
            "summary": d.summary,
            "library": library.path,
            "joints": {
                "underactuated": by_role("underactuated"),
                "matched": by_role("matched"),
                "synergy": by_role("synergy"),
                "direct": by_role("direct"),
                "locked": by_role("locked"),
            },
            "actuators": d.actuators.iter().map(|a| &a.name).collect::<Vec<_>>(),
            "commands": d.commands.iter().map(|c| serde_json::json!({"name": c.name, "meaning": c.meaning})).collect::<Vec<_>>(),
        }));
    }
    if json {
        let rejected: Vec<String> = found.rejected.iter().map(|e| e.to_string()).collect();
        out!(
            "{}",
            serde_json::to_string_pretty(
                &serde_json::json!({"hands": listing, "rejected": rejected})
            )
            .expect("json")
        );
    } else {
        if listing.is_empty() {
            out!(
                "no hand plugins found (searched {:?})",
                request.search_path()
            );
        }
        for h in &listing {
            let j = &h["joints"];
            let count = |k: &str| j[k].as_array().map_or(0, Vec::len);
            out!(
                "{}  {}",
                h["name"].as_str().unwrap_or(""),
                h["summary"].as_str().unwrap_or("")
            );
            out!("    library   {}", h["library"].as_str().unwrap_or(""));
            out!(
                "    joints    {} underactuated, {} matched, {} synergy, {} direct",
                count("underactuated"),
                count("matched"),
                count("synergy"),
                count("direct")
            );
            out!("    actuators {}", h["actuators"]);
            out!("    commands  {}", h["commands"]);
        }
        for e in &found.rejected {
            eprintln!("warning: {e}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn trial(args: &TrialArgs) -> Result<ExitCode> {
    let grasp_pose = args
        .pose
        .as_deref()
        .map(parse_pose)
        .transpose()
        .map_err(|e| AgentError::invalid("--pose", e))?;
    let params = TrialParams {
        closure: args.command,
        success_rise: args.threshold,
        seed: args.seed,
        ..TrialParams::default()
    };
    params.validate()?;
    let sim = args.sim.config();
    sim.validate()
        .map_err(|e| AgentError::invalid("simulation settings", e))?;
    let object = ObjectRequest::parse(&args.object, args.mass)?.load(&args.hand.package_path)?;
    if let Some(path) = &args.log
        && let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(AgentError::invalid(
            "--log",
            format!("directory {} does not exist", parent.display()),
        ));
    }
    let hand = args.hand.request()?.create()?;
    let report = run_trial(TrialSetup {
        hand,
        object,
        grasp_pose,
        params,
        sim,
        rolling: args.sim.rolling_joints,
        log: args.log.clone(),
        sketch: args.svg.clone(),
        metadata: vec![(
            "command_line".into(),
            std::env::args().collect::<Vec<_>>().join(" "),
        )],
    })?;
    print_report(&report, args.json);
    Ok(if report.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

fn compete(args: &CompeteArgs) -> Result<ExitCode> {
    use agent::compete::{RunParams, RunSetup, run_competition};
    use agent::scene::SceneFile;
    let (mut scene, source) = SceneFile::load(&args.scene)?;
    if let (Some(set), Some(objects)) = (&args.objects, scene.objects.as_mut()) {
        objects.set = set.clone();
        objects.names = None;
    }
    if args.runs == 0 {
        return Err(AgentError::invalid("--runs", "must be at least 1"));
    }
    if let Some(dir) = &args.log_dir {
        std::fs::create_dir_all(dir).map_err(|e| AgentError::Io {
            path: dir.clone(),
            source: e,
        })?;
    }
    let sim = args.sim.config();
    sim.validate()
        .map_err(|e| AgentError::invalid("simulation settings", e))?;
    let request = args.hand.request()?;
    if args.push_leftovers && scene.shelf.is_none() {
        eprintln!("{}", agent::compete::PUSH_WITHOUT_SHELF);
    }
    // The fist the shelf agent may push with, the same in every run.
    let closed_hand = if args.push_leftovers && scene.shelf.is_some() {
        let hand = request.create()?;
        let rolling = args.sim.rolling_joints;
        Some(agent::compete::closed_hand_shapes(hand, rolling, &sim)?)
    } else {
        None
    };
    let mut reports = Vec::new();
    for run in 0..args.runs {
        let seed = args.seed + run as u64;
        let instance = scene.instantiate(&source, seed)?;
        let hand = request.create()?;
        let model = agent::hand_model::HandModel::from_description_with(
            hand_api::HandEmulator::description(hand.as_ref()),
            args.sim.rolling_joints,
        )?;
        let mut grasps = agent::compete::grasp_source(
            &args.planner,
            &args.hand.plugins.hand_path,
            &model,
            scene.shelf.is_some(),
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
                ..RunParams::default()
            },
            sim: sim.clone(),
            rolling: args.sim.rolling_joints,
            log,
            closed_hand: closed_hand.clone(),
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

fn db(command: &DbCommand) -> Result<ExitCode> {
    use agent::database;
    match command {
        DbCommand::Build(args) => {
            let progress = match args.progress.as_str() {
                "auto" => grasp_db::ProgressMode::Auto,
                "bar" => grasp_db::ProgressMode::Bar,
                "lines" => grasp_db::ProgressMode::Lines,
                "quiet" => grasp_db::ProgressMode::Quiet,
                other => {
                    return Err(AgentError::invalid(
                        "--progress",
                        format!("'{other}': expected auto, bar, lines or quiet"),
                    ));
                }
            };
            let shard = match args.shard {
                Some(shard) => shard,
                None => grasp_db::Shard::from_process_env(None)
                    .map_err(|e| AgentError::invalid("shard environment", e.to_string()))?
                    .unwrap_or(grasp_db::Shard::ALL),
            };
            let sim = args.sim.config();
            sim.validate()
                .map_err(|e| AgentError::invalid("simulation settings", e))?;
            let inputs = database::BuildInputs {
                hand: args.hand.request()?,
                planner: agent::planning::PlannerChoice {
                    name: args.planner.clone(),
                    plugin_dirs: args.hand.plugins.hand_path.clone(),
                    config: serde_json::Map::new(),
                },
                planner_params: json_object(&args.planner_params, "--planner-params")?,
                objects: args.objects.clone(),
                mass: args.mass,
                max_triangles: args.max_triangles,
                seed: args.seed,
                trial: TrialParams::default(),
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

fn db_query(args: &DbQueryArgs) -> Result<ExitCode> {
    use agent::database;
    let store = grasp_db::Store::open(&args.db)?;
    let (request, rolling) = database::hand_of(store.config(), &args.plugins.hand_path)?;
    let hand = request.create()?;
    let model = agent::hand_model::HandModel::from_description_with(
        hand_api::HandEmulator::description(hand.as_ref()),
        rolling,
    )?;
    let (object, pose, scenery, in_shelf) = match &args.scene {
        Some(name) => {
            let (mut scene, source) = agent::scene::SceneFile::load(name)?;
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
                    AgentError::invalid(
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
                scene.shelf.is_some(),
            )
        }
        None => {
            let item = store
                .work_list()
                .items()
                .iter()
                .find(|i| i.object.name == args.object)
                .ok_or_else(|| {
                    AgentError::invalid(
                        "--object",
                        format!("no object '{}' in {}", args.object, args.db.display()),
                    )
                })?;
            let object =
                agent::scene::ObjectSource::from_recorded(&item.object.name, &item.object.source)
                    .load(None)?;
            let pose = agent::trial::object_rest_pose(&object);
            let ground = agent::scene::SceneryPart::ground(0.5);
            (object, pose, vec![ground], false)
        }
    };
    let records = database::grasps_of(&store, &object)?;
    let grasps = database::filter_grasps(&records, &model, &object, &pose, &scenery, in_shelf);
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

fn print_report(report: &TrialReport, json: bool) {
    if json {
        out!("{}", serde_json::to_string(report).expect("json"));
        return;
    }
    out!(
        "{}: {} on {}  object rose {:.3} m  ({:.2} s simulated in {:.2} s, {:.1}x real time)",
        if report.success { "SUCCESS" } else { "FAILURE" },
        report.hand,
        report.object.as_deref().unwrap_or("nothing"),
        report.object_dz,
        report.sim_time_s,
        report.wall_time_s,
        report.rtf
    );
    if let Some(f) = &report.failure {
        out!("  {f}");
    }
    out!(
        "  tendon force {:?}",
        report
            .tendon_force
            .iter()
            .map(|f| format!("{f:.3}"))
            .collect::<Vec<_>>()
    );
    if let Some(log) = &report.log {
        out!("  log {}", log.display());
    }
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("AGENT_LOG")
                .unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .without_time()
        .init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Hands { plugins, json } => hands(plugins, *json),
        Command::Trial(args) => trial(args),
        Command::Plan(args) => plan(args),
        Command::Planners { plugins, json } => planners(plugins, *json),
        Command::Compete(args) => compete(args),
        Command::Db(command) => db(command),
        Command::Bench(args) => agent::bench::run(args),
        Command::Compare(args) => agent::compare::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
