//! Grasping the built-in objects: closing on an object resting on the palm holds it when the
//! hand turns palm down, and the scored lift trial of `agent trial` succeeds.

mod common;

use common::{close_and_turn_over, reflex_in_air, reflex_lift_trial};
use nalgebra::Point3;

/// Closes on `object` resting on the palm, then turns the hand palm down over 1 s (see
/// [`close_and_turn_over`]).
fn close_and_turn_over_in_reflex(object: &str) -> (Point3<f64>, f64) {
    let sim = reflex_in_air();
    let closed = sim
        .hand
        .as_ref()
        .unwrap()
        .model
        .description
        .closed_command
        .clone();
    close_and_turn_over(sim, object, &closed, 1.5)
}

#[test]
fn objects_closed_on_stay_between_the_fingers_upside_down() {
    for object in ["box", "cylinder", "sphere"] {
        let (com, wall_per_second) = close_and_turn_over_in_reflex(object);
        eprintln!(
            "{object}: centre of mass in the grasp frame after turning palm down {:.4?}; closing ran at {wall_per_second:.4} s wall per simulated second (dev profile)",
            com.coords
        );
        // Still centred between the fingers and against the palm, not fallen out.
        assert!(
            com.x.abs() < 0.01 && com.y.abs() < 0.01,
            "{object}: {com:?}"
        );
        assert!(com.z > 0.0 && com.z < 0.07, "{object}: {com:?}");
    }
}

#[test]
fn lift_trials_of_the_built_in_objects_succeed() {
    for object in ["box", "cylinder", "sphere"] {
        let report = reflex_lift_trial(object);
        eprintln!(
            "{object}: success {}, rise {:.3} m, real-time factor {:.1}, tendon forces {:.2?}",
            report.success, report.object_dz, report.rtf, report.tendon_force
        );
        assert!(report.success, "{object}: {:?}", report.failure);
        assert!(!report.unstable);
        assert!(
            report.object_dz > 0.18,
            "{object}: rose {}",
            report.object_dz
        );
        // The contacts carry no more than the actuators can hold (the trial's force check).
        assert!(!report.forces.unphysical, "{object}: {:?}", report.forces);
    }
}
