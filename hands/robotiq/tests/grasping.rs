//! Grasping the built-in objects: closing on an object resting on the palm holds it when the
//! gripper turns palm down, and the scored lift trial of `agent trial` succeeds in the basic,
//! pinch and wide modes.

mod common;

use common::{close_and_turn_over, gripper_in_air, lift_trial_with, lying_cylinder, mode_config};
use hand_api::HandConfig;
use nalgebra::Point3;

/// Closes on `object` resting on the palm, then turns the gripper palm down over 1 s (see
/// [`close_and_turn_over`]).
fn close_and_turn_over_in_gripper(object: &str) -> (Point3<f64>, f64) {
    let sim = gripper_in_air(&HandConfig::default());
    close_and_turn_over(sim, object, &[1.0, 1.0, 1.0, 0.0], 2.0)
}

#[test]
fn objects_closed_on_stay_between_the_fingers_upside_down() {
    for object in ["box", "sphere"] {
        let (com, wall_per_second) = close_and_turn_over_in_gripper(object);
        eprintln!(
            "{object}: centre of mass in the grasp frame after turning palm down {:.4?}; closing ran at {wall_per_second:.4} s wall per simulated second (dev profile)",
            com.coords
        );
        assert!(
            com.x.abs() < 0.015 && com.y.abs() < 0.015,
            "{object}: {com:?}"
        );
        assert!(com.z > 0.0 && com.z < 0.1, "{object}: {com:?}");
    }
}

#[test]
fn lift_trials_succeed_in_the_grasp_modes() {
    let builtin = |name: &str| grasp_geometry::builtin_object(name).unwrap();
    for (mode, object) in [
        ("basic", builtin("box")),
        ("basic", builtin("cylinder")),
        ("basic", builtin("sphere")),
        ("pinch", builtin("box")),
        ("wide", lying_cylinder()),
    ] {
        let name = object.name.clone();
        let report = lift_trial_with(&mode_config(mode), object);
        eprintln!(
            "{mode} {name}: success {}, rise {:.3} m, real-time factor {:.1}, tendon forces {:.2?}",
            report.success, report.object_dz, report.rtf, report.tendon_force
        );
        assert!(report.success, "{mode} {name}: {:?}", report.failure);
        assert!(!report.unstable);
        // The contacts carry no more than the actuators can hold (the trial's force check).
        assert!(
            !report.forces.unphysical,
            "{mode} {name}: {:?}",
            report.forces
        );
    }
}
