//! Where the ReFlex departs from the plain adaptive-synergy model: its transmission depends on
//! the flexure angle, and one preshape command drives both swivels.

use std::f64::consts::FRAC_PI_2;

use hand_api::HandError;
use nalgebra::DMatrix;
use synergy_hand::{SynergyHandModel, SynergyHooks, command_value, range_fraction};

use crate::model::{self, FINGER_COUNT};
use crate::tendon_transmission::distal_ratio;

/// The wire offset of the competition's emulator: `σ = k_s (q_wire + 0.1)` and the wire's
/// reference is `1 − 0.1 − f` for its finger command `f` (1 open), i.e. `c − 0.1` for this
/// project's `c = 1 − f` (spec §3.4). The wire stops at 0, so σ ∈ [0.1 k_s, k_s].
pub const WIRE_OFFSET: f64 = 0.1;

/// The ReFlex's [`SynergyHooks`], bound to the joint layout of one hand model.
#[derive(Clone, Debug)]
pub struct ReflexHooks {
    /// Per finger: the row of `R` (its tendon) and the column of its flexure.
    tendons: [(usize, usize); FINGER_COUNT],
    /// Per swivel: its slot among the direct joints, its limits and the sign of its angle
    /// (`preshape_1` = +π/2 p, `preshape_2` = −π/2 p).
    swivels: [(usize, f64, f64, f64); 2],
}

impl ReflexHooks {
    /// Finds the tendons and swivels by joint name in a model read from a ReFlex URDF.
    pub fn new(model: &SynergyHandModel) -> Result<ReflexHooks, HandError> {
        let d = &model.description;
        let missing = |joint: &str, what: &str| HandError::Model {
            file: d.urdf_source.clone(),
            element: format!("joint '{joint}'"),
            reason: format!("a ReFlex needs this joint as {what}"),
        };
        let r = &model.synergy.r;
        let mut tendons = [(0, 0); FINGER_COUNT];
        for (finger, tendon) in (1..=FINGER_COUNT).zip(tendons.iter_mut()) {
            let name = model::distal_joint(finger);
            let column = model
                .underactuated_column(&name)
                .ok_or_else(|| missing(&name, "an underactuated joint"))?;
            let row = (0..r.nrows())
                .find(|&row| r[(row, column)] != 0.0)
                .ok_or_else(|| missing(&name, "a joint of a tendon's transmission"))?;
            *tendon = (row, column);
        }
        let mut swivels = [(0, 0.0, 0.0, 0.0); 2];
        for (finger, swivel) in (1..=2).zip(swivels.iter_mut()) {
            let name = model::preshape_joint(finger);
            let (slot, (_, lower, upper)) = model
                .direct_slot(&name)
                .ok_or_else(|| missing(&name, "a directly driven joint"))?;
            let sign = if finger == 1 { 1.0 } else { -1.0 };
            *swivel = (slot, lower, upper, sign);
        }
        Ok(ReflexHooks { tendons, swivels })
    }
}

impl SynergyHooks for ReflexHooks {
    /// `R(θ₂)`: each tendon's flexure entry follows the flexure angle (Birglen et al. 2007).
    fn transmission(&mut self, q_u: &[f64], r: &mut DMatrix<f64>) -> bool {
        for &(row, column) in &self.tendons {
            r[(row, column)] = distal_ratio(q_u[column]);
        }
        true
    }

    /// The flexure entry's largest value over the flexure's range
    /// ([`crate::model::DISTAL_LIMITS`]), sampled every milliradian.
    fn transmission_bound(&self, r: &mut DMatrix<f64>) {
        let (lower, upper) = crate::model::DISTAL_LIMITS;
        let samples = ((upper - lower) / 1e-3).ceil() as usize;
        let largest = (0..=samples)
            .map(|i| distal_ratio(lower + (upper - lower) * i as f64 / samples as f64).abs())
            .fold(0.0, f64::max);
        for &(row, column) in &self.tendons {
            r[(row, column)] = r[(row, column)].abs().max(largest);
        }
    }

    /// Commands `[finger_1, finger_2, finger_3, preshape]`: finger `c` (0 open, 1 closed) gives
    /// the wire reference `c − 0.1`; preshape `p` (0 power, 1 pinch) turns the swivels to
    /// `±π/2 p`.
    fn map_command(
        &mut self,
        _dt: f64,
        command: &[f64],
        actuator_reference: &mut [f64],
        direct_reference: &mut [f64],
    ) {
        for (finger, &(row, _)) in self.tendons.iter().enumerate() {
            actuator_reference[row] = command_value(command, finger) - WIRE_OFFSET;
        }
        let preshape = command_value(command, FINGER_COUNT);
        for &(slot, lower, upper, sign) in &self.swivels {
            let angle = sign * FRAC_PI_2 * preshape;
            direct_reference[slot] = range_fraction(angle, lower, upper);
        }
    }
}
