//! The emulator trait: what a hand computes every physics substep.

use crate::{HandConfig, HandDescription, HandError};

/// The state a hand sees every substep. Joint arrays follow [`HandDescription::joints`].
#[derive(Clone, Copy, Debug)]
pub struct SubstepIn<'a> {
    /// Simulated time at the start of the substep, s.
    pub time: f64,
    /// Substep length, s.
    pub dt: f64,
    /// The command (one entry per [`HandDescription::commands`]), clamped to `[0, 1]` by the host.
    pub command: &'a [f64],
    /// Joint positions, rad (synergy joints: the last reported actuator position).
    pub q: &'a [f64],
    /// Joint velocities, rad/s.
    pub qd: &'a [f64],
    /// Generalised contact torque on each joint, `J_jᵀ f_c` summed over the contacts of the
    /// links downstream of joint `j`, normal and friction forces included, N·m. Measured on the
    /// previous substep.
    pub contact_torque: &'a [f64],
}

/// What a hand returns every substep. The host applies to joint `j`
///
/// `τ_j = torque_j − stiffness_j (q_j − target_j) − damping_j q̇_j`
///
/// with the spring and damper integrated implicitly (so stiff springs on light links stay
/// stable) and `torque_j` explicitly.
#[derive(Debug)]
pub struct SubstepOut<'a> {
    pub torque: &'a mut [f64],
    pub stiffness: &'a mut [f64],
    pub target: &'a mut [f64],
    pub damping: &'a mut [f64],
    /// Actuator positions `s` (one per [`HandDescription::actuators`]).
    pub actuator_position: &'a mut [f64],
    /// Tendon forces `f`.
    pub tendon_force: &'a mut [f64],
    /// Tendon displacements `σ`.
    pub synergy: &'a mut [f64],
    /// The equilibrium posture the emulator predicts from the current contacts (per joint;
    /// for logging and tests).
    pub equilibrium: &'a mut [f64],
}

/// Owned buffers for every output array of a substep: the arrays a [`SubstepOut`] lends to the
/// emulator, kept between substeps.
#[derive(Clone, Debug, Default)]
pub struct SubstepOutputs {
    pub torque: Vec<f64>,
    pub stiffness: Vec<f64>,
    pub target: Vec<f64>,
    pub damping: Vec<f64>,
    pub equilibrium: Vec<f64>,
    pub actuator_position: Vec<f64>,
    pub tendon_force: Vec<f64>,
    pub synergy: Vec<f64>,
}

impl SubstepOutputs {
    /// Zeroed buffers for a hand of `joints` joints and `actuators` actuators.
    pub fn zeroed(joints: usize, actuators: usize) -> Self {
        let zeros = |n: usize| vec![0.0; n];
        SubstepOutputs {
            torque: zeros(joints),
            stiffness: zeros(joints),
            target: zeros(joints),
            damping: zeros(joints),
            equilibrium: zeros(joints),
            actuator_position: zeros(actuators),
            tendon_force: zeros(actuators),
            synergy: zeros(actuators),
        }
    }

    /// The buffers as the output of one substep.
    pub fn as_out(&mut self) -> SubstepOut<'_> {
        SubstepOut {
            torque: &mut self.torque,
            stiffness: &mut self.stiffness,
            target: &mut self.target,
            damping: &mut self.damping,
            actuator_position: &mut self.actuator_position,
            tendon_force: &mut self.tendon_force,
            synergy: &mut self.synergy,
            equilibrium: &mut self.equilibrium,
        }
    }
}

/// A hand emulator instance: one per trial.
pub trait HandEmulator: Send {
    fn description(&self) -> &HandDescription;
    fn substep(
        &mut self,
        input: &SubstepIn<'_>,
        output: &mut SubstepOut<'_>,
    ) -> Result<(), HandError>;
}

/// A hand that a plugin library exports with [`crate::export_hand!`].
pub trait HandPlugin: HandEmulator + Sized + 'static {
    /// The plugin's name (the `--hand NAME` users type).
    const NAME: &'static str;
    fn create(config: &HandConfig) -> Result<Self, HandError>;
}
