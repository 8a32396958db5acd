//! Grasping the built-in objects: closing on an object resting on the palm holds it when the
//! hand turns palm down, and the scored lift trial of `agent trial` succeeds.

mod common;

use std::f64::consts::PI;

use common::{lift_trial, reflex_in_air, run_for, set_command};
use nalgebra::{Isometry3, Point3, Vector3};

/// Closes on `object` resting on the palm, then turns the hand palm down over 1 s. Returns the
/// object's centre of mass in the grasp frame after the turn, and the wall time per simulated
/// second of the closing.
fn close_and_turn_over(object: &str) -> (Point3<f64>, f64) {
    let mut sim = reflex_in_air();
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
    let closed = sim
        .hand
        .as_ref()
        .unwrap()
        .model
        .description
        .closed_command
        .clone();
    set_command(&mut sim, &closed);
    let closing = 1.5;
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
    for object in ["box", "cylinder", "sphere"] {
        let (com, wall_per_second) = close_and_turn_over(object);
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
        let report = lift_trial(object);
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
