//! The robot a strategy drives: the hand on a moving base in the simulation, and its motion
//! primitives (speed-limited minimum-jerk moves, guarded approaches, closing, holding).

use grasp_geometry::PosedShape;
use grasp_sim::hand::runtime::{HandRuntime, Settling};
use grasp_sim::simulation::Simulation;
use nalgebra::{Isometry3, Point3, Translation3, Vector3};

use crate::compete::RunParams;
use crate::grasps::GraspFilter;
use crate::hand_shapes::{ClosingSweep, done_closing};
use crate::motion::min_jerk;
use crate::recorder::{Recorder, log_control_step};
pub(crate) use crate::trial::Stop;
use crate::trial::{Approach, ApproachStop, GuardedMover, guarded_move};

/// The agent's body: the simulation and the moving base it drives.
pub(crate) struct Robot<'a> {
    pub(crate) sim: Simulation,
    pub(crate) recorder: Option<Recorder>,
    pub(crate) time_limit: f64,
    pub(crate) params: &'a RunParams,
    pub(crate) grasp_frame: Isometry3<f64>,
    pub(crate) open: Vec<f64>,
    pub(crate) closed: Vec<f64>,
    /// Which grasps the hand can use in this scene.
    pub(crate) filter: GraspFilter,
    /// The collision shapes of the hand's base (its palm) in the grasp frame.
    pub(crate) palm: Vec<PosedShape>,
    /// Those of the whole hand closed, if it may push closed ([`closed_hand_shapes`]).
    pub(crate) closed_hand: Option<Vec<PosedShape>>,
    /// Where the hand's shapes pass while it closes, for the guarded approach.
    pub(crate) sweep: ClosingSweep,
    /// Hull points of each object's collision shapes, in its model frame.
    pub(crate) object_hulls: Vec<Vec<Point3<f64>>>,
}

impl GuardedMover for Robot<'_> {
    type Error = Stop;
    fn simulation(&self) -> &Simulation {
        &self.sim
    }
    fn run_to(
        &mut self,
        until: f64,
        path: &dyn Fn(f64) -> Isometry3<f64>,
    ) -> std::result::Result<(), Stop> {
        self.run_for(until - self.time(), path)
    }
}

impl Robot<'_> {
    pub(crate) fn time(&self) -> f64 {
        self.sim.world.time()
    }

    pub(crate) fn event(&mut self, name: &str, message: &str) -> std::result::Result<(), Stop> {
        let t = self.time();
        tracing::debug!("t = {t:.2} s: {name} {message}");
        if let Some(r) = self.recorder.as_mut() {
            r.event(t, name, message)?;
        }
        Ok(())
    }

    pub(crate) fn run_for(
        &mut self,
        duration: f64,
        wrist_at: &dyn Fn(f64) -> Isometry3<f64>,
    ) -> std::result::Result<(), Stop> {
        let until = (self.time() + duration).min(self.time_limit);
        let recorder = &mut self.recorder;
        self.sim
            .run_until(until, wrist_at, &mut |sim| log_control_step(recorder, sim))?;
        if self.time() >= self.time_limit - 1e-9 {
            return Err(Stop::TimeLimit);
        }
        Ok(())
    }

    /// Moves the wrist to `target` on a minimum-jerk path within the speed limits.
    pub(crate) fn move_wrist(&mut self, target: Isometry3<f64>) -> std::result::Result<(), Stop> {
        let (duration, path) = self.wrist_path(target);
        self.run_for(duration, &path)
    }

    /// The minimum-jerk path from the wrist's pose now to `target`, and its duration.
    pub(crate) fn wrist_path(
        &self,
        target: Isometry3<f64>,
    ) -> (f64, impl Fn(f64) -> Isometry3<f64> + use<>) {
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
    pub(crate) fn move_grasp_frame(
        &mut self,
        grasp: Isometry3<f64>,
    ) -> std::result::Result<(), Stop> {
        self.move_wrist(grasp * self.grasp_frame.inverse())
    }

    /// A guarded move: as [`Robot::move_grasp_frame`], but stops where the hand first touches
    /// something firmly (the arm of a real robot would stop on its wrist force sensor; a
    /// kinematic wrist would push on through). Returns whether it stopped on contact.
    pub(crate) fn approach_grasp_frame(
        &mut self,
        grasp: Isometry3<f64>,
    ) -> std::result::Result<bool, Stop> {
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

    /// Brings the hand to `grasp` as the trial does ([`crate::trial::Approach`]): a guarded move
    /// to it ([`Robot::approach_grasp_frame`]), then, for the guarded approach and unless the
    /// hand already presses on something, on along the grasp frame's z until it presses on
    /// something or its closing fingers would reach the support under object `i`
    /// ([`guarded_move`]). Returns whether it stopped on contact.
    pub(crate) fn reach_grasp(
        &mut self,
        i: usize,
        grasp: Isometry3<f64>,
    ) -> std::result::Result<bool, Stop> {
        let pressed = self.approach_grasp_frame(grasp)?;
        if pressed || self.params.approach != Approach::Guarded {
            return Ok(pressed);
        }
        let support = self.object_bottom(i);
        let sweep = self.sweep.clone();
        let (stop, travel) = guarded_move(self, &sweep, Some(support))?;
        self.event(
            "guarded",
            &format!("stopped ({stop:?}) after {travel:.3} m"),
        )?;
        Ok(stop == ApproachStop::Contact)
    }

    /// The height of the lowest point of object `i` (its support's top, where it rests), m.
    pub(crate) fn object_bottom(&self, i: usize) -> f64 {
        let pose = self.sim.world.object_pose(i);
        (self.object_hulls[i].iter())
            .map(|p| (pose * p).z)
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether the hand presses on anything harder than a light touch.
    pub(crate) fn hand_pushes(&self) -> bool {
        (self.sim.hand.as_ref()).is_some_and(HandRuntime::presses_firmly)
    }

    /// Opens the hand (or closes it, if `closed`), backs the wrist out to `outside` (a y in
    /// front of the shelf), then turns the hand and brings its grasp frame to `grasp` there; a
    /// closed hand then waits there until it is at rest, its fingers where they were when its
    /// shape was taken ([`closed_hand_shapes`]).
    pub(crate) fn hand_in_front(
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
    pub(crate) fn up_and_out(&mut self, lift: f64, outside: f64) -> std::result::Result<(), Stop> {
        let mut out = Isometry3::translation(0.0, 0.0, lift) * *self.sim.world.wrist();
        self.move_wrist(out)?;
        out.translation.vector.y = outside;
        self.move_wrist(out)
    }

    /// Whether the hand's base (its palm and everything welded to it) touches anything.
    pub(crate) fn palm_touches(&self) -> bool {
        self.sim
            .hand
            .as_ref()
            .is_some_and(|hand| hand.physics.contacts().iter().any(|c| c.body == 0))
    }

    pub(crate) fn hold(&mut self, duration: f64) -> std::result::Result<(), Stop> {
        let wrist = *self.sim.world.wrist();
        self.run_for(duration, &move |_| wrist)
    }

    pub(crate) fn set_closure(&mut self, closed: bool) {
        let command = if closed {
            self.closed.clone()
        } else {
            self.open.clone()
        };
        self.sim.hand.as_mut().expect("hand").set_command(&command);
    }

    /// Closes the hand and holds still until it comes to rest (0.1 s at rest, after 0.5 s at
    /// least and 3 s at most, as in the lift trial).
    pub(crate) fn close_hand(&mut self) -> std::result::Result<(), Stop> {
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
    pub(crate) fn shake(&mut self) -> std::result::Result<(), Stop> {
        let wrist = *self.sim.world.wrist();
        let t0 = self.time();
        self.run_for(0.8, &move |t| {
            let offset = 0.02 * (2.0 * std::f64::consts::TAU * (t - t0) / 0.4).sin();
            Isometry3::translation(offset, 0.0, 0.0) * wrist
        })
    }

    /// The centre of mass of object `i` in the world.
    pub(crate) fn object_centre(&self, i: usize) -> Vector3<f64> {
        self.sim.world.object_com(i)
    }
}
