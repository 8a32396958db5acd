//! Grasping the built-in objects: closing on an object resting on the palm holds it when the
//! gripper turns palm down, and the scored lift trial of `agent trial` succeeds in the basic,
//! pinch and wide modes.

mod common;

use std::f64::consts::PI;

use common::{gripper_in_air, lift_trial_with, lying_cylinder, mode_config, run_for, set_command};
use hand_api::HandConfig;
use nalgebra::{Isometry3, Point3, Vector3};

/// Closes on `object` resting on the palm, then turns the gripper palm down over 1 s. Returns
/// the object's centre of mass in the grasp frame after the turn and the wall time per
/// simulated second of the closing.
fn close_and_turn_over(object: &str) -> (Point3<f64>, f64) {
    let mut sim = gripper_in_air(&HandConfig::default());
    let wrist = *sim.world.wrist();
    let model = grasp_geometry::builtin_object(object).unwrap();
    let lowest = model.aabb().unwrap().mins.z;
    let grasp_frame = sim.hand.as_ref().unwrap().model.grasp_frame;
    sim.world
        .add_object(
            &model,
            wrist * grasp_frame * Isometry3::translation(0.0, 0.0, 0.001 - lowest),
        )
        .unwrap();
    run_for(&mut sim, 0.3);
    set_command(&mut sim, &[1.0, 1.0, 1.0, 0.0]);
    let closing = 2.0;
    let wall = run_for(&mut sim, closing);
    let start = sim.world.time();
    let turn =
        move |t: f64| wrist * Isometry3::rotation(Vector3::x() * PI * (t - start).clamp(0.0, 1.0));
    sim.run_until(start + 1.5, &turn, &mut |_| Ok(())).unwrap();
    let frame = sim.world.wrist() * grasp_frame;
    (
        frame.inverse() * Point3::from(sim.world.object_com(0)),
        wall / closing,
    )
}

#[test]
fn objects_closed_on_stay_between_the_fingers_upside_down() {
    for object in ["box", "sphere"] {
        let (com, wall_per_second) = close_and_turn_over(object);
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
