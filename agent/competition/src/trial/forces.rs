//! Force sanity: the peak contact force on each hand link over a trial, against the largest
//! force the hand's actuators could hold there in a quasi-static grasp, and the actuators'
//! effort.
//!
//! A link's bound at a control step is the largest, over the simulated joints between the
//! palm and the link, of what joint `j` holds (`JointSpec::torque_max`, stated by the hand)
//! divided by the distance from `j`'s axis to where the link's contact force acts (the
//! contact points weighted by their forces' magnitudes); a prismatic joint's holding force is
//! the bound itself. A force at distance `d` from an axis exerts at most `F d` about it, so a
//! joint that holds `τ` can hold at most `τ / d` there if the force is perpendicular and more
//! otherwise: the bound is the largest force the actuators could legitimately hold, never an
//! underestimate at the contact point. A matched joint holds what its partner holds divided
//! by `|ratio|` (the chain rule of its coupling); a passive joint holds nothing by itself.
//! Links moved by no joint (the palm) carry the arm's push and are reported without a bound.

use std::collections::BTreeMap;

use grasp_sim::hand::model::{HandModel, JointKind};
use grasp_sim::hand::runtime::HandRuntime;
use grasp_sim::simulation::Simulation;
use hand_api::JointRole;
use nalgebra::Vector3;
use serde::Serialize;

/// A trial whose contact force on some link exceeds its quasi-static bound by more than this
/// factor is flagged as unphysical.
pub const UNPHYSICAL_FORCE_RATIO: f64 = 3.0;

/// The peak contact force on one link that a joint moves, and its quasi-static bound.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinkForce {
    /// The largest norm of the summed contact force on the link at a control step, N.
    pub peak_n: f64,
    /// The bound at the contact point of that peak, N; `None`: unbounded (a joint between the
    /// palm and the link states no torque limit).
    pub bound_n: Option<f64>,
    /// The largest force-to-bound ratio over the control steps (at least `peak_n / bound_n`,
    /// as the bound moves with the contact point); `None` when unbounded.
    pub ratio: Option<f64>,
}

/// One actuator's effort over a trial.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActuatorEffort {
    pub name: String,
    /// The largest tendon force at a control step, in the emulator's units (as `tendon_force`).
    pub peak_tendon_force: f64,
    /// The motor's stall force in the same units; `None`: none stated.
    pub tendon_force_max: Option<f64>,
}

/// The control step at which a link's force was furthest beyond its bound.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorstForce {
    pub link: String,
    pub force_n: f64,
    pub bound_n: f64,
    pub ratio: f64,
    pub time_s: f64,
}

/// Contact forces and actuator effort over a trial, sampled at every control step (the
/// contact forces of its last physics substep).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ForceReport {
    /// Links that a joint moves, by link name (a body's first link).
    pub links: BTreeMap<String, LinkForce>,
    /// Peak contact force on the links fixed to the wrist (the palm), N: the arm's push, not
    /// bounded by the hand's actuators.
    pub palm: BTreeMap<String, f64>,
    pub actuators: Vec<ActuatorEffort>,
    /// Some link's force exceeded [`UNPHYSICAL_FORCE_RATIO`] times its bound.
    pub unphysical: bool,
    /// The largest force-to-bound ratio of the trial, if any bounded link was touched.
    pub worst: Option<WorstForce>,
}

/// The holding torque of every simulated joint of `model`, about its simulated axis: N·m for
/// a revolute joint, N for a prismatic one; `None`: unbounded.
pub fn joint_holding(model: &HandModel) -> Vec<Option<f64>> {
    let d = &model.description;
    let stated = |j: usize| d.joints[j].torque_max;
    model
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let on_q = match &d.joints[j].role {
                JointRole::Underactuated | JointRole::Direct => stated(j),
                JointRole::Matched { partner, ratio, .. } => {
                    d.joint_index(partner).and_then(stated).map(|t| {
                        if *ratio == 0.0 {
                            f64::INFINITY
                        } else {
                            t / ratio.abs()
                        }
                    })
                }
                JointRole::Passive => Some(0.0),
                JointRole::Synergy { .. } | JointRole::Locked => None,
            };
            // A merged rolling-contact pair turns by `scale` times its coordinate.
            on_q.map(|t| t / joint.scale)
        })
        .collect()
}

/// The largest force joint `holding` (about `axis` through `point`, or along `axis`) can hold
/// at `at`.
pub fn joint_force_bound(
    kind: JointKind,
    holding: f64,
    point: &Vector3<f64>,
    axis: &Vector3<f64>,
    at: &Vector3<f64>,
) -> f64 {
    match kind {
        JointKind::Prismatic => holding,
        JointKind::Revolute => {
            let distance = (at - point).cross(&axis.normalize()).norm();
            if distance > 0.0 {
                holding / distance
            } else {
                f64::INFINITY
            }
        }
    }
}

/// Tracks a trial's contact forces and actuator effort.
pub(crate) struct ForceMeter {
    holding: Vec<Option<f64>>,
    links: Vec<Option<LinkForce>>,
    palm: Vec<bool>,
    report: ForceReport,
}

impl ForceMeter {
    pub(crate) fn new(model: &HandModel) -> ForceMeter {
        let d = &model.description;
        ForceMeter {
            holding: joint_holding(model),
            links: vec![None; model.bodies.len()],
            palm: (0..model.bodies.len())
                .map(|b| model.joint_chain(b).is_empty())
                .collect(),
            report: ForceReport {
                actuators: d
                    .actuators
                    .iter()
                    .map(|a| ActuatorEffort {
                        name: a.name.clone(),
                        peak_tendon_force: 0.0,
                        tendon_force_max: a.tendon_force_max,
                    })
                    .collect(),
                ..ForceReport::default()
            },
        }
    }

    /// The quasi-static bound of `body` for a force at `at`; `None`: unbounded.
    fn bound(
        &self,
        sim: &Simulation,
        hand: &HandRuntime,
        body: usize,
        at: &Vector3<f64>,
    ) -> Option<f64> {
        let mut bound = 0.0_f64;
        for j in hand.model.joint_chain(body) {
            let joint = &hand.model.joints[j];
            let frame = hand.physics.body_pose(&sim.world, joint.parent_body) * joint.origin;
            let axis = frame.rotation * joint.axis.into_inner();
            let holding = self.holding[j]?;
            bound = bound.max(joint_force_bound(
                joint.kind,
                holding,
                &frame.translation.vector,
                &axis,
                at,
            ));
        }
        bound.is_finite().then_some(bound)
    }

    /// Reads the contact forces and tendon forces of the control step that just ended.
    pub(crate) fn sample(&mut self, sim: &Simulation) {
        let Some(hand) = sim.hand.as_ref() else {
            return;
        };
        for (effort, f) in self
            .report
            .actuators
            .iter_mut()
            .zip(&hand.outputs.tendon_force)
        {
            effort.peak_tendon_force = effort.peak_tendon_force.max(f.abs());
        }
        // Per body: the summed force, and the contact points weighted by force magnitude.
        let n = hand.model.bodies.len();
        let mut force = vec![Vector3::zeros(); n];
        let mut weighted = vec![(Vector3::zeros(), 0.0); n];
        for c in hand.physics.contacts() {
            force[c.body] += c.contact.force;
            let m = c.contact.force.norm();
            weighted[c.body].0 += c.contact.point * m;
            weighted[c.body].1 += m;
        }
        let time = sim.world.time();
        for body in 0..n {
            let (sum, weight) = weighted[body];
            let f = force[body].norm();
            if weight <= 0.0 {
                continue;
            }
            let name = &hand.model.bodies[body].name;
            if self.palm[body] {
                let peak = self.report.palm.entry(name.clone()).or_insert(0.0);
                *peak = peak.max(f);
                continue;
            }
            let bound = self.bound(sim, hand, body, &(sum / weight));
            let ratio = bound.map(|b| f / b);
            let link = self.links[body].get_or_insert(LinkForce {
                peak_n: 0.0,
                bound_n: bound,
                ratio,
            });
            if f > link.peak_n {
                link.peak_n = f;
                link.bound_n = bound;
            }
            if let Some(r) = ratio {
                link.ratio = Some(link.ratio.map_or(r, |worst| worst.max(r)));
                let worse = self.report.worst.as_ref().is_none_or(|w| r > w.ratio);
                if worse && f > 0.0 {
                    self.report.worst = Some(WorstForce {
                        link: name.clone(),
                        force_n: f,
                        bound_n: bound.expect("a ratio has a bound"),
                        ratio: r,
                        time_s: time,
                    });
                }
            }
        }
    }

    /// The report of the trial so far.
    pub(crate) fn report(&self, model: &HandModel) -> ForceReport {
        let mut report = self.report.clone();
        for (body, link) in self.links.iter().enumerate() {
            if let Some(link) = link {
                report
                    .links
                    .insert(model.bodies[body].name.clone(), link.clone());
            }
        }
        report.unphysical = report
            .worst
            .as_ref()
            .is_some_and(|w| w.ratio > UNPHYSICAL_FORCE_RATIO);
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lever_holds_its_torque_over_the_distance_from_its_axis() {
        // A joint about z through (0.1, 0, 0) that holds 2 N·m: 40 N at 5 cm from the axis,
        // wherever along the axis the force acts.
        let (point, axis) = (Vector3::new(0.1, 0.0, 0.0), Vector3::new(0.0, 0.0, 3.0));
        let bound =
            |at: Vector3<f64>| joint_force_bound(JointKind::Revolute, 2.0, &point, &axis, &at);
        assert!((bound(Vector3::new(0.1, 0.05, 0.0)) - 40.0).abs() < 1e-12);
        assert!((bound(Vector3::new(0.13, 0.04, 0.7)) - 40.0).abs() < 1e-12);
        // Twice as far, half the force; on the axis, unbounded.
        assert!((bound(Vector3::new(0.1, -0.1, 0.0)) - 20.0).abs() < 1e-12);
        assert_eq!(bound(Vector3::new(0.1, 0.0, 0.2)), f64::INFINITY);
        // A prismatic joint holds its force wherever it acts.
        let slide = joint_force_bound(JointKind::Prismatic, 7.0, &point, &axis, &Vector3::zeros());
        assert_eq!(slide, 7.0);
    }
}
