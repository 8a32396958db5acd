//! Competition runs: a scene, a hand, a source of grasps, and the agent that plays the task.
//!
//! The agent is a sequence of motions of the moving base (minimum-jerk, speed-limited) and hand
//! commands, each phase logged as an event. For the shelf (paper section 7.2): for every object,
//! take its grasps (filtered against the scenery), turn the hand to the grasp orientation in
//! front of the shelf, raised, approach linearly into the shelf, lower, grasp, lift, retract,
//! carry the object over the box, shake, open; retry with the next grasp if the object did not
//! come along. For the balls: for every ball, from the top layer down, grasp it from above, lift
//! it over the wall, carry it over the second box, open. A run ends when every object has been
//! handled, the agent gives up, or the scene's time limit passes; then the hand lets go, moves
//! away, everything settles for 1 s, and the scene is scored.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::path::PathBuf;
use std::time::Instant;

use grasp_geometry::{CollisionShape, ObjectModel};
use hand_api::HandEmulator;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::error::{AgentError, Result};
use crate::hand_model::{HandModel, RollingJoints};
use crate::hand_runtime::{HandRuntime, Settling};
use crate::recorder::Recorder;
use crate::scene::{SceneInstance, SceneryPart, Task};
use crate::score::{ObjectScore, Placement, score};
use crate::simulation::{SimFault, Simulation};
use crate::trial::{default_top_grasp, top_grasp_height};
use crate::world::{SimConfig, SimWorld};

/// Where grasps come from: a planner, the grasp database, or the built-in top grasp.
pub trait GraspSource {
    fn name(&self) -> String;
    /// World poses of the hand's grasp frame for `object` at `pose`, best first.
    fn grasps(
        &mut self,
        object: &ObjectModel,
        pose: &Isometry3<f64>,
    ) -> Result<Vec<Isometry3<f64>>>;
}

/// Grasps from a planner plugin, planned for the object where it is now.
pub struct PlannerGrasps {
    pub planner: crate::plugin_host::PluginPlanner,
    pub name: String,
    pub hand: HandModel,
    pub params: serde_json::Map<String, serde_json::Value>,
    pub seed: u64,
    /// Preferred approach direction in the world (down for objects on the ground).
    pub approach: Vector3<f64>,
}

impl GraspSource for PlannerGrasps {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn grasps(
        &mut self,
        object: &ObjectModel,
        pose: &Isometry3<f64>,
    ) -> Result<Vec<Isometry3<f64>>> {
        let plan = crate::planning::plan_toward(
            &mut self.planner,
            &self.name,
            &self.hand,
            object,
            *pose,
            self.approach,
            self.params.clone(),
            self.seed,
        )?;
        Ok(plan.ranked_world_poses())
    }
}

/// How far [`TopGrasp`] shifts its grasps off the object's centre, m, when the centred ones
/// are blocked (an object a few centimetres from a shelf wall) or have failed.
const TOP_GRASP_SHIFTS: [f64; 3] = [0.015, 0.03, 0.045];

/// Top grasps over the object's bounding box, as the lift trial's default, at eight headings:
/// centred first, then, if `off_centre`, shifted horizontally by each of [`TOP_GRASP_SHIFTS`]
/// in the eight directions of the compass (the grasp filter keeps those clear of the scenery).
pub struct TopGrasp {
    /// How far the open hand reaches beyond its grasp frame.
    pub reach: f64,
    /// Whether to offer the shifted grasps: in the shelf, not for the balls, which an
    /// off-centre grasp from above pushes aside (with them the Robotiq-like hand's ball score
    /// over seeds 1-5 fell from +3.0 to +0.9).
    pub off_centre: bool,
}

impl GraspSource for TopGrasp {
    fn name(&self) -> String {
        "top".into()
    }

    fn grasps(
        &mut self,
        object: &ObjectModel,
        pose: &Isometry3<f64>,
    ) -> Result<Vec<Isometry3<f64>>> {
        let aabb = world_aabb(object, pose);
        let local = default_top_grasp(None, 0.0);
        // Over the object's centre, as the lift trial's default grasp.
        let z = top_grasp_height(aabb.0.z, aabb.1.z, self.reach);
        let centre = (aabb.0 + aabb.1) / 2.0;
        // Headings about the vertical for the scenery filter to choose from: the four square to
        // the object's own heading (a box's faces) first, then the four diagonals.
        let x = pose.rotation * Vector3::x();
        let heading = x.y.atan2(x.x);
        let headings = [
            0.0,
            PI,
            FRAC_PI_2,
            -FRAC_PI_2,
            FRAC_PI_4,
            -FRAC_PI_4,
            3.0 * FRAC_PI_4,
            -3.0 * FRAC_PI_4,
        ];
        let shifts: &[f64] = if self.off_centre {
            &TOP_GRASP_SHIFTS
        } else {
            &[]
        };
        let offsets: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
            .chain(shifts.iter().flat_map(|&d| {
                [
                    (d, 0.0),
                    (-d, 0.0),
                    (0.0, d),
                    (0.0, -d),
                    (d, d),
                    (d, -d),
                    (-d, d),
                    (-d, -d),
                ]
            }))
            .collect();
        Ok(offsets
            .iter()
            .flat_map(|&(dx, dy)| {
                headings.iter().map(move |&yaw| {
                    Isometry3::from_parts(
                        Translation3::new(centre.x + dx, centre.y + dy, z),
                        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), heading + yaw)
                            * local.rotation,
                    )
                })
            })
            .collect())
    }
}

/// The world-frame bounding box of an object at a pose.
pub fn world_aabb(object: &ObjectModel, pose: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let (mut lo, mut hi) = (Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN));
    for v in &object.visual.vertices {
        let p = (pose * v).coords;
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    (lo, hi)
}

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
        }
    }
}

/// What happened to one object.
#[derive(Clone, Debug, Serialize)]
pub struct ObjectOutcome {
    #[serde(flatten)]
    pub score: ObjectScore,
    pub attempts: usize,
    /// Simulated time from the first attempt's start to the object leaving its support, s.
    pub time_to_grasp_s: Option<f64>,
    /// How the agent's turn with the object ended.
    pub handling: Handling,
}

/// How the agent's turn with an object ended (where the object came to rest is the score's
/// `placement`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Handling {
    /// The run ended (time limit, unstable physics) before the object's turn or during it.
    #[default]
    NotReached,
    /// It had left where it started (knocked off the shelf, rolled out of the box) by its turn.
    LeftStart,
    /// No grasp (or no further grasp) was usable where it lay: every candidate's open hand hit
    /// the scenery or came from below.
    NoUsableGrasp,
    /// Every attempt closed the hand on it without lifting it.
    NotLifted,
    /// A failed attempt moved it more than 15 cm, and the agent gave up on it.
    MovedAway,
    /// Lifted and carried to the destination (or, in the lift task, held up).
    Lifted,
}

/// How many objects' turns ended each way ([`Handling`]), for summaries of many runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct HandlingCounts {
    pub lifted: usize,
    pub not_lifted: usize,
    pub moved_away: usize,
    pub no_usable_grasp: usize,
    pub left_start: usize,
    pub not_reached: usize,
}

impl HandlingCounts {
    pub fn of(handlings: impl IntoIterator<Item = Handling>) -> Self {
        let mut counts = HandlingCounts::default();
        for h in handlings {
            *match h {
                Handling::Lifted => &mut counts.lifted,
                Handling::NotLifted => &mut counts.not_lifted,
                Handling::MovedAway => &mut counts.moved_away,
                Handling::NoUsableGrasp => &mut counts.no_usable_grasp,
                Handling::LeftStart => &mut counts.left_start,
                Handling::NotReached => &mut counts.not_reached,
            } += 1;
        }
        counts
    }

    /// The counts in field order (the order of `compare.csv`'s last columns).
    pub fn values(&self) -> [usize; 6] {
        [
            self.lifted,
            self.not_lifted,
            self.moved_away,
            self.no_usable_grasp,
            self.left_start,
            self.not_reached,
        ]
    }

    pub fn sum(&self, other: &HandlingCounts) -> HandlingCounts {
        HandlingCounts {
            lifted: self.lifted + other.lifted,
            not_lifted: self.not_lifted + other.not_lifted,
            moved_away: self.moved_away + other.moved_away,
            no_usable_grasp: self.no_usable_grasp + other.no_usable_grasp,
            left_start: self.left_start + other.left_start,
            not_reached: self.not_reached + other.not_reached,
        }
    }
}

/// What the agent has done with one object so far.
#[derive(Clone, Debug, Default)]
struct ObjectProgress {
    attempts: usize,
    /// Simulated time from the first attempt's start to the lift, s.
    grasped_at: Option<f64>,
    handling: Handling,
}

/// The result of one run, as `agent compete --json` prints it.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    pub scene: String,
    pub task: Task,
    pub hand: String,
    pub grasps: String,
    pub seed: u64,
    pub score: f64,
    pub objects: Vec<ObjectOutcome>,
    /// Objects the seeded placement had to remove (they kept colliding).
    pub removed: Vec<String>,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    pub rtf: f64,
    pub unstable: bool,
    pub failure: Option<String>,
    pub log: Option<PathBuf>,
}

/// Why the agent stopped acting.
enum Stop {
    TimeLimit,
    Fault(SimFault),
    Agent(AgentError),
}

impl From<SimFault> for Stop {
    fn from(e: SimFault) -> Self {
        Stop::Fault(e)
    }
}

impl From<AgentError> for Stop {
    fn from(e: AgentError) -> Self {
        Stop::Agent(e)
    }
}

/// The agent's body: the simulation and the moving base it drives.
struct Agent<'a> {
    sim: Simulation,
    recorder: Option<Recorder>,
    time_limit: f64,
    params: &'a RunParams,
    grasp_frame: Isometry3<f64>,
    open: Vec<f64>,
    closed: Vec<f64>,
    /// Which grasps the hand can use in this scene.
    filter: GraspFilter,
}

fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

impl Agent<'_> {
    fn time(&self) -> f64 {
        self.sim.world.time()
    }

    fn event(&mut self, name: &str, message: &str) -> std::result::Result<(), Stop> {
        let t = self.time();
        tracing::debug!("t = {t:.2} s: {name} {message}");
        if let Some(r) = self.recorder.as_mut() {
            r.event(t, name, message)?;
        }
        Ok(())
    }

    fn run_for(
        &mut self,
        duration: f64,
        wrist_at: &dyn Fn(f64) -> Isometry3<f64>,
    ) -> std::result::Result<(), Stop> {
        let until = (self.time() + duration).min(self.time_limit);
        let recorder = &mut self.recorder;
        self.sim.run_until(until, wrist_at, &mut |sim| {
            if let Some(r) = recorder.as_mut() {
                r.control_step(sim).map_err(|e| SimFault::Unstable {
                    time: sim.world.time(),
                    reason: format!("log failure: {e}"),
                })?;
            }
            Ok(())
        })?;
        if self.time() >= self.time_limit - 1e-9 {
            return Err(Stop::TimeLimit);
        }
        Ok(())
    }

    /// Moves the wrist to `target` on a minimum-jerk path within the speed limits.
    fn move_wrist(&mut self, target: Isometry3<f64>) -> std::result::Result<(), Stop> {
        let (duration, path) = self.wrist_path(target);
        self.run_for(duration, &path)
    }

    /// The minimum-jerk path from the wrist's pose now to `target`, and its duration.
    fn wrist_path(&self, target: Isometry3<f64>) -> (f64, impl Fn(f64) -> Isometry3<f64> + use<>) {
        let start = *self.sim.world.wrist();
        let distance = (target.translation.vector - start.translation.vector).norm();
        let angle = start.rotation.angle_to(&target.rotation);
        // A minimum-jerk move peaks at 5.8 d/T² acceleration: half a second at least keeps a
        // held object's inertial load near its weight.
        let duration = (distance / self.params.linear_speed)
            .max(angle / self.params.angular_speed)
            .max(0.5);
        let t0 = self.time();
        let path = move |t: f64| {
            let s = min_jerk((t - t0) / duration);
            let p = start.translation.vector.lerp(&target.translation.vector, s);
            let q = start.rotation.slerp(&target.rotation, s);
            Isometry3::from_parts(Translation3::from(p), q)
        };
        (duration, path)
    }

    /// Moves the hand so that its grasp frame reaches `grasp`.
    fn move_grasp_frame(&mut self, grasp: Isometry3<f64>) -> std::result::Result<(), Stop> {
        self.move_wrist(grasp * self.grasp_frame.inverse())
    }

    /// A guarded move: as [`Agent::move_grasp_frame`], but stops where the hand first touches
    /// something firmly (the arm of a real robot would stop on its wrist force sensor; a
    /// kinematic wrist would push on through). Returns whether it stopped on contact.
    fn approach_grasp_frame(&mut self, grasp: Isometry3<f64>) -> std::result::Result<bool, Stop> {
        let (duration, path) = self.wrist_path(grasp * self.grasp_frame.inverse());
        let end = self.time() + duration;
        let step = self.sim.world.config.control_step;
        while self.time() + 0.5 * step < end {
            self.run_for(step.min(end - self.time()), &path)?;
            if self.hand_pushes() {
                self.event("contact", "stopped the approach")?;
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Whether the hand presses on anything harder than a light touch.
    fn hand_pushes(&self) -> bool {
        let Some(hand) = self.sim.hand.as_ref() else {
            return false;
        };
        let contacts = hand.physics.contacts();
        let force: f64 = contacts.iter().map(|c| c.contact.force.norm()).sum();
        let depth = contacts.iter().map(|c| c.contact.depth).fold(0.0, f64::max);
        force > GUARD_FORCE || depth > GUARD_DEPTH
    }

    fn hold(&mut self, duration: f64) -> std::result::Result<(), Stop> {
        let wrist = *self.sim.world.wrist();
        self.run_for(duration, &move |_| wrist)
    }

    fn set_closure(&mut self, closed: bool) {
        let command = if closed {
            self.closed.clone()
        } else {
            self.open.clone()
        };
        self.sim.hand.as_mut().expect("hand").set_command(&command);
    }

    /// Closes the hand and holds still until it comes to rest (0.1 s at rest, after 0.5 s at
    /// least and 3 s at most, as in the lift trial).
    fn close_hand(&mut self) -> std::result::Result<(), Stop> {
        self.set_closure(true);
        let start = self.time();
        let wrist = *self.sim.world.wrist();
        let step = self.sim.world.config.control_step;
        let mut settling = Settling::new(self.sim.hand.as_ref().expect("hand"));
        loop {
            self.run_for(step, &move |_| wrist)?;
            let at_rest = settling.update(self.sim.hand.as_ref().expect("hand"), self.time());
            let elapsed = self.time() - start;
            if elapsed >= 3.0 - 1e-9 || (at_rest.is_some_and(|d| d >= 0.1) && elapsed >= 0.5) {
                return Ok(());
            }
        }
    }

    /// Shakes the wrist sideways (to shed an object stuck to the fingers).
    fn shake(&mut self) -> std::result::Result<(), Stop> {
        let wrist = *self.sim.world.wrist();
        let t0 = self.time();
        self.run_for(0.8, &move |t| {
            let offset = 0.02 * (2.0 * std::f64::consts::TAU * (t - t0) / 0.4).sin();
            Isometry3::translation(offset, 0.0, 0.0) * wrist
        })
    }

    /// The centre of mass of object `i` in the world.
    fn object_centre(&self, i: usize) -> Vector3<f64> {
        self.sim.world.object_com(i)
    }
}

/// Whether open-hand shapes (in the grasp frame) at `grasp` overlap any scenery part.
pub fn hand_overlaps(
    hand: &[(Isometry3<f64>, CollisionShape)],
    grasp: &Isometry3<f64>,
    scenery: &[SceneryPart],
) -> bool {
    use crate::colliders::shared_shape;
    use crate::convert::to_pose;
    hand.iter().any(|(local, shape)| {
        let Ok((a, ca)) = shared_shape(shape) else {
            return false;
        };
        let pa = to_pose(&(grasp * local * ca));
        scenery.iter().any(|part| {
            part.shapes.iter().any(|(pl, ps)| {
                let Ok((b, cb)) = shared_shape(ps) else {
                    return false;
                };
                rapier3d::parry::query::intersection_test(
                    &pa,
                    &*a,
                    &to_pose(&(part.pose * pl * cb)),
                    &*b,
                )
                .map_or(true, |i| i.intersecting)
            })
        })
    })
}

/// The open hand's collision shapes in its grasp frame.
pub fn open_hand_shapes(model: &HandModel) -> Vec<(Isometry3<f64>, CollisionShape)> {
    let to_grasp = model.grasp_frame.inverse();
    model
        .bodies
        .iter()
        .flat_map(|b| {
            b.collision
                .iter()
                .map(move |c| (to_grasp * b.rest_pose * c.pose, c.shape.clone()))
        })
        .collect()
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
    let mut world = SimWorld::new(sim_config.clone(), home)
        .map_err(|e| AgentError::invalid("simulation settings", e))?;
    world
        .add_ground(scene.file.ground.friction)
        .map_err(|e| AgentError::invalid("scene", e))?;
    for part in &scene.scenery {
        world
            .add_scenery(&part.name, &part.shapes, part.pose, part.friction)
            .map_err(|e| AgentError::invalid("scene", e))?;
    }
    for o in &scene.objects {
        world
            .add_object(&o.model, o.pose)
            .map_err(|e| AgentError::invalid("scene", e))?;
    }
    let filter = GraspFilter::new(
        &model,
        scene.environment(),
        params.approach_distance,
        scene.file.shelf.is_some(),
    );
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
            let mut r = Recorder::create(path, &meta)?;
            let models: Vec<&ObjectModel> = scene.objects.iter().map(|o| &o.model).collect();
            r.scene(&sim, &models)?;
            Some(r)
        }
        None => None,
    };
    let mut agent = Agent {
        sim,
        recorder,
        time_limit: scene.file.time_limit,
        params: &params,
        grasp_frame,
        open,
        closed,
        filter,
    };
    let n = scene.objects.len();
    let mut progress = vec![ObjectProgress::default(); n];

    // Let the objects settle before acting, then play until done, stopped or out of time.
    let settled = agent.hold(0.5);
    let rest_heights: Vec<f64> = (0..n).map(|i| agent.object_centre(i).z).collect();
    let stop = match settled {
        Err(stop) => Some(stop),
        Ok(()) => play(&mut agent, &scene, grasps, &mut progress).err(),
    };
    let (unstable, failure) = match stop {
        Some(Stop::Fault(SimFault::Unstable { time, reason })) => (
            true,
            Some(format!("physics unstable at t = {time:.3} s: {reason}")),
        ),
        Some(Stop::Fault(SimFault::Hand(fault))) => return Err(AgentError::HandFault(fault)),
        Some(Stop::Agent(e)) => return Err(e),
        Some(Stop::TimeLimit) | None => (false, None),
    };
    // Lifting is scored while the object is held; everything else once the hand has let go,
    // moved up and away and everything has settled. (The time limit ends the agent's turn, not
    // the settling.)
    if !unstable && scene.file.task != Task::Lift {
        agent.set_closure(false);
        agent.time_limit = f64::INFINITY;
        let up = Isometry3::translation(0.0, 0.0, 0.15) * *agent.sim.world.wrist();
        let _ = agent
            .hold(0.8)
            .and_then(|()| agent.move_wrist(up))
            .and_then(|()| agent.hold(1.0));
    }
    let hand_contacts: Vec<bool> = (0..n)
        .map(|i| {
            let h = agent.sim.world.objects[i].handle;
            agent.sim.hand.as_ref().is_some_and(|hand| {
                hand.physics.contacts().iter().any(|c| {
                    agent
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
    let finals: Vec<(String, Vector3<f64>, bool, f64)> = (0..n)
        .map(|i| {
            (
                scene.objects[i].model.name.clone(),
                agent.object_centre(i),
                hand_contacts[i],
                rest_heights[i],
            )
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
    let sim_time = agent.time();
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
    if let Some(r) = agent.recorder.take() {
        let json = serde_json::to_value(&report).expect("serialisable");
        report.log = Some(r.finish(sim_time, &json)?);
    }
    Ok(report)
}

/// The task's strategy: pick every object (or ball) in turn and place it at the destination.
fn play(
    agent: &mut Agent<'_>,
    scene: &SceneInstance,
    source: &mut dyn GraspSource,
    progress: &mut [ObjectProgress],
) -> std::result::Result<(), Stop> {
    let destination = scene
        .file
        .scoring
        .destination
        .as_deref()
        .and_then(|d| scene.box_spec(d))
        .map(|b| Vector3::new(b.position[0], b.position[1], b.position[2]));
    let in_shelf = scene.file.shelf.is_some();
    // Where the objects start (the shelf, or the balls' box): one that has left it (knocked
    // off, rolled away) is not chased.
    let start = match &scene.file.shelf {
        Some(shelf) => Some(shelf),
        None => (scene.file.balls.as_ref()).and_then(|b| scene.box_spec(&b.in_box)),
    };
    let order = pick_order(agent, scene);
    for i in order {
        let model = &scene.objects[i].model;
        for tried in 0..agent.params.attempts_per_object {
            let pose = agent.sim.world.object_pose(i);
            let start_centre = agent.object_centre(i);
            if let Some(b) = start.filter(|b| !on_or_in(b, &start_centre)) {
                progress[i].handling = Handling::LeftStart;
                agent.event("skip", &format!("{} has left the {}", model.name, b.name))?;
                break;
            }
            let candidates = source.grasps(model, &pose)?;
            // The next usable grasp: the ones before it have failed.
            let Some(grasp) = candidates
                .into_iter()
                .filter_map(|g| agent.filter.usable(&g, &start_centre))
                .nth(tried)
            else {
                progress[i].handling = Handling::NoUsableGrasp;
                agent.event(
                    "skip",
                    &format!(
                        "{}: no {}grasp clear of the scenery",
                        model.name,
                        if tried > 0 { "other " } else { "" }
                    ),
                )?;
                break;
            };
            progress[i].attempts += 1;
            // Until the attempt ends: a run that stops during it did not finish it.
            progress[i].handling = Handling::NotReached;
            let t0 = agent.time();
            let approach = grasp.rotation * Vector3::z();
            agent.event(
                "attempt",
                &format!(
                    "{} attempt {}, grasp frame at ({:.3}, {:.3}, {:.3}), approach ({:.2}, {:.2}, {:.2})",
                    model.name,
                    progress[i].attempts,
                    grasp.translation.x,
                    grasp.translation.y,
                    grasp.translation.z,
                    approach.x,
                    approach.y,
                    approach.z
                ),
            )?;
            let lifted = pick(agent, i, grasp, in_shelf)?;
            if lifted {
                progress[i].grasped_at = Some(agent.time() - t0);
                progress[i].handling = Handling::Lifted;
                match destination {
                    Some(d) => place(agent, d)?,
                    None => {
                        // The lift task: the paper's lift of 0.2 m, then hold.
                        let up = Isometry3::translation(0.0, 0.0, 0.15) * *agent.sim.world.wrist();
                        agent.move_wrist(up)?;
                        agent.hold(0.5)?;
                    }
                }
                break;
            }
            // Nothing came along: back off; try again only if the object is still where it was.
            agent.set_closure(false);
            agent.hold(0.4)?;
            retreat(agent, in_shelf)?;
            progress[i].handling = Handling::NotLifted;
            if (agent.object_centre(i) - start_centre).norm() > 0.15 {
                progress[i].handling = Handling::MovedAway;
                agent.event("give up", &format!("{} moved away", model.name))?;
                break;
            }
        }
    }
    Ok(())
}

/// Whether `p` lies in the box (the shelf, the balls' box) rather than below or beside it.
fn on_or_in(b: &crate::scene::BoxSpec, p: &Vector3<f64>) -> bool {
    crate::score::in_box(b, p) && p.z >= b.position[2]
}

/// Objects nearest the open side of the shelf first; balls from the top layer down.
fn pick_order(agent: &Agent<'_>, scene: &SceneInstance) -> Vec<usize> {
    let mut order: Vec<usize> = (0..scene.objects.len()).collect();
    let centres: Vec<Vector3<f64>> = order.iter().map(|&i| agent.object_centre(i)).collect();
    if scene.file.shelf.is_some() {
        order.sort_by(|&a, &b| centres[a].y.total_cmp(&centres[b].y));
    } else {
        order.sort_by(|&a, &b| {
            centres[b]
                .z
                .total_cmp(&centres[a].z)
                .then(centres[b].x.total_cmp(&centres[a].x))
        });
    }
    order
}

/// Steepest upward approach a grasp may have (the z component of its unit approach axis): a
/// hand coming up at an object comes through what the object rests on.
const MAX_UPWARD_APPROACH: f64 = 0.2;

/// Whether a grasp's approach points up more steeply than [`MAX_UPWARD_APPROACH`]. (A database
/// grasp of a spoon stored from one side came from under the shelf's floor once the spoon lay
/// the other way up, and the hand closing under the floor ended the run.)
fn comes_from_below(grasp: &Isometry3<f64>) -> bool {
    (grasp.rotation * Vector3::z()).z > MAX_UPWARD_APPROACH
}

/// Which grasps a hand can use in a scene: the one filter of `agent compete` and `agent db
/// query`.
pub struct GraspFilter {
    /// Open-hand collision shapes in the grasp frame.
    pub hand: Vec<(Isometry3<f64>, CollisionShape)>,
    /// What the hand must not hit: the scenery and the ground.
    pub scenery: Vec<SceneryPart>,
    /// Length of the straight approach checked back from a grasp, m.
    pub approach_distance: f64,
    /// Whether the way in is the shelf's (horizontal, through its open side).
    pub in_shelf: bool,
    /// Furthest a grasp is backed off to clear the scenery: the open hand's reach beyond its
    /// grasp frame, at least [`MAX_BACK_OFF`].
    pub max_back_off: f64,
}

impl GraspFilter {
    pub fn new(
        model: &HandModel,
        scenery: Vec<SceneryPart>,
        approach_distance: f64,
        in_shelf: bool,
    ) -> Self {
        GraspFilter {
            hand: open_hand_shapes(model),
            scenery,
            approach_distance,
            in_shelf,
            max_back_off: model.reach_along_approach().max(MAX_BACK_OFF),
        }
    }

    /// `grasp` of an object whose centre is at `object_centre` made usable: not from below,
    /// the open hand clear of the scenery at it and on its way in, backed off along its
    /// approach if need be ([`backed_off`]), and no scenery between its grasp frame and the
    /// object; `None` if it cannot be.
    pub fn usable(
        &self,
        grasp: &Isometry3<f64>,
        object_centre: &Vector3<f64>,
    ) -> Option<Isometry3<f64>> {
        if comes_from_below(grasp) {
            return None;
        }
        backed_off(
            &self.hand,
            grasp,
            &self.scenery,
            self.approach_distance,
            self.in_shelf,
            self.max_back_off,
        )
        .filter(|g| !self.walled_off(g, object_centre))
    }

    /// Whether scenery lies on the segment from the grasp frame to the object's centre. A top
    /// grasp of an object taller than the shelf's clearance, backed off until the open hand
    /// clears the roof, ends over the roof and closes on it (the bleach bottle of the shelf's
    /// seed 3: three such attempts).
    fn walled_off(&self, grasp: &Isometry3<f64>, object_centre: &Vector3<f64>) -> bool {
        use crate::colliders::shared_shape;
        use crate::convert::{to_pose, to_vector};
        use rapier3d::parry::query::Ray;
        let from = grasp.translation.vector;
        let ray = Ray::new(to_vector(&from), to_vector(&(object_centre - from)));
        self.scenery.iter().any(|part| {
            part.shapes.iter().any(|(local, shape)| {
                shared_shape(shape).is_ok_and(|(s, offset)| {
                    s.cast_ray(&to_pose(&(part.pose * local * offset)), &ray, 1.0, true)
                        .is_some()
                })
            })
        })
    }
}

/// Whether the open hand (`hand`, shapes in its grasp frame) clears the scenery at `grasp` and
/// on the way to it: along `approach_distance` of its approach axis back from it, or, for a
/// shelf, on the horizontal path in from the staging pose in front of the open side, raised.
/// Hand against scenery only: the object itself is expected to touch the hand.
pub fn clears_scenery(
    hand: &[(Isometry3<f64>, CollisionShape)],
    grasp: &Isometry3<f64>,
    scenery: &[SceneryPart],
    approach_distance: f64,
    in_shelf: bool,
) -> bool {
    let mut poses = vec![*grasp];
    if in_shelf {
        // In horizontally from the staging pose, raised, then down to the grasp.
        let raised = Isometry3::translation(0.0, 0.0, RAISE) * grasp;
        let stage = staging(grasp);
        for k in 0..=8 {
            let s = k as f64 / 8.0;
            let p = stage.translation.vector.lerp(&raised.translation.vector, s);
            poses.push(Isometry3::from_parts(Translation3::from(p), grasp.rotation));
        }
    } else {
        let approach = grasp.rotation * Vector3::z();
        for k in 1..=4 {
            let back = -approach * approach_distance * k as f64 / 4.0;
            poses.push(Isometry3::translation(back.x, back.y, back.z) * grasp);
        }
    }
    poses.iter().enumerate().all(|(k, p)| {
        let hit = scenery
            .iter()
            .find(|part| hand_overlaps(hand, p, std::slice::from_ref(*part)));
        if let Some(part) = hit.filter(|_| tracing::enabled!(tracing::Level::TRACE)) {
            // Which wall or floor blocks it: for `AGENT_LOG=agent=trace`.
            let t = p.translation.vector;
            let shape = (0..part.shapes.len()).find(|&i| {
                hand_overlaps(
                    hand,
                    p,
                    &[SceneryPart {
                        shapes: vec![part.shapes[i].clone()],
                        ..part.clone()
                    }],
                )
            });
            tracing::trace!(
                "pose {k} of the approach, at ({:.3}, {:.3}, {:.3}), hits {} (shape {shape:?})",
                t.x,
                t.y,
                t.z,
                part.name
            );
        }
        hit.is_none()
    })
}

/// Furthest the grasp database backs a candidate off along its approach, m.
pub const MAX_BACK_OFF: f64 = 0.05;

/// `grasp` (world), or the nearest pose moved back along its approach in 2 mm steps up to
/// `max_back_off`, whose open hand clears the scenery ([`clears_scenery`]); `None` if none
/// does. Planners check the hand against the object only and put the palm a few millimetres
/// from it: with long open fingers a grasp of a flat object from above would put the
/// fingertips through the floor, where a real hand stops on its way down.
pub fn backed_off(
    hand: &[(Isometry3<f64>, CollisionShape)],
    grasp: &Isometry3<f64>,
    scenery: &[SceneryPart],
    approach_distance: f64,
    in_shelf: bool,
    max_back_off: f64,
) -> Option<Isometry3<f64>> {
    let steps = (max_back_off / 0.002).round() as usize;
    (0..=steps)
        .map(|k| grasp * Translation3::new(0.0, 0.0, -0.002 * k as f64))
        .find(|g| clears_scenery(hand, g, scenery, approach_distance, in_shelf))
}

/// Total contact force on the hand that stops a guarded approach, N.
const GUARD_FORCE: f64 = 15.0;
/// Penetration of the hand into anything that stops a guarded approach, m.
const GUARD_DEPTH: f64 = 0.004;

/// How far above the grasp the hand enters the shelf, m.
const RAISE: f64 = 0.03;

/// In front of the shelf's open side, raised, at the grasp's orientation.
fn staging(grasp: &Isometry3<f64>) -> Isometry3<f64> {
    let mut p = grasp.translation.vector;
    p.y = p.y.min(0.4) - 0.3;
    p.z += RAISE;
    Isometry3::from_parts(Translation3::from(p), grasp.rotation)
}

/// Goes to the grasp, closes, lifts; returns whether the object came along.
fn pick(
    agent: &mut Agent<'_>,
    i: usize,
    grasp: Isometry3<f64>,
    in_shelf: bool,
) -> std::result::Result<bool, Stop> {
    let before = agent.object_centre(i);
    agent.set_closure(false);
    let approach = grasp.rotation * Vector3::z();
    if in_shelf {
        let stage = staging(&grasp);
        // Turn to the grasp orientation in free space, then enter the shelf raised.
        let mut clear = *agent.sim.world.wrist();
        clear.translation.vector.y = clear.translation.vector.y.min(stage.translation.vector.y);
        agent.move_wrist(clear)?;
        agent.move_grasp_frame(stage)?;
        agent.event("approach", "into the shelf")?;
        // Guarded: the way in is checked against the scenery only, and a tall object in it
        // would be crushed between the wrist and the shelf's walls.
        if agent.approach_grasp_frame(Isometry3::translation(0.0, 0.0, RAISE) * grasp)? {
            agent.event("blocked", "the way into the shelf; backing out")?;
            agent.move_grasp_frame(stage)?;
            return Ok(false);
        }
        agent.event("lower", "to the grasp")?;
        agent.approach_grasp_frame(grasp)?;
    } else {
        let carry = agent.params.carry_height;
        let above = {
            let mut p = grasp.translation.vector - approach * agent.params.approach_distance;
            p.z = p.z.max(carry);
            Isometry3::from_parts(Translation3::from(p), grasp.rotation)
        };
        agent.move_grasp_frame(above)?;
        agent.event("approach", "to the grasp")?;
        agent.approach_grasp_frame(grasp)?;
    }
    agent.event("close", "")?;
    agent.close_hand()?;
    agent.event("lift", "")?;
    // In the shelf, up to the height of the way in, which the grasp filter checked clear of
    // the roof.
    let lift = if in_shelf { RAISE } else { 0.1 };
    agent.move_wrist(Isometry3::translation(0.0, 0.0, lift) * *agent.sim.world.wrist())?;
    agent.hold(0.3)?;
    let rise = agent.object_centre(i).z - before.z;
    let lifted = rise > 0.5 * lift;
    agent.event("lifted", &format!("the object rose {rise:.3} m"))?;
    if !lifted {
        return Ok(false);
    }
    if !in_shelf {
        return Ok(true);
    }
    // Out of the shelf: the object is held if it came along with the hand, wherever it has
    // settled in the compliant grasp (one that sags in the hand is still carried; one that
    // slipped out stays behind or falls).
    let in_hand = |agent: &Agent<'_>| {
        agent
            .sim
            .world
            .wrist()
            .inverse_transform_point(&agent.object_centre(i).into())
            .coords
    };
    let held_at = in_hand(agent);
    agent.event("retract", "out of the shelf")?;
    let mut out = *agent.sim.world.wrist();
    out.translation.vector.y -= 0.35;
    agent.move_wrist(out)?;
    let slipped = (in_hand(agent) - held_at).norm();
    agent.event(
        "retracted",
        &format!("the object moved {slipped:.3} m in the hand"),
    )?;
    Ok(slipped < MAX_SLIP_IN_HAND)
}

/// How far an object may move in the hand on the way out of the shelf and still count as
/// held, m: a compliant grasp lets it settle a few centimetres.
const MAX_SLIP_IN_HAND: f64 = 0.05;

/// Carries the held object over the destination at carry height, shakes, opens.
fn place(agent: &mut Agent<'_>, destination: Vector3<f64>) -> std::result::Result<(), Stop> {
    agent.event("carry", "over the box")?;
    let carry = agent.params.carry_height;
    let mut up = *agent.sim.world.wrist();
    up.translation.vector.z = up.translation.vector.z.max(carry);
    agent.move_wrist(up)?;
    // Keep the hand's orientation; bring the grasp frame over the destination.
    let grasp_now = *agent.sim.world.wrist() * agent.grasp_frame;
    let over = Isometry3::from_parts(
        Translation3::new(
            destination.x,
            destination.y,
            grasp_now.translation.z.max(carry),
        ),
        grasp_now.rotation,
    );
    agent.move_grasp_frame(over)?;
    agent.event("release", "shake and open")?;
    agent.shake()?;
    agent.set_closure(false);
    agent.hold(0.8)?;
    agent.shake()?;
    Ok(())
}

/// Backs away from a failed grasp: out of the shelf at the height the attempt lifted to (any
/// higher and a hand that grasped a tall object from above hits the roof: seed 7 crushed its
/// fingers between the palm and the roof over the cracker box), or straight up.
fn retreat(agent: &mut Agent<'_>, in_shelf: bool) -> std::result::Result<(), Stop> {
    let mut w = *agent.sim.world.wrist();
    if in_shelf {
        w.translation.vector.y -= 0.35;
    } else {
        w.translation.vector.z = w.translation.vector.z.max(agent.params.carry_height);
    }
    agent.move_wrist(w)
}

impl ObjectOutcome {
    pub fn scored(&self) -> bool {
        self.score.placement == Placement::Scored || self.score.placement == Placement::Lifted
    }
}

/// A grasp source by name, as `agent compete` builds it: `top`, a planner plugin, or (with a
/// database) the database's grasps falling back to the named source. `in_shelf`: grasps are
/// planned toward the shelf's open side (+y) rather than from above.
pub fn grasp_source(
    planner: &str,
    plugin_dirs: &[PathBuf],
    model: &HandModel,
    in_shelf: bool,
    seed: u64,
    databases: &[PathBuf],
) -> Result<Box<dyn GraspSource>> {
    let fallback: Box<dyn GraspSource> = match planner {
        "top" => Box::new(TopGrasp {
            reach: model.reach_along_approach(),
            off_centre: in_shelf,
        }),
        name => Box::new(PlannerGrasps {
            planner: crate::planning::PlannerChoice {
                name: name.to_string(),
                plugin_dirs: plugin_dirs.to_vec(),
                config: serde_json::Map::new(),
            }
            .create()?,
            name: name.to_string(),
            approach: if in_shelf {
                nalgebra::Vector3::new(0.0, 1.0, 0.0)
            } else {
                nalgebra::Vector3::new(0.0, 0.0, -1.0)
            },
            hand: model.clone(),
            params: serde_json::Map::new(),
            seed,
        }),
    };
    // The first database's grasps, then the next one's, ..., then the fallback's.
    let mut source = fallback;
    for path in databases.iter().rev() {
        source = Box::new(crate::database::DbGrasps {
            store: open_db_for(path, &model.description.name)?,
            fallback: Some(source),
        });
    }
    Ok(source)
}

/// Opens a grasp database and checks it was built for `hand`.
pub fn open_db_for(path: &std::path::Path, hand: &str) -> Result<grasp_db::Store> {
    let store = grasp_db::Store::open(path)?;
    let built_for = &store.config().hand.name;
    if built_for != hand {
        return Err(AgentError::invalid(
            "--db",
            format!(
                "{} was built for hand '{built_for}', not '{hand}'",
                path.display()
            ),
        ));
    }
    Ok(store)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grasps_from_below_are_not_taken() {
        let turned = |angle: f64| {
            Isometry3::from_parts(
                Translation3::new(0.0, 0.6, 0.75),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle),
            )
        };
        // z (the approach) down: from above; along y: from the side; up: from below.
        assert!(!comes_from_below(&turned(PI)));
        assert!(!comes_from_below(&turned(FRAC_PI_2)));
        assert!(!comes_from_below(&turned(FRAC_PI_2 - 0.1)));
        assert!(comes_from_below(&turned(0.0)));
        assert!(comes_from_below(&turned(0.5)));
    }

    #[test]
    fn top_grasps_start_centred_then_shift_off_centre_away_from_a_wall_that_blocks_them() {
        let object = grasp_geometry::builtin_object("box").expect("the built-in box");
        let pose = Isometry3::translation(0.1, 0.6, 0.73);
        let mut centred_only = TopGrasp {
            reach: 0.0,
            off_centre: false,
        };
        assert_eq!(centred_only.grasps(&object, &pose).unwrap().len(), 8);
        let grasps = TopGrasp {
            reach: 0.0,
            off_centre: true,
        }
        .grasps(&object, &pose)
        .unwrap();
        assert_eq!(grasps.len(), 8 * (1 + 8 * TOP_GRASP_SHIFTS.len()));
        let (lo, hi) = world_aabb(&object, &pose);
        let centre = (lo + hi) / 2.0;
        let largest = TOP_GRASP_SHIFTS[TOP_GRASP_SHIFTS.len() - 1] * 2f64.sqrt();
        for (k, g) in grasps.iter().enumerate() {
            let shift = (g.translation.vector - centre).xy().norm();
            if k < 8 {
                assert!(shift < 1e-12, "grasp {k} shifted {shift} m");
            } else {
                assert!(
                    (0.0149..=largest + 1e-12).contains(&shift),
                    "grasp {k}: {shift} m"
                );
            }
            assert!((g.translation.z - grasps[0].translation.z).abs() < 1e-12);
            assert!(
                (g.rotation * Vector3::z()).z < -0.999,
                "grasp {k} is not from above"
            );
        }

        // A hand 8 cm square around its grasp frame, a wall 3.5 cm from the object's centre
        // along +x: no centred grasp clears it; the first that does is shifted 1.5 cm to -x.
        let filter = GraspFilter {
            hand: vec![(
                Isometry3::identity(),
                CollisionShape::Cuboid {
                    half_extents: Vector3::new(0.04, 0.04, 0.005),
                },
            )],
            scenery: vec![SceneryPart {
                name: "wall".into(),
                pose: Isometry3::translation(centre.x + 0.0375, centre.y, 0.8),
                shapes: vec![(
                    Isometry3::identity(),
                    CollisionShape::Cuboid {
                        half_extents: Vector3::new(0.0025, 0.2, 0.15),
                    },
                )],
                friction: 0.5,
            }],
            approach_distance: 0.1,
            in_shelf: false,
            max_back_off: 0.0,
        };
        let first = grasps
            .iter()
            .position(|g| filter.usable(g, &centre).is_some())
            .expect("a shifted grasp clears the wall");
        assert!(first >= 8, "centred grasp {first} passes through the wall");
        let shift = grasps[first].translation.vector - centre;
        assert!(
            (shift.x + 0.015).abs() < 1e-12 && shift.y.abs() < 1e-12,
            "first clear grasp shifted by {shift}"
        );
    }

    #[test]
    fn usable_grasps_are_backed_off_the_ground_never_from_below_nor_walled_off() {
        // A "hand" of one 2 cm cube whose far face is 3 cm beyond the grasp frame along the
        // approach: from above with the grasp frame 1 cm over the ground it is 2 cm into it.
        let hand = [(
            Isometry3::translation(0.0, 0.0, 0.02),
            CollisionShape::Cuboid {
                half_extents: Vector3::new(0.01, 0.01, 0.01),
            },
        )];
        let filter = |max_back_off| GraspFilter {
            hand: hand.to_vec(),
            scenery: vec![SceneryPart::ground(0.5)],
            approach_distance: 0.1,
            in_shelf: false,
            max_back_off,
        };
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI);
        let from_above = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.01), down);
        let centre = Vector3::new(0.0, 0.0, 0.005);
        let usable = filter(0.05)
            .usable(&from_above, &centre)
            .expect("backed off the ground");
        let back = usable.translation.z - from_above.translation.z;
        assert!((0.0199..=0.022).contains(&back), "backed off {back} m");
        assert!(usable.rotation.angle_to(&down) < 1e-12);
        // Too deep for the back-off allowed.
        assert!(filter(0.01).usable(&from_above, &centre).is_none());
        // From below, even in free space.
        let from_below = Isometry3::translation(0.0, 0.0, 1.0);
        assert!(filter(0.05).usable(&from_below, &centre).is_none());

        // Just under a roof, the hand in it: backed off, the grasp frame ends over the roof,
        // walled off from the object under it.
        let in_roof = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.52), down);
        let under_roof = Vector3::new(0.0, 0.0, 0.3);
        assert!(filter(0.05).usable(&in_roof, &under_roof).is_some());
        let roof = SceneryPart {
            name: "roof".into(),
            pose: Isometry3::translation(0.0, 0.0, 0.5),
            shapes: vec![(
                Isometry3::identity(),
                CollisionShape::Cuboid {
                    half_extents: Vector3::new(0.2, 0.2, 0.0025),
                },
            )],
            friction: 0.5,
        };
        let mut roofed = filter(0.05);
        roofed.scenery.push(roof);
        let over_roof = backed_off(&roofed.hand, &in_roof, &roofed.scenery, 0.1, false, 0.05)
            .expect("clear over the roof");
        assert!(
            over_roof.translation.z > 0.53,
            "backed off over the roof: {over_roof}"
        );
        assert!(roofed.usable(&in_roof, &under_roof).is_none());
        assert_eq!(
            roofed.usable(&from_above, &centre),
            filter(0.05).usable(&from_above, &centre)
        );
    }
}
