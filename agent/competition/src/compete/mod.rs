//! Competition runs: a scene, a hand, a source of grasps, and the agent that plays the task.
//!
//! The agent drives a [`robot`]: motions of the moving base (minimum-jerk, speed-limited) and
//! hand commands, each phase logged as an event. What it does with the scene's objects is the
//! task's [`strategy`] ([`shelf`], [`balls`], [`single`]): for every object in the strategy's
//! order, its grasps filtered against the scenery, tried one after another until one lifts it;
//! then the object is delivered. A run ends when every object has been handled, the agent gives
//! up, or the scene's time limit passes; then the hand lets go, moves away, everything settles
//! for 1 s, and the scene is scored ([`crate::score`]).

mod balls;
mod drag;
mod pick_place;
mod push;
mod report;
mod robot;
mod shelf;
mod single;
mod strategy;

pub use report::{Handling, HandlingCounts, ObjectOutcome, RunReport};

use grasp_geometry::PosedShape;
use std::path::PathBuf;
use std::time::Instant;

use grasp_geometry::ObjectModel;
use grasp_sim::hand::model::{HandModel, RollingJoints};
use grasp_sim::hand::runtime::HandRuntime;
use grasp_sim::simulation::{SimFault, Simulation};
use grasp_sim::world::SimConfig;
use hand_api::HandEmulator;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::compete::report::ObjectProgress;
use crate::compete::robot::{Robot, Stop};
use crate::compete::strategy::{for_task, play};
use crate::error::{CompetitionError, Result};
use crate::grasps::{GraspFilter, GraspSource};
use crate::hand_shapes::{ClosingSweep, add_hull_points, at_rest, shapes_in_grasp_frame};
use crate::recorder::Recorder;
use crate::scene::{SceneInstance, Task, overlap};
use crate::score::{FinalState, score};
use crate::trial::Approach;
use crate::world_setup::{WorldContents, build_world};
use trial_log::MetadataRecord;

/// What `agent compete` and `agent compare` say when `--push-leftovers` is given for scenes
/// without a shelf, where it does nothing.
pub const PUSH_WITHOUT_SHELF: &str =
    "warning: --push-leftovers is only used in scenes with a shelf";

/// Settings of a run.
#[derive(Clone, Debug, Serialize)]
pub struct RunParams {
    pub seed: u64,
    /// Base speed limits.
    pub linear_speed: f64,
    pub angular_speed: f64,
    /// Grasps tried per object before giving up on it.
    pub attempts_per_object: usize,
    /// Height at which objects are carried, m.
    pub carry_height: f64,
    /// Distance the hand approaches from, along its approach axis, for the scenery filter, m.
    pub approach_distance: f64,
    /// Shelf task: once every object has had its grasp attempts, push each one still on the
    /// shelf off its open side toward the box with the hand, open or closed ([`push_off`]).
    pub push_leftovers: bool,
    /// How the hand reaches a grasp before it closes, as in the trial.
    pub approach: Approach,
}

impl Default for RunParams {
    fn default() -> Self {
        RunParams {
            seed: 0,
            linear_speed: 0.25,
            angular_speed: 1.5,
            attempts_per_object: 3,
            carry_height: 0.55,
            approach_distance: 0.1,
            push_leftovers: false,
            approach: Approach::default(),
        }
    }
}

/// Everything a run needs.
pub struct RunSetup<'a> {
    pub scene: SceneInstance,
    pub hand: Box<dyn HandEmulator>,
    pub grasps: &'a mut dyn GraspSource,
    pub params: RunParams,
    pub sim: SimConfig,
    pub rolling: RollingJoints,
    pub log: Option<PathBuf>,
    /// The hand closed ([`closed_hand_shapes`]), for pushing the shelf's leftovers with a fist
    /// where the open hand finds no room; `None`: open only.
    pub closed_hand: Option<Vec<PosedShape>>,
    /// Where the hand's shapes pass while it closes in free air ([`ClosingSweep::measure`]),
    /// for the guarded approach; `None`: the open hand only.
    pub closing_sweep: Option<ClosingSweep>,
    /// Metadata records for the log after its `trial` record (the command's `run` record).
    pub metadata: Vec<MetadataRecord>,
}

/// Plays one run of a scene.
pub fn run_competition(setup: RunSetup<'_>) -> Result<RunReport> {
    let RunSetup {
        scene,
        hand: emulator,
        grasps,
        params,
        sim: sim_config,
        rolling,
        log,
        closed_hand,
        closing_sweep,
        metadata,
    } = setup;
    let started = Instant::now();
    let model = HandModel::from_description_with(emulator.description(), rolling)?;
    let hand_name = model.description.name.clone();
    // Home: over the origin, the grasp frame pointing down, high above the boxes.
    let home_grasp = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, params.carry_height + 0.1),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let home = home_grasp * model.grasp_frame.inverse();
    let open_hand = shapes_in_grasp_frame(&model.grasp_frame, at_rest(&model.bodies));
    if let Some(o) = (scene.objects.iter())
        .find(|o| overlap(&open_hand, &home_grasp, &o.model.collision, &o.pose))
    {
        return Err(CompetitionError::Model {
            file: scene.source.clone(),
            element: if scene.file.balls.is_some() {
                "balls"
            } else {
                "objects"
            }
            .to_string(),
            reason: format!(
                "{} overlaps the hand where it starts, {:.2} m above the origin (fewer of them, or lower)",
                o.model.name, home_grasp.translation.z
            ),
        });
    }
    let placed: Vec<_> = scene.objects.iter().map(|o| (&o.model, o.pose)).collect();
    let mut world = build_world(
        &sim_config,
        home,
        WorldContents {
            ground_friction: Some(scene.file.ground.friction),
            scenery: &scene.scenery,
            objects: &placed,
        },
    )?;
    let strategy = for_task(scene.file.task);
    let filter = GraspFilter::new(
        &model,
        scene.environment(),
        params.approach_distance,
        scene.file.way_in(),
    );
    let palm = shapes_in_grasp_frame(&model.grasp_frame, at_rest(&model.bodies[..1]));
    let sweep = closing_sweep.unwrap_or_else(|| ClosingSweep::of_open_hand(&model));
    let object_hulls = (scene.objects.iter())
        .map(|o| {
            let mut points = Vec::new();
            add_hull_points(&mut points, &o.model.collision);
            points
        })
        .collect();
    let open = model.description.open_command.clone();
    let closed = model.description.command_at(1.0);
    let grasp_frame = model.grasp_frame;
    let runtime = HandRuntime::new(model, emulator, &mut world)?;
    let mut sim = Simulation::new(world);
    sim.hand = Some(runtime);
    let recorder = match &log {
        Some(path) => {
            let meta = vec![
                ("scene".to_string(), scene.file.name.clone()),
                ("scene_source".to_string(), scene.source.clone()),
                ("hand".to_string(), hand_name.clone()),
                ("grasps".to_string(), grasps.name()),
                ("seed".to_string(), params.seed.to_string()),
                (
                    "agent_version".to_string(),
                    env!("CARGO_PKG_VERSION").to_string(),
                ),
                (
                    "run_params".to_string(),
                    serde_json::to_string(&params).expect("serialisable"),
                ),
            ];
            let mut r = Recorder::create(path, &meta, &metadata)?;
            let models: Vec<&ObjectModel> = scene.objects.iter().map(|o| &o.model).collect();
            r.scene(&sim, &models)?;
            Some(r)
        }
        None => None,
    };
    let mut robot = Robot {
        sim,
        recorder,
        time_limit: scene.file.time_limit,
        params: &params,
        grasp_frame,
        open,
        closed,
        filter,
        palm,
        closed_hand,
        sweep,
        object_hulls,
    };
    let n = scene.objects.len();
    let mut progress = vec![ObjectProgress::default(); n];

    // Let the objects settle before acting, then play until done, stopped or out of time.
    let settled = robot.hold(0.5);
    let rest_heights: Vec<f64> = (0..n).map(|i| robot.object_centre(i).z).collect();
    let stop = match settled {
        Err(stop) => Some(stop),
        Ok(()) => play(strategy.as_ref(), &mut robot, &scene, grasps, &mut progress).err(),
    };
    let (unstable, failure) = match stop {
        Some(Stop::Fault(SimFault::Unstable { time, reason })) => (
            true,
            Some(format!("physics unstable at t = {time:.3} s: {reason}")),
        ),
        Some(Stop::Fault(SimFault::Hand(fault))) => return Err(CompetitionError::from(fault)),
        Some(Stop::Agent(e)) => return Err(e),
        Some(Stop::TimeLimit) | None => (false, None),
    };
    // Lifting is scored while the object is held; everything else once the hand has let go,
    // moved up and away and everything has settled. (The time limit ends the agent's turn, not
    // the settling.)
    if !unstable && scene.file.task != Task::Lift {
        robot.set_closure(false);
        robot.time_limit = f64::INFINITY;
        let up = Isometry3::translation(0.0, 0.0, 0.15) * *robot.sim.world.wrist();
        let _ = robot
            .hold(0.8)
            .and_then(|()| robot.move_wrist(up))
            .and_then(|()| robot.hold(1.0));
    }
    let hand_contacts: Vec<bool> = (0..n)
        .map(|i| {
            let h = robot.sim.world.objects[i].handle;
            robot.sim.hand.as_ref().is_some_and(|hand| {
                hand.physics.contacts().iter().any(|c| {
                    robot
                        .sim
                        .world
                        .physics
                        .colliders
                        .get(c.contact.other)
                        .and_then(|k| k.parent())
                        == Some(h)
                })
            })
        })
        .collect();
    let finals: Vec<FinalState> = (0..n)
        .map(|i| FinalState {
            name: scene.objects[i].model.name.clone(),
            centre: robot.object_centre(i),
            touches_hand: hand_contacts[i],
            rest_height: rest_heights[i],
        })
        .collect();
    let scores = score(&scene, &finals);
    let total: f64 = scores.iter().map(|s| s.points).sum();
    let objects: Vec<ObjectOutcome> = scores
        .into_iter()
        .zip(progress)
        .map(|(score, p)| ObjectOutcome {
            score,
            attempts: p.attempts,
            time_to_grasp_s: p.grasped_at,
            handling: p.handling,
        })
        .collect();
    let sim_time = robot.time();
    let wall = started.elapsed().as_secs_f64();
    let mut report = RunReport {
        scene: scene.file.name.clone(),
        task: scene.file.task,
        hand: hand_name,
        grasps: grasps.name(),
        seed: params.seed,
        score: total,
        objects,
        removed: scene.removed.clone(),
        sim_time_s: sim_time,
        wall_time_s: wall,
        rtf: sim_time / wall.max(1e-9),
        unstable,
        failure,
        log: None,
    };
    if let Some(r) = robot.recorder.take() {
        let json = serde_json::to_value(&report).expect("serialisable");
        report.log = Some(r.finish(sim_time, &json)?);
    }
    Ok(report)
}
