//! The scored grasp trial of the paper's database procedure: the hand placed at a grasp pose,
//! close, lift 0.2 m over 1 s, hold, and score by how far the object's centre of mass rose.
//!
//! Phases (simulated time):
//! 1. **settle** (0.3 s): the hand open and still, the object comes to rest on the ground
//!    (with no object there is no ground either: the hand closes in the air);
//! 2. **close**: the closing command; the phase ends when the hand has settled (every joint
//!    slower than 0.05 rad/s and the actuators at their reference for 0.1 s), after at least
//!    0.5 s and at most 3 s;
//! 3. **lift**: the wrist rises 0.2 m along the world z axis over 1 s (a minimum-jerk profile);
//! 4. **hold** (0.5 s);
//!
//! With `--approach guarded` the hand moves on from the grasp pose along its grasp frame's z
//! after settling, until it presses on something, and closes there.
//!
//! success: the object's centre of mass rose by more than the threshold (0.1 m), it did not
//! rise more than [`MAX_RISE_BEYOND_WRIST`] beyond the wrist's rise, and the physics stayed
//! stable; [`GraspOutcome`] names each way a trial fails.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use grasp_geometry::ObjectModel;
use hand_api::HandEmulator;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::error::{CompetitionError, Result};
use crate::grasps::narrowest_heading;
use crate::hand_shapes::ClosingSweep;
use crate::recorder::Recorder;
use grasp_sim::convert::pose_to_xyzrpy;
use grasp_sim::hand::model::{HandModel, RollingJoints};
use grasp_sim::hand::runtime::HandRuntime;
use grasp_sim::simulation::{SimFault, Simulation};
use grasp_sim::world::SimConfig;
use trial_log::MetadataRecord;

use crate::world_setup::{WorldContents, build_world};

mod approach;
mod fit;
mod forces;
mod outcome;
mod phases;
mod trace;

pub use approach::{
    Approach, ApproachStop, GUARDED_SPEED, GUARDED_TRAVEL, SUPPORT_CLEARANCE, guarded_travel,
};
pub(crate) use approach::{GuardedMover, guarded_move};
pub use fit::{Fit, check_fit};
pub use forces::{
    ActuatorEffort, ForceReport, LinkForce, UNPHYSICAL_FORCE_RATIO, WorstForce, joint_force_bound,
    joint_holding,
};
pub use outcome::{GraspOutcome, OutcomeEvidence, PUSHED_AWAY_SHIFT};
pub(crate) use phases::Stop;
use phases::{PhaseRecord, run_phases};
pub use trace::TrialTrace;

/// The rise of the object's centre of mass that makes a trial a success by default (the
/// paper's database procedure), m.
pub const SUCCESS_RISE: f64 = 0.1;

/// The most the object may rise beyond the wrist's rise over lift and hold (from where it was
/// at the end of closing) in a trial that counts as a success, m: an object that rises further
/// was squeezed out of the fingers, not carried by them.
pub const MAX_RISE_BEYOND_WRIST: f64 = 0.01;

/// Settings of the scored procedure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrialParams {
    /// Hand closure in [0, 1]: the command is `open + closure (closed − open)`.
    pub closure: f64,
    pub settle_time: f64,
    pub close_min_time: f64,
    pub close_max_time: f64,
    pub lift_height: f64,
    pub lift_time: f64,
    pub hold_time: f64,
    /// Rise of the object's centre of mass that counts as a successful grasp, m.
    pub success_rise: f64,
    /// Recorded with the result and handed to anything random in the trial (there is nothing
    /// random in the lift procedure itself).
    pub seed: u64,
    /// Ground friction (the competition's plane: 0.5).
    pub ground_friction: f64,
    /// How the hand reaches the grasp pose before closing.
    pub approach: Approach,
}

impl Default for TrialParams {
    fn default() -> Self {
        TrialParams {
            closure: 1.0,
            settle_time: 0.3,
            close_min_time: 0.5,
            close_max_time: 3.0,
            lift_height: 0.2,
            lift_time: 1.0,
            hold_time: 0.5,
            success_rise: SUCCESS_RISE,
            seed: 0,
            ground_friction: 0.5,
            approach: Approach::default(),
        }
    }
}

impl TrialParams {
    pub fn validate(&self) -> Result<()> {
        let checks = [
            (
                "closure",
                self.closure,
                (0.0..=1.0).contains(&self.closure),
                "from 0 to 1",
            ),
            (
                "settle time",
                self.settle_time,
                self.settle_time >= 0.0,
                "at least 0 s",
            ),
            (
                "close time",
                self.close_max_time,
                self.close_max_time >= self.close_min_time && self.close_min_time >= 0.0,
                "at least the minimum close time",
            ),
            (
                "lift height",
                self.lift_height,
                self.lift_height.is_finite(),
                "finite",
            ),
            (
                "lift time",
                self.lift_time,
                self.lift_time > 0.0,
                "positive",
            ),
            (
                "hold time",
                self.hold_time,
                self.hold_time >= 0.0,
                "at least 0 s",
            ),
            (
                "success threshold",
                self.success_rise,
                self.success_rise > 0.0 && self.success_rise <= self.lift_height,
                "a rise above 0, at most the lift height, m",
            ),
            (
                "ground friction",
                self.ground_friction,
                self.ground_friction >= 0.0,
                "at least 0",
            ),
        ];
        for (what, value, ok, valid) in checks {
            if !(ok && value.is_finite()) {
                return Err(CompetitionError::invalid(
                    what,
                    format!("{value} is out of range: must be {valid}"),
                ));
            }
        }
        Ok(())
    }
}

/// The result of one trial, as `agent trial --json` prints it.
#[derive(Clone, Debug, Serialize)]
pub struct TrialReport {
    /// The grasp lifted the object ([`GraspOutcome::Lifted`]).
    pub success: bool,
    /// What became of the grasp, by the rules of [`GraspOutcome`].
    pub outcome: GraspOutcome,
    /// Rise of the object's centre of mass between the end of settling and the end, m.
    pub object_dz: f64,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    /// Real-time factor: simulated seconds per wall-clock second.
    pub rtf: f64,
    /// Joint positions at the end, rad (or m), by joint name.
    pub joint_positions: BTreeMap<String, f64>,
    /// Tendon force of each actuator at the end.
    pub tendon_force: Vec<f64>,
    /// The physics failed (NaN, runaway velocity, deep penetration).
    pub unstable: bool,
    /// Why the trial failed, when it did.
    pub failure: Option<String>,
    pub hand: String,
    pub object: Option<String>,
    pub seed: u64,
    /// The grasp frame's world pose at the start: x, y, z, roll, pitch, yaw.
    pub grasp_pose: [f64; 6],
    pub closure: f64,
    /// Duration of the closing phase, s.
    pub close_time_s: f64,
    /// What the object and the hand did in each phase, to tell failures apart.
    pub trace: TrialTrace,
    /// The peak contact force on each hand link against its quasi-static bound from the
    /// actuators, and the actuators' effort, over the whole trial.
    pub forces: ForceReport,
    pub log: Option<PathBuf>,
}

/// Everything one trial needs.
pub struct TrialSetup {
    pub hand: Box<dyn HandEmulator>,
    pub object: Option<ObjectModel>,
    /// World pose of the hand's grasp frame; `None`: [`default_top_grasp`].
    pub grasp_pose: Option<Isometry3<f64>>,
    /// Where the hand's shapes pass while it closes in free air ([`ClosingSweep::measure`]),
    /// for the default top grasp; `None`: the open hand's reach only.
    pub closing_sweep: Option<ClosingSweep>,
    pub params: TrialParams,
    pub sim: SimConfig,
    /// How rolling-contact joints are simulated.
    pub rolling: RollingJoints,
    pub log: Option<PathBuf>,
    /// Write a drawing of the grasp (at the end of closing) to this SVG file.
    pub sketch: Option<PathBuf>,
    /// Metadata records for the log after its `trial` record (the command's `run` record).
    pub metadata: Vec<MetadataRecord>,
}

/// Where the object's model frame goes: centred on the world z axis, resting on the ground
/// (its lowest point 1 mm above it, so it settles without an initial overlap).
pub fn object_rest_pose(object: &ObjectModel) -> Isometry3<f64> {
    let aabb = object.aabb().expect("a validated object has geometry");
    let c = aabb.center();
    Isometry3::translation(-c.x, -c.y, -aabb.mins.z + 0.001)
}

/// A top grasp: the grasp frame's z axis pointing down, its origin 5 mm above the top of the
/// object's bounding box (the paper's palm offset), x along the world x axis turned about the
/// vertical so that the hand closes across the object's narrowest width
/// ([`narrowest_heading`]); raised if the hand, which reaches `reach` beyond its grasp frame
/// open or while it closes (long fingers along the approach), would touch the ground.
pub fn default_top_grasp(object: Option<&ObjectModel>, reach: f64) -> Isometry3<f64> {
    // The object rests 1 mm above the ground (see `object_rest_pose`).
    let top = match object {
        Some(o) => {
            let aabb = o.aabb().expect("a validated object has geometry");
            aabb.maxs.z - aabb.mins.z + 0.001
        }
        None => 0.1,
    };
    let height = top_grasp_height(0.001, top, reach);
    // z down, x along world x (a rotation of π about x), turned to close across the object's
    // narrowest width.
    let turn = object.map_or(0.0, |o| narrowest_heading(o, &object_rest_pose(o)));
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, height),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

/// The height of a top grasp's frame over an object spanning `bottom..top` in z: the palm 5 mm
/// above the top, or higher if the hand reaches `reach` below its grasp frame, so that the
/// fingertips stay 4 mm above the object's support.
pub fn top_grasp_height(bottom: f64, top: f64, reach: f64) -> f64 {
    (top + 0.005).max(bottom + reach + 0.004)
}

/// Runs the scored procedure. A hand fault (a plugin error, panic or non-finite output) or a
/// log that cannot be written ends the trial with an error; unstable physics ends it as a failed
/// trial.
pub fn run_trial(setup: TrialSetup) -> Result<TrialReport> {
    let TrialSetup {
        hand: emulator,
        object,
        grasp_pose,
        closing_sweep,
        params,
        sim: sim_config,
        rolling,
        log,
        sketch,
        metadata,
    } = setup;
    params.validate()?;
    let started = Instant::now();
    let model = HandModel::from_description_with(emulator.description(), rolling)?;
    let hand_name = model.description.name.clone();
    let reach =
        (model.reach_along_approach()).max(closing_sweep.as_ref().map_or(0.0, ClosingSweep::reach));
    let grasp = grasp_pose.unwrap_or_else(|| default_top_grasp(object.as_ref(), reach));
    let fit = match &object {
        Some(o) => check_fit(&model, o, &object_rest_pose(o), &grasp),
        None => Fit::Fits { back_off: 0.0 },
    };
    let (grasp, back_off) = match fit {
        Fit::Fits { back_off } => (grasp * Translation3::new(0.0, 0.0, -back_off), back_off),
        Fit::DoesNotFit { .. } => (grasp, 0.0),
    };
    let sweep = closing_sweep.unwrap_or_else(|| ClosingSweep::of_open_hand(&model));
    // The object rests on the ground, at height 0.
    let support = object.as_ref().map(|_| 0.0);
    let start_wrist = grasp * model.grasp_frame.inverse();
    // With no object the hand closes in the air: no ground either, or fingers that sweep below
    // their open reach (the Robotiq-like ones) would close on it.
    let placed: Vec<_> = object.iter().map(|o| (o, object_rest_pose(o))).collect();
    let mut world = build_world(
        &sim_config,
        start_wrist,
        WorldContents {
            ground_friction: object.as_ref().map(|_| params.ground_friction),
            objects: &placed,
            ..WorldContents::default()
        },
    )?;
    let hand = HandRuntime::new(model, emulator, &mut world)?;
    let open = hand.model.description.open_command.clone();
    let close = hand.model.description.command_at(params.closure);
    let mut sim = Simulation::new(world);
    sim.hand = Some(hand);

    let mut recorder = match &log {
        Some(path) => {
            let meta = vec![
                ("hand".to_string(), hand_name.clone()),
                (
                    "object".to_string(),
                    object
                        .as_ref()
                        .map(|o| o.name.clone())
                        .unwrap_or_else(|| "none".into()),
                ),
                ("seed".to_string(), params.seed.to_string()),
                (
                    "agent_version".to_string(),
                    env!("CARGO_PKG_VERSION").to_string(),
                ),
                (
                    "trial_params".to_string(),
                    serde_json::to_string(&params).expect("serialisable"),
                ),
                (
                    "grasp_pose".to_string(),
                    format!("{:?}", pose_to_xyzrpy(&grasp)),
                ),
                (
                    "rolling_joints".to_string(),
                    format!("{rolling:?}").to_lowercase(),
                ),
                (
                    "sim_config".to_string(),
                    format!(
                        "substep {} s, control step {} s, solver iterations {}, contact frequency {} Hz, length unit {} m, gravity {} m/s²",
                        sim_config.substep,
                        sim_config.control_step,
                        sim_config.solver_iterations,
                        sim_config.contact_frequency,
                        sim_config.length_unit,
                        sim_config.gravity
                    ),
                ),
            ];
            let mut r = Recorder::create(path, &meta, &metadata)?;
            let objects: Vec<&ObjectModel> = object.iter().collect();
            r.scene(&sim, &objects)?;
            r.control_step(&sim)?;
            Some(r)
        }
        None => None,
    };

    let mut record = PhaseRecord {
        forces: Some(forces::ForceMeter::new(
            &sim.hand.as_ref().expect("hand").model,
        )),
        ..PhaseRecord::default()
    };
    record.trace.fit_back_off = back_off;
    let fits = matches!(fit, Fit::Fits { .. });
    // A hand that does not fit makes no approach.
    let result = if fits {
        run_phases(
            &mut sim,
            &params,
            (&open, &close),
            &mut recorder,
            sketch.is_some(),
            (&sweep, support),
            &mut record,
        )
    } else {
        Ok(())
    };
    if sketch.is_some() && record.sketch.is_none() {
        // Stopped before the end of closing (unstable physics): drawn as it stopped.
        record.sketch = Some(
            sim.sketch(&format!(
                "{} when the trial stopped, t = {:.3} s",
                sim.hand.as_ref().expect("hand").name(),
                sim.world.time()
            ))
            .render(),
        );
    }
    if let (Some(path), Some(svg)) = (&sketch, &record.sketch) {
        std::fs::write(path, svg).map_err(|e| CompetitionError::Io {
            path: path.clone(),
            source: e,
        })?;
    }
    let (unstable, failure) = match result {
        // The phases have no time limit and never return `Stop::TimeLimit`.
        Ok(()) | Err(Stop::TimeLimit) => (false, None),
        Err(Stop::Fault(SimFault::Unstable { time, reason })) => (
            true,
            Some(format!("physics unstable at t = {time:.3} s: {reason}")),
        ),
        Err(Stop::Fault(SimFault::Hand(fault))) => {
            let error = CompetitionError::from(fault);
            if let Some(r) = recorder.take() {
                let t = sim.world.time();
                let _ = r.finish(
                    t,
                    &serde_json::json!({ "success": false, "error": error.to_string() }),
                );
            }
            return Err(error);
        }
        Err(Stop::Agent(e)) => return Err(e),
    };
    let object_dz = match (record.rest_com, sim.world.objects.is_empty()) {
        (Some(rest), false) => sim.world.object_com(0).z - rest.z,
        _ => 0.0,
    };
    let outcome = GraspOutcome::classify(&OutcomeEvidence {
        unstable,
        has_object: object.is_some(),
        fits,
        object_dz,
        success_rise: params.success_rise,
        trace: &record.trace,
    });
    let success = outcome == GraspOutcome::Lifted;
    let failure = failure.or_else(|| match outcome {
        GraspOutcome::Lifted => None,
        GraspOutcome::NoObject => Some("no object".into()),
        GraspOutcome::DoesNotFit => fit.message(),
        GraspOutcome::SqueezedOut => Some(format!(
            "the object rose {:.3} m beyond the wrist's rise, more than {:.3} m: squeezed out \
             of the fingers, not held",
            record.trace.max_rise_beyond_wrist, MAX_RISE_BEYOND_WRIST
        )),
        _ => Some(format!(
            "the object rose {:.3} m, less than the {:.3} m threshold ({outcome})",
            object_dz, params.success_rise
        )),
    });
    let hand = sim.hand.as_ref().expect("the hand is in the simulation");
    let sim_time = sim.world.time();
    let wall = started.elapsed().as_secs_f64();
    let report = TrialReport {
        success,
        outcome,
        object_dz,
        sim_time_s: sim_time,
        wall_time_s: wall,
        rtf: sim_time / wall.max(1e-9),
        joint_positions: hand
            .model
            .description
            .joints
            .iter()
            .zip(&hand.q)
            .map(|(j, q)| (j.name.clone(), *q))
            .collect(),
        tendon_force: hand.outputs.tendon_force.clone(),
        unstable,
        failure,
        hand: hand_name,
        object: object.as_ref().map(|o| o.name.clone()),
        seed: params.seed,
        grasp_pose: pose_to_xyzrpy(&grasp),
        closure: params.closure,
        close_time_s: record.close_time,
        trace: record.trace,
        forces: (record.forces.as_ref())
            .map(|m| m.report(&hand.model))
            .unwrap_or_default(),
        log: None,
    };
    let report = match recorder {
        Some(r) => {
            let json = serde_json::to_value(&report).expect("serialisable");
            let path = r.finish(sim_time, &json)?;
            TrialReport {
                log: Some(path),
                ..report
            }
        }
        None => report,
    };
    Ok(report)
}
