//! Simulation helpers shared by the ReFlex tests: the ReFlex's own, and those of every
//! synergy hand (`fixtures`).

#![allow(dead_code)]

#[path = "../../../synergy-hand/tests/fixtures/mod.rs"]
mod fixtures;

pub use fixtures::*;
use grasp_sim::simulation::Simulation;
use hand_api::{HandConfig, HandPlugin};
use nalgebra::Isometry3;
use reflex::Reflex;

/// The ReFlex in the default simulation settings (1 ms substeps, 1 solver iteration), its
/// wrist at `wrist` in the world.
pub fn reflex_simulation(config: &HandConfig, wrist: Isometry3<f64>) -> Simulation {
    let emulator = Reflex::create(config).expect("the ReFlex builds");
    simulation(Box::new(emulator), wrist)
}

/// The ReFlex palm up, 0.5 m above the world origin.
pub fn reflex_in_air() -> Simulation {
    reflex_simulation(
        &HandConfig::default(),
        Isometry3::translation(0.0, 0.0, 0.5),
    )
}

/// The scored lift trial of `agent trial --approach fixed` (the paper's procedure: the hand
/// closes where it is placed) with the ReFlex at its default top grasp.
pub fn reflex_lift_trial(object: &str) -> competition::trial::TrialReport {
    lift_trial(
        Box::new(Reflex::create(&HandConfig::default()).expect("the ReFlex builds")),
        grasp_geometry::builtin_object(object).expect("a built-in object"),
        None,
        competition::trial::Approach::Fixed,
    )
}
