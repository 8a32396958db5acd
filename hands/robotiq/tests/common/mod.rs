//! Simulation helpers shared by the gripper's tests.

#![allow(dead_code)]

#[path = "../../../synergy-hand/tests/fixtures/mod.rs"]
mod fixtures;

pub use fixtures::*;

use grasp_sim::simulation::Simulation;
use grasp_sim::world::SimConfig;
use hand_api::{HandConfig, HandPlugin};
use nalgebra::Isometry3;
use robotiq::Robotiq;
use robotiq::model::Finger;

/// A configuration selecting a grasp mode.
pub fn mode_config(mode: &str) -> HandConfig {
    let mut config = HandConfig::default();
    config
        .parameters
        .insert("mode".into(), serde_json::json!(mode));
    config
}

/// The gripper in the default simulation settings (1 ms substeps, 1 solver iteration), its
/// wrist at `wrist` in the world.
pub fn gripper_simulation(config: &HandConfig, wrist: Isometry3<f64>) -> Simulation {
    let emulator = Robotiq::create(config).expect("the gripper builds");
    simulation(Box::new(emulator), wrist)
}

/// The gripper palm up, 0.5 m above the world origin.
pub fn gripper_in_air(config: &HandConfig) -> Simulation {
    gripper_simulation(config, Isometry3::translation(0.0, 0.0, 0.5))
}

/// A finger's (proximal, middle, distal) angles.
pub fn finger_angles(sim: &Simulation, finger: Finger) -> [f64; 3] {
    [1, 2, 3].map(|n| joint(sim, &finger.joint(n)))
}

/// The scored lift trial of `agent trial` at its default top grasp, whose height keeps the
/// fingers' closing sweep (measured on a second gripper closing in free air) off the ground.
pub fn lift_trial_at(config: &HandConfig, object: &str) -> competition::trial::TrialReport {
    lift_trial_with(
        config,
        grasp_geometry::builtin_object(object).expect("a built-in object"),
    )
}

/// [`lift_trial_at`] for any object model.
pub fn lift_trial_with(
    config: &HandConfig,
    model: grasp_geometry::ObjectModel,
) -> competition::trial::TrialReport {
    let gripper = || Box::new(Robotiq::create(config).expect("the gripper builds"));
    let sweep = competition::hand_shapes::ClosingSweep::measure(
        gripper(),
        Default::default(),
        &SimConfig::default(),
    )
    .expect("the gripper closes in free air");
    lift_trial(
        gripper(),
        model,
        Some(sweep),
        competition::trial::Approach::default(),
    )
}

/// The built-in cylinder lying on its side, its axis along the world x axis (across fingers B
/// and C in the test's top grasp): the long object of the wide mode.
pub fn lying_cylinder() -> grasp_geometry::ObjectModel {
    use nalgebra::Vector3;
    let mut object = grasp_geometry::builtin_object("cylinder").expect("a built-in object");
    let turn = Isometry3::rotation(Vector3::y() * std::f64::consts::FRAC_PI_2);
    object.visual = object.visual.transformed(&turn);
    for (pose, _) in &mut object.collision {
        *pose = turn * *pose;
    }
    object.mass = object.mass.transformed(&turn);
    object.name = "lying cylinder".into();
    object
}
