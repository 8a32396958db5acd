//! Where the gripper departs from the plain adaptive-synergy model: the linkage's
//! configuration-dependent distal transmission, commands that depend on the grasp mode, the
//! four-bar that keeps each distal phalanx parallel, and the torque limit of a commanded
//! scissor.

use hand_api::{HandError, SubstepIn, SubstepOut};
use nalgebra::DMatrix;
use synergy_hand::{SynergyHandModel, SynergyHooks, command_value, range_fraction};

use crate::grasp_mode::commanded_spread;
use crate::linkage;
use crate::model::{FINGERS, Finger};
use crate::options::GripperOptions;
use crate::parameters::SCISSOR_SQUEEZE_TORQUE;

/// Where one finger's linkage sits in the emulator's arrays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FingerLayout {
    /// Its tendon: the row of `R` and the actuator index.
    pub row: usize,
    /// Its proximal, middle and distal joints among the underactuated coordinates (columns of
    /// `R`).
    pub columns: [usize; 3],
    /// The same joints in the description's joint order.
    pub joints: [usize; 3],
}

/// Where one scissor joint (of finger B or C) sits in the emulator's arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ScissorLayout {
    /// Its slot among the model's direct joints.
    slot: usize,
    /// Its index in the description's joint order.
    joint: usize,
    lower: f64,
    upper: f64,
}

/// The gripper's [`SynergyHooks`], bound to one model's joint layout and to the options.
#[derive(Clone, Debug)]
pub struct RobotiqHooks {
    fingers: [FingerLayout; 3],
    scissor: [ScissorLayout; 2],
    options: GripperOptions,
}

impl RobotiqHooks {
    /// Finds the fingers' joints and the scissor joints by name.
    pub fn new(
        model: &SynergyHandModel,
        options: GripperOptions,
    ) -> Result<RobotiqHooks, HandError> {
        let d = &model.description;
        let missing = |joint: &str, what: &str| HandError::Model {
            file: d.urdf_source.clone(),
            element: format!("joint '{joint}'"),
            reason: format!("a Robotiq gripper needs this joint as {what}"),
        };
        let mut fingers = [FingerLayout {
            row: 0,
            columns: [0; 3],
            joints: [0; 3],
        }; 3];
        for (finger, layout) in FINGERS.into_iter().zip(fingers.iter_mut()) {
            for n in 0..3 {
                let name = finger.joint(n + 1);
                let joint = d
                    .joint_index(&name)
                    .ok_or_else(|| missing(&name, "an underactuated joint"))?;
                let column = model
                    .underactuated
                    .iter()
                    .position(|&u| u == joint)
                    .ok_or_else(|| missing(&name, "an underactuated joint"))?;
                layout.joints[n] = joint;
                layout.columns[n] = column;
            }
            let proximal = layout.columns[0];
            let r = &model.synergy.r;
            layout.row = (0..r.nrows())
                .find(|&row| r[(row, proximal)] != 0.0)
                .ok_or_else(|| missing(&finger.joint(1), "a joint of its finger's linkage"))?;
        }
        let mut scissor = [ScissorLayout {
            slot: 0,
            joint: 0,
            lower: 0.0,
            upper: 0.0,
        }; 2];
        for (finger, layout) in [Finger::B, Finger::C].into_iter().zip(scissor.iter_mut()) {
            let name = finger.base_joint();
            let (slot, (joint, lower, upper)) = model
                .direct_slot(&name)
                .ok_or_else(|| missing(&name, "a directly driven scissor joint"))?;
            *layout = ScissorLayout {
                slot,
                joint,
                lower,
                upper,
            };
        }
        Ok(RobotiqHooks {
            fingers,
            scissor,
            options,
        })
    }

    pub fn fingers(&self) -> &[FingerLayout; 3] {
        &self.fingers
    }

    pub fn options(&self) -> GripperOptions {
        self.options
    }
}

impl SynergyHooks for RobotiqHooks {
    /// The distal entry of each row follows the linkage's state ([`linkage::distal_ratio`]).
    fn transmission(&mut self, q_u: &[f64], r: &mut DMatrix<f64>) -> bool {
        for f in &self.fingers {
            let [proximal, middle, distal] = f.columns;
            r[(f.row, distal)] = linkage::distal_ratio(q_u[proximal], q_u[middle]);
        }
        true
    }

    /// The distal entry reaches [`linkage::DISTAL_CURL_RATIO`] (the curl weight is at most 1).
    fn transmission_bound(&self, r: &mut DMatrix<f64>) {
        for f in &self.fingers {
            let distal = f.columns[2];
            r[(f.row, distal)] = r[(f.row, distal)].abs().max(linkage::DISTAL_CURL_RATIO);
        }
    }

    /// Commands `[finger_a, finger_b, finger_c, scissor]`: each finger command (0 open,
    /// 1 closed: the position request g / 255) is its motor's reference, except in scissor
    /// mode, where the fingers stay open; the scissor joints take the mode's spread, or the
    /// `scissor` command's in scissor mode and with individual scissor control.
    fn map_command(
        &mut self,
        _dt: f64,
        command: &[f64],
        actuator_reference: &mut [f64],
        direct_reference: &mut [f64],
    ) {
        let flex = self.options.mode.flexes_fingers();
        for (i, f) in self.fingers.iter().enumerate() {
            actuator_reference[f.row] = if flex { command_value(command, i) } else { 0.0 };
        }
        let spread = match (
            self.options.mode.preset_spread(),
            self.options.individual_scissor,
        ) {
            (Some(preset), false) => preset,
            _ => commanded_spread(command_value(command, 3)),
        };
        for s in &self.scissor {
            direct_reference[s.slot] = range_fraction(spread, s.lower, s.upper);
        }
    }

    /// The four-bar: each distal spring's rest follows the proximal and middle angles
    /// ([`linkage::distal_rest`]). A commanded scissor squeezes with at most its motor's torque
    /// ([`SCISSOR_SQUEEZE_TORQUE`]): its servo's target stays within that torque of where the
    /// joint is.
    fn adjust_output(&mut self, input: &SubstepIn<'_>, output: &mut SubstepOut<'_>) {
        for f in &self.fingers {
            let [proximal, middle, distal] = f.joints;
            let rest = linkage::distal_rest(input.q[proximal], input.q[middle]);
            output.equilibrium[distal] += rest - output.target[distal];
            output.target[distal] = rest;
        }
        if self.options.scissor_commanded() {
            for s in &self.scissor {
                let reach = SCISSOR_SQUEEZE_TORQUE / output.stiffness[s.joint];
                let q = input.q[s.joint];
                output.target[s.joint] = q + (output.target[s.joint] - q).clamp(-reach, reach);
            }
        }
    }
}
