//! The generic adaptive-synergy emulator and the hooks through which a hand departs from it.

use adaptive_synergy::{ActuatorServo, SynergyModel};
use hand_api::{HandDescription, HandEmulator, HandError, JointRole, SubstepIn, SubstepOut};
use nalgebra::DMatrix;

use crate::SynergyHandModel;

/// The points where a hand departs from the plain adaptive-synergy model.
pub trait SynergyHooks: Send + 'static {
    /// A configuration-dependent transmission: write `R(q_u)` into `r` (shaped `n_a × n_u`,
    /// holding the current R) and return `true`; return `false` to keep R.
    fn transmission(&mut self, q_u: &[f64], r: &mut DMatrix<f64>) -> bool {
        let _ = (q_u, r);
        false
    }

    /// Maps the (clamped) command to actuator position references (`n_a`) and direct-joint
    /// references in `[0, 1]` of their range (`n_d`), once every substep of `dt` seconds (a
    /// rate limit moves a reference by at most `rate · dt`). Default: the first `n_a` commands
    /// drive the actuators, the rest the direct joints, in order.
    fn map_command(
        &mut self,
        dt: f64,
        command: &[f64],
        actuator_reference: &mut [f64],
        direct_reference: &mut [f64],
    ) {
        let _ = dt;
        let n_a = actuator_reference.len();
        for (i, r) in actuator_reference.iter_mut().enumerate() {
            *r = command.get(i).copied().unwrap_or(0.0);
        }
        for (i, r) in direct_reference.iter_mut().enumerate() {
            *r = command.get(n_a + i).copied().unwrap_or(0.0);
        }
    }

    /// Adjusts the substep's outputs once the generic joint laws have set them: a spring whose
    /// rest follows other joints (a linkage), a servo whose reach a motor's torque limits.
    /// Default: nothing.
    fn adjust_output(&mut self, input: &SubstepIn<'_>, output: &mut SubstepOut<'_>) {
        let _ = (input, output);
    }

    /// The largest magnitude of each entry of a configuration-dependent `R` over the joints'
    /// ranges, written into `r` (which holds the constant R's): what bounds the torque a
    /// tendon can put on a joint, which the host compares contact forces with
    /// (`JointSpec::torque_max`). Default: the constant R.
    fn transmission_bound(&self, r: &mut DMatrix<f64>) {
        let _ = r;
    }
}

/// The plain model: constant R, commands straight to the actuators.
pub struct NoHooks;
impl SynergyHooks for NoHooks {}

/// Where `value` lies in `[lower, upper]`, clamped to [0, 1]: a direct joint's reference for
/// [`SynergyHooks::map_command`] (0 for an empty range).
pub fn range_fraction(value: f64, lower: f64, upper: f64) -> f64 {
    if upper > lower {
        ((value - lower) / (upper - lower)).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Entry `i` of a command, in [0, 1]; a missing or non-finite entry counts as 0 (for
/// [`SynergyHooks::map_command`]).
pub fn command_value(command: &[f64], i: usize) -> f64 {
    command
        .get(i)
        .copied()
        .filter(|v| v.is_finite())
        .unwrap_or(0.0)
        .clamp(0.0, 1.0)
}

/// The generic adaptive-synergy emulator.
pub struct SynergyHand<H: SynergyHooks = NoHooks> {
    model: SynergyHandModel,
    synergy: SynergyModel,
    servos: Vec<ActuatorServo>,
    /// (matched joint, its partner's slot among the underactuated coordinates, ratio).
    matched: Vec<(usize, usize, f64, f64)>,
    synergy_joints: Vec<(usize, usize)>,
    hooks: H,
    // Scratch buffers, sized once.
    q_u: Vec<f64>,
    tau_u: Vec<f64>,
    sigma: Vec<f64>,
    tendon: Vec<f64>,
    q_eq: Vec<f64>,
    r: DMatrix<f64>,
    actuator_reference: Vec<f64>,
    direct_reference: Vec<f64>,
}

impl SynergyHand<NoHooks> {
    pub fn new(model: SynergyHandModel) -> Result<Self, HandError> {
        Self::with_hooks(model, NoHooks)
    }
}

impl<H: SynergyHooks> SynergyHand<H> {
    /// The emulator of `model` with `hooks`; the description states the hand's stall forces
    /// and joint torque limits (`crate::holding`).
    pub fn with_hooks(mut model: SynergyHandModel, hooks: H) -> Result<Self, HandError> {
        let synergy = SynergyModel::new(model.synergy.clone()).map_err(|e| HandError::Synergy {
            file: model.description.urdf_source.clone(),
            reason: e.to_string(),
        })?;
        // The R the emulator uses (rows normalised if asked for).
        let mut r_bound = synergy.r().clone();
        hooks.transmission_bound(&mut r_bound);
        let direct: Vec<usize> = model.direct.iter().map(|&(j, _, _)| j).collect();
        crate::holding::state_strength(
            &mut model.description,
            &model.synergy,
            &r_bound,
            &model.limits,
            (&model.underactuated, &direct),
            model.direct_kp,
        );
        let description = &model.description;
        let mut matched = Vec::new();
        let mut synergy_joints = Vec::new();
        for (i, j) in description.joints.iter().enumerate() {
            match &j.role {
                JointRole::Matched {
                    partner,
                    ratio,
                    offset,
                } => {
                    let partner_index = description
                        .joint_index(partner)
                        .expect("validated description");
                    // Matched to a direct joint: its contact torque goes to the direct servo, which
                    // needs no folding.
                    if let Some(slot) = model.underactuated.iter().position(|&u| u == partner_index)
                    {
                        matched.push((i, slot, *ratio, *offset));
                    }
                }
                JointRole::Synergy { actuator } => synergy_joints.push((i, *actuator)),
                _ => {}
            }
        }
        let (n_a, n_u) = (synergy.n_a(), synergy.n_u());
        let servos = (0..n_a)
            .map(|_| ActuatorServo::new(model.servo, model.servo.lower))
            .collect();
        Ok(SynergyHand {
            r: synergy.r().clone(),
            synergy,
            servos,
            matched,
            synergy_joints,
            hooks,
            q_u: vec![0.0; n_u],
            tau_u: vec![0.0; n_u],
            sigma: vec![0.0; n_a],
            tendon: vec![0.0; n_u],
            q_eq: vec![0.0; n_u],
            actuator_reference: vec![0.0; n_a],
            direct_reference: vec![0.0; model.direct.len()],
            model,
        })
    }

    pub fn model(&self) -> &SynergyHandModel {
        &self.model
    }

    pub fn synergy(&self) -> &SynergyModel {
        &self.synergy
    }

    pub fn hooks(&self) -> &H {
        &self.hooks
    }

    fn check_lengths(
        &self,
        input: &SubstepIn<'_>,
        output: &SubstepOut<'_>,
    ) -> Result<(), HandError> {
        let n_j = self.model.description.joints.len();
        let n_a = self.synergy.n_a();
        let n_cmd = self.model.description.commands.len();
        let checks = [
            ("command", input.command.len(), n_cmd),
            ("q", input.q.len(), n_j),
            ("qd", input.qd.len(), n_j),
            ("contact_torque", input.contact_torque.len(), n_j),
            ("torque", output.torque.len(), n_j),
            ("stiffness", output.stiffness.len(), n_j),
            ("target", output.target.len(), n_j),
            ("damping", output.damping.len(), n_j),
            ("equilibrium", output.equilibrium.len(), n_j),
            ("actuator_position", output.actuator_position.len(), n_a),
            ("tendon_force", output.tendon_force.len(), n_a),
            ("synergy", output.synergy.len(), n_a),
        ];
        for (what, got, expected) in checks {
            if got != expected {
                return Err(HandError::BufferLength {
                    what,
                    expected,
                    got,
                });
            }
        }
        Ok(())
    }
}

impl<H: SynergyHooks> HandEmulator for SynergyHand<H> {
    fn description(&self) -> &HandDescription {
        &self.model.description
    }

    fn substep(
        &mut self,
        input: &SubstepIn<'_>,
        output: &mut SubstepOut<'_>,
    ) -> Result<(), HandError> {
        self.check_lengths(input, output)?;
        if !(input.dt > 0.0 && input.dt.is_finite()) {
            return Err(HandError::Other(format!(
                "invalid substep length {}",
                input.dt
            )));
        }
        let joints = &self.model.description.joints;

        // 1. Command → actuator references → actuator positions (motor servo) → σ.
        self.hooks.map_command(
            input.dt,
            input.command,
            &mut self.actuator_reference,
            &mut self.direct_reference,
        );
        for (i, servo) in self.servos.iter_mut().enumerate() {
            servo.step(self.actuator_reference[i], input.dt);
            let s = servo.position();
            output.actuator_position[i] = s;
            self.sigma[i] = self.model.sigma_scaling[i] * (s - self.model.sigma_offset[i]);
        }

        // 2. Underactuated coordinates and their generalised contact torques; a matched joint's
        //    torque counts toward its partner by the chain rule (q_m = ratio q_p + offset).
        for (slot, &j) in self.model.underactuated.iter().enumerate() {
            self.q_u[slot] = input.q[j];
            self.tau_u[slot] = input.contact_torque[j];
        }
        for &(m, slot, ratio, _) in &self.matched {
            self.tau_u[slot] += ratio * input.contact_torque[m];
        }

        // 3. R(q), tendon force, equilibrium.
        if self.hooks.transmission(&self.q_u, &mut self.r) {
            self.synergy
                .set_transmission(&self.r)
                .map_err(|e| HandError::Synergy {
                    file: self.model.description.urdf_source.clone(),
                    reason: e.to_string(),
                })?;
        }
        self.synergy
            .tendon_force(&self.sigma, &self.tau_u, output.tendon_force);
        self.synergy
            .tendon_torques(output.tendon_force, &mut self.tendon);
        self.synergy
            .equilibrium(output.tendon_force, &self.tau_u, &mut self.q_eq);
        output.synergy.copy_from_slice(&self.sigma);

        // 4. Joint laws. The diagonal of E is the host's implicit spring; any off-diagonal
        //    coupling is applied explicitly.
        for (j, joint) in joints.iter().enumerate() {
            output.torque[j] = 0.0;
            output.stiffness[j] = 0.0;
            output.target[j] = input.q[j];
            output.damping[j] = joint.damping;
            output.equilibrium[j] = input.q[j];
        }
        let e = self.synergy.e();
        let q_rest = self.synergy.q_rest();
        for (slot, &j) in self.model.underactuated.iter().enumerate() {
            let mut coupling = 0.0;
            for (k, q_k) in self.q_u.iter().enumerate() {
                if k != slot {
                    coupling -= e[(slot, k)] * (q_k - q_rest[k]);
                }
            }
            output.torque[j] = self.tendon[slot] + coupling;
            output.stiffness[j] = e[(slot, slot)];
            output.target[j] = q_rest[slot];
            output.equilibrium[j] = self.q_eq[slot];
        }
        for (d, &(j, lower, upper)) in self.model.direct.iter().enumerate() {
            let c = self.direct_reference[d].clamp(0.0, 1.0);
            output.stiffness[j] = self.model.direct_kp;
            output.target[j] = lower + c * (upper - lower);
            output.damping[j] = joints[j].damping + self.model.direct_kd;
            output.equilibrium[j] = output.target[j];
        }
        for &(m, slot, ratio, offset) in &self.matched {
            output.equilibrium[m] = ratio * self.q_eq[slot] + offset;
        }
        for &(j, actuator) in &self.synergy_joints {
            output.equilibrium[j] = output.actuator_position[actuator];
        }
        self.hooks.adjust_output(input, output);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_entries_and_range_fractions_stay_in_the_unit_interval() {
        let command = [0.25, f64::NAN, 7.0, -1.0];
        let entries: Vec<f64> = (0..5).map(|i| command_value(&command, i)).collect();
        assert_eq!(entries, [0.25, 0.0, 1.0, 0.0, 0.0]);

        assert_eq!(range_fraction(0.5, -1.0, 1.0), 0.75);
        assert_eq!(range_fraction(2.0, -1.0, 1.0), 1.0);
        assert_eq!(range_fraction(-2.0, -1.0, 1.0), 0.0);
        // An empty (or inverted) range has one position, its lower end.
        assert_eq!(range_fraction(0.3, 0.5, 0.5), 0.0);
        assert_eq!(range_fraction(0.3, 1.0, -1.0), 0.0);
    }
}
