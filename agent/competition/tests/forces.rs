//! The trial's force check on the SoftHand: its contacts stay within what its actuator can
//! hold, and the same hand stating far less strength than its joint laws apply is flagged. (One
//! hand crate per test binary: each exports the plugin's C symbols. The Reflex-like and
//! Robotiq-like hands check their forces in their own crates' lift tests.)

use competition::hand_shapes::ClosingSweep;
use competition::trial::{TrialParams, TrialReport, TrialSetup, UNPHYSICAL_FORCE_RATIO, run_trial};
use grasp_sim::{RollingJoints, SimConfig};
use hand_api::{
    HandConfig, HandDescription, HandEmulator, HandError, HandPlugin, SubstepIn, SubstepOut,
};

fn softhand() -> Box<dyn HandEmulator> {
    Box::new(softhand::SoftHand::create(&HandConfig::default()).unwrap())
}

/// `agent trial`'s default: the top grasp from the SoftHand's closing sweep.
fn trial(hand: Box<dyn HandEmulator>, object: &str) -> TrialReport {
    let object = grasp_geometry::builtin_object(object).expect("a built-in object");
    let sweep =
        ClosingSweep::measure(softhand(), RollingJoints::default(), &SimConfig::default()).unwrap();
    run_trial(TrialSetup {
        hand,
        object: Some(object),
        grasp_pose: None,
        closing_sweep: Some(sweep),
        params: TrialParams::default(),
        sim: SimConfig::default(),
        rolling: RollingJoints::default(),
        log: None,
        sketch: None,
        metadata: Vec::new(),
    })
    .unwrap()
}

#[test]
fn the_softhand_holds_the_built_in_objects_with_forces_its_actuator_can_make() {
    let hand = "softhand";
    for object in ["box", "cylinder"] {
        let r = trial(softhand(), object);
        let f = &r.forces;
        let worst = f
            .worst
            .as_ref()
            .unwrap_or_else(|| panic!("{hand} {object}: {f:?}"));
        eprintln!(
            "{hand} on {object}: {} ({:.1} N on {}, bound {:.1} N, ratio {:.2})",
            r.outcome, worst.force_n, worst.link, worst.bound_n, worst.ratio
        );
        assert!(!f.unphysical, "{hand} {object}: {f:?}");
        assert!(
            worst.ratio <= UNPHYSICAL_FORCE_RATIO,
            "{hand} {object}: {worst:?}"
        );
        // Every actuator states its stall force, and the tendon never pulls beyond it.
        for a in &f.actuators {
            let max = a
                .tendon_force_max
                .unwrap_or_else(|| panic!("{hand}: {a:?}"));
            assert!(a.peak_tendon_force <= max + 1e-9, "{hand} {object}: {a:?}");
        }
        // The fingers that touched have a bound, consistent with the worst ratio.
        assert!(!f.links.is_empty(), "{hand} {object}");
        for (name, link) in &f.links {
            let bound = link
                .bound_n
                .unwrap_or_else(|| panic!("{hand} {name}: {link:?}"));
            let ratio = link.ratio.expect("a bounded link has a ratio");
            assert!(
                link.peak_n / bound <= ratio + 1e-9,
                "{hand} {name}: {link:?}"
            );
            assert!(ratio <= worst.ratio + 1e-9, "{hand} {name}: {link:?}");
        }
    }
}

/// A hand that states a hundredth of the torque its joints hold.
struct Understated {
    hand: Box<dyn HandEmulator>,
    description: HandDescription,
}

impl Understated {
    fn new(hand: Box<dyn HandEmulator>) -> Self {
        let mut description = hand.description().clone();
        description.name.push_str("-understated");
        for j in &mut description.joints {
            j.torque_max = j.torque_max.map(|t| t / 100.0);
        }
        Understated { hand, description }
    }
}

impl HandEmulator for Understated {
    fn description(&self) -> &HandDescription {
        &self.description
    }
    fn substep(
        &mut self,
        input: &SubstepIn<'_>,
        output: &mut SubstepOut<'_>,
    ) -> Result<(), HandError> {
        self.hand.substep(input, output)
    }
}

#[test]
fn a_hand_whose_contacts_carry_far_more_than_its_stated_strength_is_flagged() {
    let hand = "softhand";
    let honest = trial(softhand(), "box");
    let understated = trial(Box::new(Understated::new(softhand())), "box");
    let (a, b) = (
        honest.forces.worst.unwrap(),
        understated.forces.worst.as_ref().unwrap().clone(),
    );
    // The same simulation, bounds a hundred times smaller.
    assert_eq!(honest.outcome, understated.outcome, "{hand}");
    assert!(
        (b.ratio - 100.0 * a.ratio).abs() < 1e-6 * b.ratio,
        "{hand}: {a:?} {b:?}"
    );
    assert!(
        understated.forces.unphysical,
        "{hand}: {:?}",
        understated.forces
    );
    assert!(!honest.forces.unphysical, "{hand}");
}
