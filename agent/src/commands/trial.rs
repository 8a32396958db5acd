//! `agent trial`: one scored grasp trial.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use competition::hand_shapes::ClosingSweep;
use competition::objects::ObjectRequest;
use competition::trial::{TrialParams, TrialReport, TrialSetup, run_trial};
use competition::{CompetitionError, Result};
use grasp_sim::convert::parse_pose;
use serde::{Deserialize, Serialize};

use crate::args::{ApproachArgs, HandArgs, MeshArgs, SimArgs, check_output_file, seed};
use crate::run_record::{Origin, as_text, run_record};

/// The options of `agent trial`; also the settings of its log's `run` record, without the
/// outputs (`--log`, `--svg`, `--json`).
#[derive(Args, Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialArgs {
    #[command(flatten)]
    hand: HandArgs,
    /// Object: a built-in name (box, cylinder, sphere, mug, bottle, ball), a URDF or mesh path,
    /// or `none` for free closing in the air (no object and no ground).
    #[arg(long)]
    object: String,
    /// Mass of the object, kg (required for a bare mesh; replaces a URDF or built-in object's
    /// own).
    #[arg(long, allow_negative_numbers = true)]
    #[serde(with = "as_text::option")]
    mass: Option<f64>,
    /// World pose of the hand's grasp frame, x,y,z,roll,pitch,yaw (m, rad). Default: a top grasp
    /// with the palm 5 mm above the object.
    #[arg(long, allow_hyphen_values = true)]
    pose: Option<String>,
    /// Hand closure, 0 open to 1 closed.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    #[serde(with = "as_text")]
    command: f64,
    #[command(flatten)]
    approach: ApproachArgs,
    #[arg(long, default_value_t = 0, value_parser = seed, allow_negative_numbers = true)]
    seed: u64,
    /// Rise of the object's centre of mass that counts as success, m.
    #[arg(long, default_value_t = competition::trial::SUCCESS_RISE, allow_negative_numbers = true)]
    #[serde(with = "as_text")]
    threshold: f64,
    /// Write the trial to this MCAP file (opens in Foxglove).
    #[arg(long, value_name = "FILE.mcap")]
    #[serde(skip)]
    log: Option<PathBuf>,
    /// Draw the grasp (at the end of closing) to this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    #[serde(skip)]
    svg: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    #[serde(skip)]
    json: bool,
    #[command(flatten)]
    sim: SimArgs,
    #[command(flatten)]
    meshes: MeshArgs,
}

pub fn trial(args: &TrialArgs) -> Result<ExitCode> {
    let report = run(args, &Origin::current()?)?;
    print_report(&report, args.json);
    Ok(if report.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

impl TrialArgs {
    /// Writes the log to `log` (`None`: no log) and nothing else: no drawing, no JSON.
    pub fn logging_to(&self, log: Option<PathBuf>) -> TrialArgs {
        TrialArgs {
            log,
            svg: None,
            json: false,
            ..self.clone()
        }
    }

    /// The paths among the settings, each with its flag, for a replay to check.
    pub fn paths(&self) -> Vec<(&'static str, PathBuf)> {
        let mut paths = self.hand.paths();
        paths.extend(crate::args::file_like("--object", &self.object));
        paths
    }
}

/// Runs the trial of `args`; its log's `run` record names `origin` as the command line.
pub fn run(args: &TrialArgs, origin: &Origin) -> Result<TrialReport> {
    let grasp_pose = args
        .pose
        .as_deref()
        .map(parse_pose)
        .transpose()
        .map_err(|e| CompetitionError::invalid("--pose", e))?;
    let params = TrialParams {
        closure: args.command,
        success_rise: args.threshold,
        seed: args.seed,
        approach: args.approach.approach,
        ..TrialParams::default()
    };
    params.validate()?;
    let sim = args.sim.config()?;
    check_output_file("--log", args.log.as_deref())?;
    check_output_file("--svg", args.svg.as_deref())?;
    let max_triangles = args.meshes.limit()?;
    let object = ObjectRequest::parse(&args.object, args.mass)?
        .load_limited(&args.hand.package_path, max_triangles)?;
    let request = args.hand.request()?;
    let metadata = match &args.log {
        // Every setting as it applied: the mesh limit too, where it was left to its default.
        Some(_) => {
            let mut settings = args.clone();
            settings.meshes.max_triangles = Some(max_triangles);
            vec![run_record("trial", origin, &settings, &request)?]
        }
        None => Vec::new(),
    };
    // The default top grasp and the guarded approach keep the closing fingers off the ground:
    // measured on a second instance of the hand closing in free air.
    let closing_sweep = match &object {
        Some(_) => Some(ClosingSweep::measure(
            request.create()?,
            args.sim.rolling_joints,
            &sim,
        )?),
        _ => None,
    };
    let report = run_trial(TrialSetup {
        hand: request.create()?,
        object,
        grasp_pose,
        closing_sweep,
        params,
        sim,
        rolling: args.sim.rolling_joints,
        log: args.log.clone(),
        sketch: args.svg.clone(),
        metadata,
    })?;
    Ok(report)
}

pub fn print_report(report: &TrialReport, json: bool) {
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
    if let Some(line) = force_line(&report.forces) {
        out!("  {line}");
    }
    if let Some(log) = &report.log {
        out!("  log {}", log.display());
    }
}

/// The trial's worst contact force against its quasi-static bound, flagged when unphysical.
fn force_line(forces: &competition::trial::ForceReport) -> Option<String> {
    let w = forces.worst.as_ref()?;
    let flag = if forces.unphysical {
        format!(
            "UNPHYSICAL: more than {} times what the actuators can hold",
            competition::trial::UNPHYSICAL_FORCE_RATIO
        )
    } else {
        "within what the actuators can hold".to_string()
    };
    Some(format!(
        "worst contact force {:.1} N on {} at t = {:.2} s, {:.2} times its quasi-static bound \
         {:.1} N: {flag}",
        w.force_n, w.link, w.time_s, w.ratio, w.bound_n
    ))
}
