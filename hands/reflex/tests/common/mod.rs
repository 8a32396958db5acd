//! Simulation helpers shared by the ReFlex tests.

#![allow(dead_code)]

use std::time::Instant;

use grasp_sim::simulation::Simulation;
use grasp_sim::world::SimConfig;
use hand_api::{HandConfig, HandPlugin};
use nalgebra::Isometry3;
use reflex::Reflex;

/// The ReFlex in the default simulation settings (1 ms substeps, 1 solver iteration), its
/// wrist at `wrist` in the world.
pub fn reflex_simulation(config: &HandConfig, wrist: Isometry3<f64>) -> Simulation {
    let emulator = Reflex::create(config).expect("the ReFlex builds");
    Simulation::of_hand(Box::new(emulator), SimConfig::default(), wrist).expect("the hand builds")
}

/// The ReFlex palm up, 0.5 m above the world origin.
pub fn reflex_in_air() -> Simulation {
    reflex_simulation(
        &HandConfig::default(),
        Isometry3::translation(0.0, 0.0, 0.5),
    )
}

/// Runs `seconds` more with the wrist still; returns the wall time it took, s.
pub fn run_for(sim: &mut Simulation, seconds: f64) -> f64 {
    let start = Instant::now();
    sim.hold_wrist_for(seconds)
        .expect("the simulation stays stable");
    start.elapsed().as_secs_f64()
}

/// Position of a joint by name.
pub fn joint(sim: &Simulation, name: &str) -> f64 {
    let hand = sim.hand.as_ref().expect("a hand");
    hand.joint_position(name)
        .unwrap_or_else(|| panic!("no joint {name}"))
}

pub fn set_command(sim: &mut Simulation, command: &[f64]) {
    sim.hand.as_mut().expect("a hand").set_command(command);
}

/// The scored lift trial of `agent trial --approach fixed` (the paper's procedure: the hand
/// closes where it is placed) with the ReFlex at its default top grasp.
pub fn lift_trial(object: &str) -> competition::trial::TrialReport {
    let setup = competition::trial::TrialSetup {
        hand: Box::new(Reflex::create(&HandConfig::default()).expect("the ReFlex builds")),
        object: Some(grasp_geometry::builtin_object(object).expect("a built-in object")),
        grasp_pose: None,
        closing_sweep: None,
        params: competition::trial::TrialParams {
            approach: competition::trial::Approach::Fixed,
            ..Default::default()
        },
        sim: SimConfig::default(),
        rolling: Default::default(),
        log: None,
        sketch: None,
        metadata: Vec::new(),
    };
    competition::trial::run_trial(setup).expect("the trial runs")
}

/// Whether any contact force acts on the body of `link` from a collider not of the hand.
pub fn link_touches_world(sim: &Simulation, link: &str) -> bool {
    let hand = sim.hand.as_ref().expect("a hand");
    let (body, _) = hand.model.link(link).expect("a link of the hand");
    hand.physics.contacts().iter().any(|c| c.body == body)
}
