//! Competition runs: a scene, a hand, a source of grasps, and the agent that plays the task.
//!
//! The agent is a sequence of motions of the moving base (minimum-jerk, speed-limited) and hand
//! commands, each phase logged as an event. For the shelf (paper section 7.2): for every object,
//! take its grasps (filtered against the scenery), turn the hand to the grasp orientation in front
//! of the shelf, raised, approach linearly into the shelf, lower, grasp, lift, retract, carry the
//! object over the box, shake, open; retry with the next grasp if the object did not come along;
//! with `push_leftovers`, then push what is left on the shelf off its open side toward the box. For
//! the balls: for every ball, from the top layer down, grasp it from above, lift it over the wall,
//! carry it over the second box, open. A run ends when every object has been handled, the agent
//! gives up, or the scene's time limit passes; then the hand lets go, moves away, everything
//! settles for 1 s, and the scene is scored.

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

/// An axis-aligned box: its lowest and highest corners.
pub type Bounds = (Vector3<f64>, Vector3<f64>);

/// The world-frame bounding box of an object at a pose.
pub fn world_aabb(object: &ObjectModel, pose: &Isometry3<f64>) -> Bounds {
    let (mut lo, mut hi) = (Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN));
    for v in &object.visual.vertices {
        let p = (pose * v).coords;
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    (lo, hi)
}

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
    /// No grasp lifted it; then pushed off the shelf's open side toward the box
    /// (`--push-leftovers`).
    Pushed,
}

/// How many objects' turns ended each way ([`Handling`]), for summaries of many runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct HandlingCounts {
    pub lifted: usize,
    pub pushed: usize,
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
                Handling::Pushed => &mut counts.pushed,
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
    pub fn values(&self) -> [usize; 7] {
        [
            self.lifted,
            self.pushed,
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
            pushed: self.pushed + other.pushed,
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
    /// The collision shapes of the hand's base (its palm) in the grasp frame.
    palm: Vec<(Isometry3<f64>, CollisionShape)>,
    /// Those of the whole hand closed, if it may push closed ([`closed_hand_shapes`]).
    closed_hand: Option<Vec<(Isometry3<f64>, CollisionShape)>>,
}

/// Whether a closing hand is done, `elapsed` after the command and at rest for `at_rest`
/// ([`Settling`]): at rest for 0.1 s after 0.5 s at least, or after 3 s, as in the lift trial.
fn done_closing(elapsed: f64, at_rest: Option<f64>) -> bool {
    elapsed >= 3.0 - 1e-9 || (at_rest.is_some_and(|d| d >= 0.1) && elapsed >= 0.5)
}

/// The collision shapes of the hand of `sim`, in its grasp frame, as the hand is now.
fn hand_shapes_now(sim: &Simulation) -> Vec<(Isometry3<f64>, CollisionShape)> {
    let world = &sim.world;
    let hand = sim.hand.as_ref().expect("hand");
    let bodies = (hand.model.bodies.iter().enumerate())
        .map(|(b, body)| (body, world.to_world(&hand.physics.body_pose(world, b))));
    shapes_in_grasp_frame(&world.to_world(&hand.model.grasp_frame), bodies)
}

/// The collision shapes, in its grasp frame, of the hand of `emulator` closed in free air, in
/// a simulation of its own: the shape of the fist it pushes with ([`PushHand`]), known before
/// a run so that the runs that do not push closed play as they would without it.
pub fn closed_hand_shapes(
    emulator: Box<dyn HandEmulator>,
    rolling: RollingJoints,
    sim_config: &SimConfig,
) -> Result<Vec<(Isometry3<f64>, CollisionShape)>> {
    let model = HandModel::from_description_with(emulator.description(), rolling)?;
    let closed = model.description.command_at(1.0);
    // Grasp frame pointing down, as the hand's home pose.
    let wrist = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 1.0),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
    ) * model.grasp_frame.inverse();
    let mut world = SimWorld::new(sim_config.clone(), wrist)
        .map_err(|e| AgentError::invalid("simulation settings", e))?;
    let mut hand = HandRuntime::new(model, emulator, &mut world)?;
    hand.set_command(&closed);
    let mut settling = Settling::new(&hand);
    let mut sim = Simulation::new(world);
    sim.hand = Some(hand);
    let step = sim.world.config.control_step;
    let fault = |e: SimFault| match e {
        SimFault::Hand(fault) => AgentError::HandFault(fault),
        unstable => AgentError::invalid("the hand closing in free air", unstable.to_string()),
    };
    loop {
        let until = sim.world.time() + step;
        sim.run_until(until, &move |_| wrist, &mut |_| Ok(()))
            .map_err(fault)?;
        let at_rest = settling.update(sim.hand.as_ref().expect("hand"), sim.world.time());
        if done_closing(sim.world.time(), at_rest) {
            return Ok(hand_shapes_now(&sim));
        }
    }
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

    /// Opens the hand (or closes it, if `closed`), backs the wrist out to `outside` (a y in
    /// front of the shelf), then turns the hand and brings its grasp frame to `grasp` there; a
    /// closed hand then waits there until it is at rest, its fingers where they were when its
    /// shape was taken ([`closed_hand_shapes`]).
    fn hand_in_front(
        &mut self,
        outside: f64,
        grasp: Isometry3<f64>,
        closed: bool,
    ) -> std::result::Result<(), Stop> {
        self.set_closure(closed);
        let mut clear = *self.sim.world.wrist();
        clear.translation.vector.y = outside;
        self.move_wrist(clear)?;
        self.move_grasp_frame(grasp)?;
        if closed {
            self.close_hand()?;
        }
        Ok(())
    }

    /// Raises the wrist by `lift`, then backs it out to `outside` (a y in front of the shelf).
    fn up_and_out(&mut self, lift: f64, outside: f64) -> std::result::Result<(), Stop> {
        let mut out = Isometry3::translation(0.0, 0.0, lift) * *self.sim.world.wrist();
        self.move_wrist(out)?;
        out.translation.vector.y = outside;
        self.move_wrist(out)
    }

    /// Whether the hand's base (its palm and everything welded to it) touches anything.
    fn palm_touches(&self) -> bool {
        self.sim
            .hand
            .as_ref()
            .is_some_and(|hand| hand.physics.contacts().iter().any(|c| c.body == 0))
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
            if done_closing(self.time() - start, at_rest) {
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
    shapes_in_grasp_frame(&model.grasp_frame, at_rest(&model.bodies))
}

/// `bodies` at their rest poses (the open hand's).
fn at_rest(
    bodies: &[crate::hand_model::HandBody],
) -> impl Iterator<Item = (&crate::hand_model::HandBody, Isometry3<f64>)> {
    bodies.iter().map(|b| (b, b.rest_pose))
}

/// The collision shapes of hand bodies, each at its pose, in the grasp frame at `grasp_frame`
/// (all in one frame).
fn shapes_in_grasp_frame<'a>(
    grasp_frame: &Isometry3<f64>,
    bodies: impl IntoIterator<Item = (&'a crate::hand_model::HandBody, Isometry3<f64>)>,
) -> Vec<(Isometry3<f64>, CollisionShape)> {
    let to_grasp = grasp_frame.inverse();
    (bodies.into_iter())
        .flat_map(|(body, pose)| {
            let pose = to_grasp * pose;
            (body.collision.iter()).map(move |c| (pose * c.pose, c.shape.clone()))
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
    /// The hand closed ([`closed_hand_shapes`]), for pushing the shelf's leftovers with a fist
    /// where the open hand finds no room; `None`: open only.
    pub closed_hand: Option<Vec<(Isometry3<f64>, CollisionShape)>>,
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
    let palm = shapes_in_grasp_frame(&model.grasp_frame, at_rest(&model.bodies[..1]));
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
        palm,
        closed_hand,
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
    if let Some(shelf) = scene
        .file
        .shelf
        .as_ref()
        .filter(|_| agent.params.push_leftovers)
    {
        push_leftovers(agent, scene, shelf, progress)?;
    }
    Ok(())
}

/// Speed at which [`push_off`] sends an object over the shelf's front edge, m/s: from the
/// competition's shelf floor (0.705 m) an object leaving at 1 m/s falls about 0.38 m forward,
/// into the middle of the box in front of it, which starts 0.15 m from the edge.
const PUSH_SPEED: f64 = 1.0;
/// Gaps the hand keeps while it gets behind an object: above the objects it passes over,
/// behind the object, and above the shelf floor while pushing, m.
const PUSH_CLEARANCE: f64 = 0.015;
const PUSH_FLOOR_GAP: f64 = 0.008;

/// Pushes the objects still on the shelf off its open side, front objects first, for the
/// objects that no grasp lifted: round ones roll out of a weak hand's grasp, but roll off an
/// edge as well as anything. An object with another one lying where the hand would go behind
/// it is pushed together with that one; one too near the back wall for the hand to get behind
/// it is dragged forward first ([`drag_forward`]). Of the open and the closed hand
/// ([`PushHand`]) the thinner pushes where it has room, the other where only it has. The shelf
/// task has no penalty for what falls beside the box.
fn push_leftovers(
    agent: &mut Agent<'_>,
    scene: &SceneInstance,
    shelf: &crate::scene::BoxSpec,
    progress: &mut [ObjectProgress],
) -> std::result::Result<(), Stop> {
    let interior = ShelfInterior::of(shelf);
    let top_hands = TopHands::of(&agent.filter.hand, &agent.palm);
    let on_shelf = |agent: &Agent<'_>, i: usize| on_or_in(shelf, &agent.object_centre(i));
    let n = scene.objects.len();
    let mut tried: Vec<bool> = (0..n)
        .map(|i| progress[i].handling == Handling::Lifted)
        .collect();
    // The open hand and the closed one, the thinner first: the thickness limits the room it
    // finds behind an object most often.
    let mut hands = vec![PushHand::new(agent.filter.hand.clone(), false)];
    hands.extend(
        agent
            .closed_hand
            .clone()
            .map(|shapes| PushHand::new(shapes, true)),
    );
    hands.sort_by(|a, b| a.paddle.thickness().total_cmp(&b.paddle.thickness()));
    let mut drags = vec![0usize; n];
    let mut reasons: Vec<Option<NoRoom>> = vec![None; n];
    loop {
        let mut order: Vec<usize> = (0..n)
            .filter(|&i| !tried[i] && on_shelf(agent, i))
            .collect();
        order.sort_by(|&a, &b| {
            agent
                .object_centre(a)
                .y
                .total_cmp(&agent.object_centre(b).y)
        });
        let mut progressed = false;
        for i in order {
            if !on_shelf(agent, i) {
                continue;
            }
            // The object, and the ones behind it that the hand must push along with it.
            let mut group = vec![i];
            let outcome = loop {
                let others: Vec<usize> = (0..n)
                    .filter(|&k| !group.contains(&k) && on_shelf(agent, k))
                    .collect();
                let bounds_of =
                    |k: usize| world_aabb(&scene.objects[k].model, &agent.sim.world.object_pose(k));
                let bounds: Vec<_> = others.iter().map(|&k| bounds_of(k)).collect();
                let parts: Vec<SceneryPart> = others
                    .iter()
                    .map(|&k| {
                        let object = &agent.sim.world.objects[k];
                        SceneryPart {
                            name: object.name.clone(),
                            pose: agent.sim.world.object_pose(k),
                            shapes: object.shapes.clone(),
                            friction: 0.0,
                        }
                    })
                    .collect();
                let hits_others = |hand: &[(Isometry3<f64>, CollisionShape)],
                                   grasp: &Isometry3<f64>|
                 -> Vec<usize> {
                    (0..parts.len())
                        .filter(|&p| hand_overlaps(hand, grasp, std::slice::from_ref(&parts[p])))
                        .collect()
                };
                let target = group.iter().map(|&k| bounds_of(k)).fold(
                    (Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN)),
                    |(lo, hi), (l, h)| (lo.inf(&l), hi.sup(&h)),
                );
                let planned = first_plan(hands.iter().map(|hand| {
                    let hits = |g: &Isometry3<f64>| hits_others(&hand.shapes, g);
                    plan_push(&interior, &hand.paddle, target, &bounds, &hits)
                }));
                match planned {
                    Err(NoRoom::AnotherBehind(behind)) => {
                        group.extend(behind.iter().map(|&p| others[p]));
                    }
                    Err(NoRoom::BehindIt) if group.len() == 1 && drags[i] < MAX_DRAGS => {
                        // Too near the back wall: drag it forward first, then push it.
                        drags[i] += 1;
                        let name = &scene.objects[i].model.name;
                        let plan = plan_drag(&interior, &top_hands, target, &bounds, &|g| {
                            !hits_others(&agent.filter.hand, g).is_empty()
                        });
                        break Some(match plan {
                            Some(plan) => drag_forward(agent, i, name, &interior, &plan)?
                                .is_some_and(|d| d > 0.01),
                            None => {
                                drags[i] = MAX_DRAGS;
                                agent.event(
                                    "skip",
                                    &format!("{name}: no room for the hand over it to drag it"),
                                )?;
                                false
                            }
                        });
                    }
                    Err(reason) => {
                        reasons[i] = Some(reason);
                        break None;
                    }
                    Ok((hand, plan)) => {
                        let names: Vec<&str> = (group.iter())
                            .map(|&k| scene.objects[k].model.name.as_str())
                            .collect();
                        for &k in &group {
                            tried[k] = true;
                        }
                        let pushed = push_off(agent, &names.join(" and "), &hands[hand], &plan)?;
                        if pushed {
                            for &k in &group {
                                progress[k].handling = Handling::Pushed;
                            }
                        }
                        break Some(pushed);
                    }
                }
            };
            progressed |= outcome == Some(true);
        }
        if !progressed {
            break;
        }
    }
    let left: Vec<usize> = (0..n)
        .filter(|&i| !tried[i] && on_shelf(agent, i))
        .collect();
    for i in left {
        let place = reasons[i].as_ref().map_or("behind it", NoRoom::place);
        let name = &scene.objects[i].model.name;
        agent.event(
            "skip",
            &format!("{name}: no room for the hand {place} to push it off"),
        )?;
    }
    Ok(())
}

/// A hand to push with, open or closed: its paddle and its collision shapes in its grasp
/// frame. Closed, the SoftHand is lower and narrower (open, its thumb reaches 7 cm below its
/// palm; closed, it passes over objects up to 17 cm tall rather than 11 cm) but thicker; the
/// Robotiq-like gripper is thinner as well.
struct PushHand {
    paddle: Paddle,
    shapes: Vec<(Isometry3<f64>, CollisionShape)>,
    closed: bool,
}

impl PushHand {
    fn new(shapes: Vec<(Isometry3<f64>, CollisionShape)>, closed: bool) -> Self {
        PushHand {
            paddle: Paddle::of(&shapes),
            shapes,
            closed,
        }
    }
}

/// The first of the hands' push plans (in the order of the hands) and which hand it is, or,
/// if none has room, the reason that leaves most to do: another object behind (push them
/// together), then no room behind (drag it forward), then the first hand's.
fn first_plan(
    planned: impl IntoIterator<Item = std::result::Result<PushPlan, NoRoom>>,
) -> std::result::Result<(usize, PushPlan), NoRoom> {
    let mut reasons = Vec::new();
    for (k, planned) in planned.into_iter().enumerate() {
        match planned {
            Ok(plan) => return Ok((k, plan)),
            Err(reason) => reasons.push(reason),
        }
    }
    let rank = |r: &NoRoom| match r {
        NoRoom::AnotherBehind(_) => 0,
        NoRoom::BehindIt => 1,
        _ => 2,
    };
    let best = reasons.iter().map(rank).min().unwrap_or(2);
    Err(reasons
        .into_iter()
        .find(|r| rank(r) == best)
        .unwrap_or(NoRoom::BetweenWalls))
}

/// The free space inside a shelf, m: between its side walls, from its open front (−y) to its
/// back wall, from its floor to its roof.
#[derive(Clone, Copy, Debug)]
struct ShelfInterior {
    x_min: f64,
    x_max: f64,
    front: f64,
    back: f64,
    floor: f64,
    roof: f64,
}

impl ShelfInterior {
    fn of(shelf: &crate::scene::BoxSpec) -> Self {
        let [x, y, z] = shelf.position;
        let [width, depth, height] = shelf.size;
        ShelfInterior {
            x_min: x - 0.5 * width + shelf.wall,
            x_max: x + 0.5 * width - shelf.wall,
            front: y - 0.5 * depth,
            back: y + 0.5 * depth - shelf.wall,
            floor: z + shelf.wall,
            roof: z + height - shelf.wall,
        }
    }
}

/// The hand as a paddle: its palm facing the shelf's open side (−y), held across the shelf
/// (its fingers along x), the way round that makes the lower paddle. `lo` and `hi` bound the
/// hand about its grasp frame at that orientation.
#[derive(Clone, Debug, PartialEq)]
struct Paddle {
    rotation: UnitQuaternion<f64>,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
}

impl Paddle {
    fn of(hand: &[(Isometry3<f64>, CollisionShape)]) -> Self {
        use nalgebra::{Matrix3, Rotation3};
        let z = -Vector3::y();
        let [a, b] = [Vector3::z(), -Vector3::z()].map(|x| {
            let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                Matrix3::from_columns(&[x, z.cross(&x), z]),
            ));
            let at = Isometry3::from_parts(Translation3::identity(), rotation);
            let (lo, hi) = shapes_bounds(hand, &at);
            Paddle { rotation, lo, hi }
        });
        if a.hi.z - a.lo.z <= b.hi.z - b.lo.z {
            a
        } else {
            b
        }
    }

    /// Its extent along y, the way it pushes.
    fn thickness(&self) -> f64 {
        self.hi.y - self.lo.y
    }

    /// The grasp-frame pose with its origin at `p`.
    fn at(&self, p: Vector3<f64>) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(p), self.rotation)
    }

    /// The grasp frame's x range that keeps the hand a clearance inside the shelf's side walls
    /// (empty, lower above upper, if the hand is too wide).
    fn x_range(&self, shelf: &ShelfInterior) -> (f64, f64) {
        (
            shelf.x_min + PUSH_CLEARANCE - self.lo.x,
            shelf.x_max - PUSH_CLEARANCE - self.hi.x,
        )
    }

    /// The grasp frame's height at which the hand, on its way in from the open side to `(x,
    /// y)`, clears by [`PUSH_CLEARANCE`] the objects it passes over (`others`, world bounds)
    /// and a top at `top`.
    fn over(&self, x: f64, y: f64, top: f64, others: &[Bounds]) -> f64 {
        let (lo, hi) = (self.lo, self.hi);
        others
            .iter()
            .filter(|(l, h)| h.x > x + lo.x && l.x < x + hi.x && l.y < y + hi.y)
            .map(|(_, h)| h.z)
            .fold(top, f64::max)
            + PUSH_CLEARANCE
            - lo.z
    }
}

/// The world bounds of `shapes` (given in a frame) with the frame at `pose`.
fn shapes_bounds(shapes: &[(Isometry3<f64>, CollisionShape)], pose: &Isometry3<f64>) -> Bounds {
    use crate::colliders::shared_shape;
    use crate::convert::to_pose;
    let (mut lo, mut hi) = (Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN));
    for (local, shape) in shapes {
        if let Ok((s, offset)) = shared_shape(shape) {
            let b = s.compute_aabb(&to_pose(&(pose * local * offset)));
            lo = lo.inf(&Vector3::new(b.mins.x, b.mins.y, b.mins.z).cast());
            hi = hi.sup(&Vector3::new(b.maxs.x, b.maxs.y, b.maxs.z).cast());
        }
    }
    (lo, hi)
}

/// Where the paddle's grasp frame goes to push an object off the shelf: centred on it across
/// the shelf (`x`), in over the objects in the way (height `over`), down behind it (`behind`,
/// `low`), then forward to `end`, with the palm 2 cm past the front edge.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PushPlan {
    x: f64,
    behind: f64,
    over: f64,
    low: f64,
    end: f64,
}

/// Plans the push of the object bounded by `target` (world bounds) past the others still on
/// the shelf (bounded by `others`; `hits_others`: whether the paddle's grasp frame at a pose
/// puts the hand into one of them), or says where the hand finds no room: between the
/// side walls, behind it (the back wall), over the objects in its way (the roof), or where
/// another object lies behind it (centred and shifted by each of [`PUSH_SHIFTS`]).
fn plan_push(
    shelf: &ShelfInterior,
    paddle: &Paddle,
    (target_lo, target_hi): Bounds,
    others: &[Bounds],
    hits_others: &dyn Fn(&Isometry3<f64>) -> Vec<usize>,
) -> std::result::Result<PushPlan, NoRoom> {
    let (lo, hi) = (paddle.lo, paddle.hi);
    let centred = 0.5 * (target_lo.x + target_hi.x) - 0.5 * (lo.x + hi.x);
    let x_range = paddle.x_range(shelf);
    if x_range.0 > x_range.1 {
        return Err(NoRoom::BetweenWalls);
    }
    let x = centred.clamp(x_range.0, x_range.1);
    let behind = target_hi.y + PUSH_CLEARANCE - lo.y;
    if behind + hi.y > shelf.back {
        return Err(NoRoom::BehindIt);
    }
    let low = shelf.floor + PUSH_FLOOR_GAP - lo.z;
    let hits_at = |x: f64| hits_others(&paddle.at(Vector3::new(x, behind, low)));
    let behind_it = hits_at(x);
    let x = if behind_it.is_empty() {
        x
    } else {
        // Off-centre, still across the object's middle, past the other object.
        let middle = 0.5 * (target_lo.x + target_hi.x);
        let covers = |x: f64| x + lo.x <= middle - PUSH_COVER && x + hi.x >= middle + PUSH_COVER;
        (PUSH_SHIFTS.iter())
            .map(|shift| (centred + shift).clamp(x_range.0, x_range.1))
            .find(|&x| covers(x) && hits_at(x).is_empty())
            .ok_or(NoRoom::AnotherBehind(behind_it))?
    };
    let over = paddle.over(x, behind, target_hi.z, others);
    if over + hi.z > shelf.roof {
        return Err(NoRoom::OverObjects);
    }
    Ok(PushPlan {
        x,
        behind,
        over,
        low,
        end: shelf.front - 0.02 - lo.y,
    })
}

/// Shifts across the shelf tried for the paddle when another object lies behind the object
/// where the centred paddle would go, m; the paddle still spans the object's middle by
/// [`PUSH_COVER`] either side, so that the push does not just turn it.
const PUSH_SHIFTS: [f64; 6] = [0.03, -0.03, 0.06, -0.06, 0.09, -0.09];
const PUSH_COVER: f64 = 0.02;

/// Where the hand finds no room to push an object off the shelf.
#[derive(Clone, Debug, PartialEq, Eq)]
enum NoRoom {
    BetweenWalls,
    /// Between the object and the back wall.
    BehindIt,
    /// Under the roof, over the objects in the way in.
    OverObjects,
    /// Where the hand would go behind it: the others it would hit there (indices into
    /// `plan_push`'s caller's list).
    AnotherBehind(Vec<usize>),
}

impl NoRoom {
    fn place(&self) -> &'static str {
        match self {
            NoRoom::BetweenWalls => "between the side walls",
            NoRoom::BehindIt => "behind it",
            NoRoom::OverObjects => "over the objects",
            NoRoom::AnotherBehind(_) => "where another object lies behind it",
        }
    }
}

/// How far [`drag_forward`] drags an object off the back wall, m: the paddle's thickness and
/// more (it slips back some of the way under the hand).
const DRAG_DISTANCE: f64 = 0.15;
/// Drags tried per object, each once the last one moved it.
const MAX_DRAGS: usize = 3;
/// How far the hand goes on down once its palm presses on the object, to drag it, m.
const DRAG_PRESS: f64 = 0.003;

/// The open hand palm up (its grasp frame's z up), to press with the back of its palm: the
/// fingers' backs give way toward their flexion where the palm's is rigid, and the SoftHand's
/// thumb, which reaches below its palm on the palm side, is out of the way. At four headings,
/// those that reach least far behind (+y) their grasp frame first, so that they get nearest
/// the back wall; each with the bounds of the whole hand (as [`Paddle`]'s) and of its palm
/// (the part that must be over the object).
#[derive(Clone, Debug)]
struct TopHands(Vec<(Paddle, Bounds)>);

impl TopHands {
    fn of(
        hand: &[(Isometry3<f64>, CollisionShape)],
        palm: &[(Isometry3<f64>, CollisionShape)],
    ) -> Self {
        let mut headings: Vec<_> = [0.0, FRAC_PI_2, PI, -FRAC_PI_2]
            .iter()
            .map(|&yaw| {
                let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
                let at = Isometry3::from_parts(Translation3::identity(), rotation);
                let (lo, hi) = shapes_bounds(hand, &at);
                (Paddle { rotation, lo, hi }, shapes_bounds(palm, &at))
            })
            .collect();
        headings.sort_by(|a, b| a.0.hi.y.total_cmp(&b.0.hi.y));
        TopHands(headings)
    }
}

/// Shifts across the shelf tried for the hand over an object to drag, m.
const DRAG_SHIFTS: [f64; 5] = [0.0, -0.04, 0.04, -0.08, 0.08];

/// Where the palm-up hand presses on an object to drag it off the back wall: `hand` is one
/// of [`TopHands`], the grasp frame at `(x, y)`, in at height `over` (over the objects in the
/// way), pressing from `press` (the hand's lowest point on the object's top).
#[derive(Clone, Debug, PartialEq)]
struct DragPlan {
    hand: Paddle,
    x: f64,
    y: f64,
    over: f64,
    press: f64,
}

/// Plans the drag of the object bounded by `target`: the first heading and shift across that
/// puts the hand over the object's footprint, as far back as the back wall allows, with room
/// under the roof, and not into another object (`hits_others`) when it presses on the object's
/// top. `None` if there is none.
fn plan_drag(
    shelf: &ShelfInterior,
    hands: &TopHands,
    (target_lo, target_hi): Bounds,
    others: &[Bounds],
    hits_others: &dyn Fn(&Isometry3<f64>) -> bool,
) -> Option<DragPlan> {
    let centre = 0.5 * (target_lo + target_hi);
    hands.0.iter().find_map(|(hand, (palm_lo, palm_hi))| {
        let (lo, hi) = (hand.lo, hand.hi);
        let y = centre.y.min(shelf.back - PUSH_CLEARANCE - hi.y);
        let x_range = hand.x_range(shelf);
        DRAG_SHIFTS.iter().find_map(|shift| {
            // Shifted, and kept inside the walls: an object in a corner has the hand against
            // the side wall.
            let x = (centre.x + shift).clamp(x_range.0, x_range.1.max(x_range.0));
            let footprint_overlaps = x + palm_lo.x < target_hi.x - PUSH_CLEARANCE
                && x + palm_hi.x > target_lo.x + PUSH_CLEARANCE
                && y + palm_lo.y < target_hi.y - PUSH_CLEARANCE
                && y + palm_hi.y > target_lo.y + PUSH_CLEARANCE;
            if x_range.0 > x_range.1 || !footprint_overlaps {
                return None;
            }
            let over = hand.over(x, y, target_hi.z, others);
            let press = target_hi.z - lo.z;
            let fits = over + hi.z <= shelf.roof;
            (fits && !hits_others(&hand.at(Vector3::new(x, y, press)))).then(|| DragPlan {
                hand: hand.clone(),
                x,
                y,
                over,
                press,
            })
        })
    })
}

/// Carries out a [`DragPlan`] of object `i`: in over the objects, down onto it until the hand
/// presses (guarded), [`DRAG_PRESS`] further if it presses with its palm, toward the open side
/// by [`DRAG_DISTANCE`], then up and out. Returns how far the object moved (`None`: the hand
/// found nothing to press on).
fn drag_forward(
    agent: &mut Agent<'_>,
    i: usize,
    name: &str,
    shelf: &ShelfInterior,
    plan: &DragPlan,
) -> std::result::Result<Option<f64>, Stop> {
    let start = agent.object_centre(i);
    let at = |y: f64, z: f64| plan.hand.at(Vector3::new(plan.x, y, z));
    let outside = agent.sim.world.wrist().translation.y.min(shelf.front - 0.3);
    agent.event("drag", &format!("{name}: off the back wall"))?;
    agent.hand_in_front(outside, at(outside, plan.over), false)?;
    // Down to 2 cm below the top at most: the guard stops it on the object.
    let pressed = !agent.approach_grasp_frame(at(plan.y, plan.over))?
        && agent.approach_grasp_frame(at(plan.y, plan.press - 0.02))?;
    let moved = if pressed {
        // Press harder only with the palm: a finger link caught between the palm and the
        // object would be crushed (the thumb of the open SoftHand reaches below its palm).
        if agent.palm_touches() {
            let press = Isometry3::translation(0.0, 0.0, -DRAG_PRESS) * *agent.sim.world.wrist();
            agent.move_wrist(press)?;
        }
        let drag = Isometry3::translation(0.0, -DRAG_DISTANCE, 0.0) * *agent.sim.world.wrist();
        agent.move_wrist(drag)?;
        let moved = (agent.object_centre(i) - start).norm();
        agent.event("dragged", &format!("{name} {moved:.3} m"))?;
        Some(moved)
    } else {
        agent.event("blocked", &format!("{name}: found nothing to press on"))?;
        None
    };
    agent.up_and_out(0.03, outside)?;
    Ok(moved)
}

/// Carries out a [`PushPlan`]: turns the hand to the paddle in front of the shelf, goes in
/// over the objects and down behind the object (both guarded), then pushes it off at
/// [`PUSH_SPEED`] and backs out. Returns whether it pushed (`false`: the hand met something on
/// the way behind the object).
fn push_off(
    agent: &mut Agent<'_>,
    name: &str,
    hand: &PushHand,
    plan: &PushPlan,
) -> std::result::Result<bool, Stop> {
    let outside = agent.sim.world.wrist().translation.y.min(plan.end - 0.3);
    let at = |y: f64, z: f64| hand.paddle.at(Vector3::new(plan.x, y, z));
    let how = if hand.closed { "closed" } else { "open" };
    agent.event("push", &format!("{name}: in behind it, the hand {how}"))?;
    agent.hand_in_front(outside, at(outside, plan.over), hand.closed)?;
    let blocked = agent.approach_grasp_frame(at(plan.behind, plan.over))?
        || agent.approach_grasp_frame(at(plan.behind, plan.low))?;
    if blocked {
        agent.event(
            "blocked",
            &format!("{name}: the way behind it; backing out"),
        )?;
    } else {
        agent.event("push", &format!("{name}: off the shelf"))?;
        let (duration, path) = push_path(
            *agent.sim.world.wrist(),
            plan.behind - plan.end,
            agent.time(),
        );
        agent.run_for(duration, &path)?;
    }
    agent.up_and_out(0.02, outside)?;
    Ok(!blocked)
}

/// The wrist's path for a push along −y: a smooth start that reaches [`PUSH_SPEED`] within
/// `distance` (over 0.3 s at most), full speed to the end of `distance`, then a stop over
/// 0.1 s beyond it. Returns the duration and the path from `start` at time `t0`.
fn push_path(
    start: Isometry3<f64>,
    distance: f64,
    t0: f64,
) -> (f64, impl Fn(f64) -> Isometry3<f64> + use<>) {
    let v = PUSH_SPEED;
    // A smoothstep speed ramp covers half the distance it would at full speed.
    let ramp = (2.0 * distance / v).min(0.3);
    let cruise = (distance - 0.5 * v * ramp) / v;
    let stop = 0.1;
    // Distance covered by a smoothstep ramp up over `t` of a span `span`, at full speed `v`.
    let ramp_up = move |t: f64, span: f64| {
        let s = (t / span).clamp(0.0, 1.0);
        v * span * (s * s * s - 0.5 * s * s * s * s)
    };
    let path = move |t: f64| {
        let t = t - t0;
        let d = if t < ramp {
            ramp_up(t, ramp)
        } else if t < ramp + cruise {
            0.5 * v * ramp + v * (t - ramp)
        } else {
            let tau = (t - ramp - cruise).min(stop);
            distance + v * tau - ramp_up(tau, stop)
        };
        Isometry3::translation(0.0, -d, 0.0) * start
    };
    (ramp + cruise + stop, path)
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

    /// The competition's shelf interior, and a paddle 20 cm across, 4 cm thick and 10 cm tall
    /// about its grasp frame (its palm face), facing -y.
    fn shelf_and_paddle() -> (ShelfInterior, Paddle) {
        let shelf = ShelfInterior::of(&crate::scene::BoxSpec {
            name: "shelf".into(),
            position: [0.0, 0.6, 0.7],
            size: [0.4, 0.4, 0.3],
            wall: 0.005,
            friction: 0.5,
        });
        let hand = [(
            Isometry3::translation(0.0, 0.0, -0.02),
            CollisionShape::Cuboid {
                half_extents: Vector3::new(0.05, 0.1, 0.02),
            },
        )];
        (shelf, Paddle::of(&hand))
    }

    fn bounds(lo: [f64; 3], hi: [f64; 3]) -> (Vector3<f64>, Vector3<f64>) {
        (Vector3::from(lo), Vector3::from(hi))
    }

    #[test]
    fn the_paddle_faces_the_open_side_across_the_shelf() {
        let (shelf, paddle) = shelf_and_paddle();
        assert!((shelf.front - 0.4).abs() < 1e-12 && (shelf.back - 0.795).abs() < 1e-12);
        assert!((shelf.floor - 0.705).abs() < 1e-12 && (shelf.roof - 0.995).abs() < 1e-12);
        assert!((paddle.rotation * Vector3::z() + Vector3::y()).norm() < 1e-9);
        let size = paddle.hi - paddle.lo;
        assert!(
            (size - Vector3::new(0.2, 0.04, 0.1)).norm() < 1e-6,
            "{size}"
        );
        // The palm face is the front: nothing of the hand ahead of the grasp frame.
        assert!(paddle.lo.y.abs() < 1e-6, "{}", paddle.lo.y);
    }

    #[test]
    fn a_push_goes_in_over_the_objects_down_behind_the_object_and_out_past_the_edge() {
        let (shelf, paddle) = shelf_and_paddle();
        let ball = bounds([0.015, 0.55, 0.705], [0.085, 0.62, 0.775]);
        let can_in_front = bounds([-0.1, 0.45, 0.705], [0.1, 0.5, 0.805]);
        let plan = plan_push(&shelf, &paddle, ball, &[can_in_front], &|_| vec![]).unwrap();
        // Centred on the ball across, the palm 1.5 cm behind it, 8 mm over the floor.
        assert!((plan.x + 0.5 * (paddle.lo.x + paddle.hi.x) - 0.05).abs() < 1e-9);
        assert!((plan.behind + paddle.lo.y - 0.635).abs() < 1e-9);
        assert!((plan.low + paddle.lo.z - 0.713).abs() < 1e-9);
        // In over the can, the taller of the two; out with the palm 2 cm past the edge.
        assert!((plan.over + paddle.lo.z - 0.82).abs() < 1e-9);
        assert!((plan.end + paddle.lo.y - 0.38).abs() < 1e-9);

        // A can by a side wall: the paddle is kept inside the shelf.
        let by_wall = bounds([0.16, 0.55, 0.705], [0.195, 0.6, 0.8]);
        let plan = plan_push(&shelf, &paddle, by_wall, &[], &|_| vec![]).unwrap();
        assert!((plan.x + paddle.hi.x - (shelf.x_max - PUSH_CLEARANCE)).abs() < 1e-9);
    }

    #[test]
    fn the_first_hand_with_room_pushes_else_the_reason_that_leaves_most_to_do() {
        let plan = PushPlan {
            x: 0.0,
            behind: 0.7,
            over: 0.9,
            low: 0.75,
            end: 0.35,
        };
        // The open hand finds no room over a tall object: the closed one pushes.
        assert_eq!(
            first_plan([Err(NoRoom::OverObjects), Ok(plan)]),
            Ok((1, plan))
        );
        assert_eq!(first_plan([Ok(plan), Ok(plan)]), Ok((0, plan)));
        // Neither has room: another object behind lets the group be pushed together, no room
        // behind lets the object be dragged forward first.
        assert_eq!(
            first_plan([Err(NoRoom::BehindIt), Err(NoRoom::AnotherBehind(vec![2]))]),
            Err(NoRoom::AnotherBehind(vec![2]))
        );
        assert_eq!(
            first_plan([Err(NoRoom::OverObjects), Err(NoRoom::BehindIt)]),
            Err(NoRoom::BehindIt)
        );
        assert_eq!(
            first_plan([Err(NoRoom::OverObjects), Err(NoRoom::BetweenWalls)]),
            Err(NoRoom::OverObjects)
        );
    }

    #[test]
    fn a_push_goes_off_centre_past_an_object_behind_but_still_across_the_middle() {
        let (shelf, paddle) = shelf_and_paddle();
        let ball = bounds([0.0, 0.55, 0.705], [0.07, 0.62, 0.775]);
        let middle = 0.035;
        let centred = middle - 0.5 * (paddle.lo.x + paddle.hi.x);
        // Another object behind the ball's left half: the paddle shifts right.
        let left_behind = |g: &Isometry3<f64>| {
            if g.translation.x + paddle.lo.x < middle - 0.08 {
                vec![0]
            } else {
                vec![]
            }
        };
        let plan = plan_push(&shelf, &paddle, ball, &[], &left_behind).unwrap();
        assert!(plan.x > centred, "{} <= {centred}", plan.x);
        assert!(plan.x + paddle.lo.x <= middle - PUSH_COVER);
        assert!(plan.x + paddle.hi.x >= middle + PUSH_COVER);
        // One behind the whole ball leaves no way past it.
        let everywhere = |_: &Isometry3<f64>| vec![0];
        assert_eq!(
            plan_push(&shelf, &paddle, ball, &[], &everywhere),
            Err(NoRoom::AnotherBehind(vec![0]))
        );
    }

    #[test]
    fn a_push_needs_room_behind_the_object_under_the_roof_and_no_object_behind_it() {
        let (shelf, paddle) = shelf_and_paddle();
        let ball = bounds([0.0, 0.55, 0.705], [0.07, 0.62, 0.775]);
        let at_back_wall = bounds([0.0, 0.74, 0.705], [0.07, 0.79, 0.775]);
        assert_eq!(
            plan_push(&shelf, &paddle, at_back_wall, &[], &|_| vec![]),
            Err(NoRoom::BehindIt)
        );
        let tall_in_front = bounds([0.0, 0.45, 0.705], [0.07, 0.5, 0.9]);
        assert_eq!(
            plan_push(&shelf, &paddle, ball, &[tall_in_front], &|_| vec![]),
            Err(NoRoom::OverObjects)
        );
        // The same tall object beside the paddle's way in is not in the way.
        let tall_beside = bounds([-0.19, 0.45, 0.705], [-0.1, 0.5, 0.9]);
        assert!(plan_push(&shelf, &paddle, ball, &[tall_beside], &|_| vec![]).is_ok());
        assert_eq!(
            plan_push(&shelf, &paddle, ball, &[], &|_| vec![0]),
            Err(NoRoom::AnotherBehind(vec![0]))
        );
    }

    #[test]
    fn a_drag_presses_on_the_object_from_above_as_near_the_back_wall_as_the_hand_goes() {
        let (shelf, _) = shelf_and_paddle();
        // A hand that is all palm: 10 cm square, 4 cm thick, its grasp frame on its face.
        let palm = [(
            Isometry3::translation(0.0, 0.0, -0.02),
            CollisionShape::Cuboid {
                half_extents: Vector3::new(0.05, 0.05, 0.02),
            },
        )];
        let hands = TopHands::of(&palm, &palm);
        let can = bounds([0.0, 0.73, 0.705], [0.066, 0.795, 0.805]);
        let plan = plan_drag(&shelf, &hands, can, &[], &|_| false).expect("room over the can");
        let (lo, hi) = (plan.hand.lo, plan.hand.hi);
        // Palm up: the back of the palm is the hand's lowest point, on the can's top.
        assert!((plan.hand.rotation * Vector3::z()).z > 0.999);
        assert!((plan.press + lo.z - 0.805).abs() < 1e-9);
        assert!((plan.y + hi.y - (shelf.back - PUSH_CLEARANCE)).abs() < 1e-9);
        assert!((plan.x - 0.033).abs() < 1e-9);
        assert!(plan.over > plan.press);
        // Nowhere to press without hitting another object, or no room under the roof.
        assert!(plan_drag(&shelf, &hands, can, &[], &|_| true).is_none());
        let tall = bounds([0.0, 0.73, 0.705], [0.066, 0.795, 0.98]);
        assert!(plan_drag(&shelf, &hands, tall, &[], &|_| false).is_none());
    }

    #[test]
    fn the_push_path_leaves_the_edge_at_full_speed_and_stops_beyond_it() {
        let start = Isometry3::translation(0.1, 0.7, 0.8);
        for distance in [0.05, 0.3] {
            let (duration, path) = push_path(start, distance, 2.0);
            let y = |t: f64| path(2.0 + t).translation.y;
            let stop_at = duration - 0.1;
            // At the end of `distance`, at full speed.
            assert!((0.7 - y(stop_at) - distance).abs() < 1e-9, "{distance}");
            let h = 1e-6;
            let speed = (y(stop_at - h) - y(stop_at)) / h;
            assert!((speed - PUSH_SPEED).abs() < 1e-3, "{distance}: {speed} m/s");
            // Smooth start, forward all the way, a stop half the full-speed distance on.
            assert!(y(0.0) == 0.7 && y(0.001) > 0.7 - 1e-6);
            let ys: Vec<f64> = (0..=100).map(|k| y(duration * k as f64 / 100.0)).collect();
            assert!(ys.windows(2).all(|w| w[1] <= w[0]));
            assert!((0.7 - y(duration) - distance - 0.05 * PUSH_SPEED).abs() < 1e-9);
            assert_eq!(path(2.0 + duration).translation.x, 0.1);
        }
    }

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
