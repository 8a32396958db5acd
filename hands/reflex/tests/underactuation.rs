//! The ReFlex's underactuation: when an obstacle stops a proximal phalanx, the same tendon
//! keeps curling the distal past where it would be in free closing.

mod common;

use common::{joint, link_touches, reflex_in_air, run_for, set_command};
use grasp_geometry::CollisionShape;
use nalgebra::{Isometry3, Vector3};
use reflex::model;

const COMMAND: [f64; 4] = [0.5, 0.5, 0.5, 0.0];

#[test]
fn a_blocked_proximal_stops_and_its_distal_keeps_closing() {
    let mut free = reflex_in_air();
    set_command(&mut free, &COMMAND);
    run_for(&mut free, 1.5);

    // A block above the thumb's proximal phalanx, near its base, clear of the distal's path.
    let mut blocked = reflex_in_air();
    let wrist = *blocked.world.wrist();
    let block = CollisionShape::Cuboid {
        half_extents: Vector3::new(0.015, 0.02, 0.0075),
    };
    blocked
        .world
        .add_scenery(
            "block",
            &[(Isometry3::identity(), block)],
            wrist * Isometry3::translation(-0.05, 0.0, 0.1125),
            1.0,
        )
        .unwrap();
    set_command(&mut blocked, &COMMAND);
    run_for(&mut blocked, 1.5);
    let proximal_at_rest = joint(&blocked, &model::proximal_joint(3));
    run_for(&mut blocked, 0.5);

    let thumb = |sim, part: fn(usize) -> String| joint(sim, &part(3));
    let (free_p, free_d) = (
        thumb(&free, model::proximal_joint),
        thumb(&free, model::distal_joint),
    );
    let (p, d) = (
        thumb(&blocked, model::proximal_joint),
        thumb(&blocked, model::distal_joint),
    );
    eprintln!(
        "thumb free: proximal {free_p:.3}, flexure {free_d:.3}; blocked: proximal {p:.3}, flexure {d:.3}"
    );
    // The proximal stays at the obstacle, well short of free closing...
    assert!(p < free_p - 0.5, "proximal {p} vs free {free_p}");
    assert!(
        (p - proximal_at_rest).abs() < 0.01,
        "the proximal is stopped"
    );
    assert!(link_touches(&blocked, "proximal_3"));
    assert!(!link_touches(&blocked, "distal_3"));
    // ... while the flexure closes much further at the same command,
    assert!(d > free_d + 0.5, "flexure {d} vs free {free_d}");
    // because the tendon pulls harder against the blocked link.
    let force = |sim: &grasp_sim::simulation::Simulation| {
        sim.hand.as_ref().unwrap().outputs.tendon_force[2]
    };
    assert!(force(&blocked) > 1.5 * force(&free));
    // The other fingers are unaffected.
    for f in 1..=2 {
        let name = model::distal_joint(f);
        assert!((joint(&blocked, &name) - joint(&free, &name)).abs() < 1e-3);
    }
}
