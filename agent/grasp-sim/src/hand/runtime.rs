//! A hand at run time: its emulator (in process or behind the plugin ABI), its bodies in the
//! physics world and the per-substep exchange between them.

use hand_api::{HandEmulator, JointRole, SubstepIn};

use crate::hand::model::HandModel;
use crate::hand::physics::HandPhysics;
use crate::world::SimWorld;

/// Why a hand could not compute a substep. The trial that sees it ends as an error; the agent
/// carries on with the next trial.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HandFault {
    #[error("hand '{hand}' failed at t = {time:.3} s: {reason}")]
    Emulator {
        hand: String,
        time: f64,
        reason: String,
    },
    #[error("hand '{hand}' returned a non-finite {what} for joint '{joint}' at t = {time:.3} s")]
    NonFinite {
        hand: String,
        time: f64,
        what: &'static str,
        joint: String,
    },
    #[error("hand '{hand}' returned a negative {what} ({value}) for joint '{joint}'")]
    Negative {
        hand: String,
        what: &'static str,
        joint: String,
        value: f64,
    },
}

/// What the emulator returned on the last substep.
pub type HandOutputs = hand_api::SubstepOutputs;

/// Total contact force on the hand that stops a guarded move, N.
pub const GUARD_FORCE: f64 = 15.0;
/// Penetration of the hand into anything that stops a guarded move, m.
pub const GUARD_DEPTH: f64 = 0.004;

pub struct HandRuntime {
    pub model: HandModel,
    pub physics: HandPhysics,
    emulator: Box<dyn HandEmulator>,
    command: Vec<f64>,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub contact_torque: Vec<f64>,
    pub outputs: HandOutputs,
    synergy_joints: Vec<(usize, usize)>,
}

impl HandRuntime {
    /// The position of the joint named `name`, or None if the hand has no such joint.
    pub fn joint_position(&self, name: &str) -> Option<f64> {
        self.model.description.joint_index(name).map(|j| self.q[j])
    }

    pub fn new(
        model: HandModel,
        emulator: Box<dyn HandEmulator>,
        world: &mut SimWorld,
    ) -> crate::Result<Self> {
        let physics = HandPhysics::build(&model, world)?;
        let d = &model.description;
        let (n_j, n_a) = (d.joints.len(), d.actuators.len());
        let synergy_joints = d
            .joints
            .iter()
            .enumerate()
            .filter_map(|(i, j)| match j.role {
                JointRole::Synergy { actuator } => Some((i, actuator)),
                _ => None,
            })
            .collect();
        let zeros = |n: usize| vec![0.0; n];
        Ok(HandRuntime {
            command: d.open_command.clone(),
            q: zeros(n_j),
            qd: zeros(n_j),
            contact_torque: zeros(n_j),
            outputs: HandOutputs::zeroed(n_j, n_a),
            synergy_joints,
            physics,
            emulator,
            model,
        })
    }

    pub fn name(&self) -> &str {
        &self.model.description.name
    }

    /// Whether the hand presses on anything harder than a light touch (a guarded move stops
    /// there, as a real arm stops on its wrist force sensor): the contact forces of the last
    /// substep add up to more than [`GUARD_FORCE`], or a contact is deeper than
    /// [`GUARD_DEPTH`].
    pub fn presses_firmly(&self) -> bool {
        let contacts = self.physics.contacts();
        let force: f64 = contacts.iter().map(|c| c.contact.force.norm()).sum();
        let depth = contacts.iter().map(|c| c.contact.depth).fold(0.0, f64::max);
        force > GUARD_FORCE || depth > GUARD_DEPTH
    }

    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// Sets the command, each entry clamped to [0, 1]; a NaN entry is treated as 0.
    pub fn set_command(&mut self, command: &[f64]) {
        for (c, v) in self.command.iter_mut().zip(command) {
            *c = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        }
    }

    /// One substep of the hand: state and contact torques from the physics, the emulator's joint
    /// law back into it. Call between `SimWorld::begin_substep` and `finish_substep`.
    pub fn substep(&mut self, world: &mut SimWorld) -> Result<(), HandFault> {
        self.physics.read_state(world, &mut self.q, &mut self.qd);
        for &(j, a) in &self.synergy_joints {
            self.q[j] = self.outputs.actuator_position[a];
        }
        self.physics.harvest_contacts(world);
        self.physics.contact_torques(&mut self.contact_torque);
        let time = world.time();
        let input = SubstepIn {
            time,
            dt: world.config.substep,
            command: &self.command,
            q: &self.q,
            qd: &self.qd,
            contact_torque: &self.contact_torque,
        };
        let mut output = self.outputs.as_out();
        let hand = &self.model.description.name;
        self.emulator
            .substep(&input, &mut output)
            .map_err(|e| HandFault::Emulator {
                hand: hand.clone(),
                time,
                reason: e.to_string(),
            })?;
        self.check_outputs(time)?;
        let o = &self.outputs;
        self.physics.apply(
            world,
            &self.q,
            &o.torque,
            &o.stiffness,
            &o.target,
            &o.damping,
        );
        Ok(())
    }

    fn check_outputs(&self, time: f64) -> Result<(), HandFault> {
        let d = &self.model.description;
        let o = &self.outputs;
        let per_joint: [(&'static str, &Vec<f64>, bool); 4] = [
            ("torque", &o.torque, false),
            ("stiffness", &o.stiffness, true),
            ("spring target", &o.target, false),
            ("damping", &o.damping, true),
        ];
        for (what, values, non_negative) in per_joint {
            for (j, &v) in values.iter().enumerate() {
                if !v.is_finite() {
                    return Err(HandFault::NonFinite {
                        hand: d.name.clone(),
                        time,
                        what,
                        joint: d.joints[j].name.clone(),
                    });
                }
                if non_negative && v < 0.0 {
                    return Err(HandFault::Negative {
                        hand: d.name.clone(),
                        what,
                        joint: d.joints[j].name.clone(),
                        value: v,
                    });
                }
            }
        }
        for (a, &f) in o.tendon_force.iter().enumerate() {
            if !f.is_finite() {
                return Err(HandFault::NonFinite {
                    hand: d.name.clone(),
                    time,
                    what: "tendon force",
                    joint: d.actuators[a].name.clone(),
                });
            }
        }
        Ok(())
    }
}

/// Tells when a closing hand has come to rest: every joint slower than 0.05 rad/s and every
/// actuator (whose servo settles slowly, the fingers following it) moving less than 1e-3 in a
/// control step.
pub struct Settling {
    previous: Vec<f64>,
    since: Option<f64>,
}

impl Settling {
    pub fn new(hand: &HandRuntime) -> Self {
        Settling {
            previous: hand.outputs.actuator_position.clone(),
            since: None,
        }
    }

    /// Call after each control step, at simulated time `t`: how long the hand has been at
    /// rest, or `None` while it moves.
    pub fn update(&mut self, hand: &HandRuntime, t: f64) -> Option<f64> {
        let still = hand.qd.iter().all(|v| v.abs() < 0.05);
        let actuators = &hand.outputs.actuator_position;
        let servo_done = actuators
            .iter()
            .zip(&self.previous)
            .all(|(a, b)| (a - b).abs() < 1e-3);
        self.previous.clone_from(actuators);
        self.since = match (still && servo_done, self.since) {
            (true, None) => Some(t),
            (true, since) => since,
            (false, _) => None,
        };
        self.since.map(|since| t - since)
    }
}
