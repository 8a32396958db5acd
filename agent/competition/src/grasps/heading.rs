//! Which way a hand turns about the vertical to grasp an object from above: it closes across
//! the object's narrowest horizontal width.
//!
//! Every hand's grasp frame has x across its fingers (along the object's longest side) and
//! closes along its y (`hand_api::HandDescription::grasp_frame`): a top grasp whose y lies
//! along a marker wraps the fingers along it, one turned a quarter turn wraps them around it.

use std::f64::consts::PI;

use grasp_geometry::ObjectModel;
use nalgebra::{Isometry3, Vector3};

/// Headings searched, per half turn (1° apart).
const HEADING_STEPS: usize = 180;

/// Widths within this of the narrowest count as equally narrow, m: the hand then turns least.
/// It is above the width differences a tessellation gives a round object (0.2 mm on a 10 cm
/// ball of 48 segments), so a round object is grasped at heading 0.
pub const WIDTH_TIE: f64 = 0.001;

/// The turn about the world's vertical, rad in (−π/2, π/2], that brings a top grasp's closing
/// direction (world y at turn 0) across the narrowest horizontal width of `object` at `pose`;
/// of headings within [`WIDTH_TIE`] of the narrowest, the smallest turn. 0 for an object
/// without vertices.
pub fn narrowest_heading(object: &ObjectModel, pose: &Isometry3<f64>) -> f64 {
    let points: Vec<Vector3<f64>> = object
        .visual
        .vertices
        .iter()
        .map(|v| (pose * v).coords)
        .collect();
    if points.is_empty() {
        return 0.0;
    }
    // Turns in (−π/2, π/2], smallest first: 0, +1°, −1°, +2°, ...
    let turns = std::iter::once(0.0).chain((1..HEADING_STEPS / 2).flat_map(|k| {
        let a = k as f64 * PI / HEADING_STEPS as f64;
        [a, -a]
    }));
    let turns: Vec<f64> = turns.chain(std::iter::once(PI / 2.0)).collect();
    let widths: Vec<f64> = turns.iter().map(|&t| width_across(&points, t)).collect();
    let narrowest = widths.iter().copied().fold(f64::INFINITY, f64::min);
    turns
        .iter()
        .zip(&widths)
        .find(|(_, w)| **w <= narrowest + WIDTH_TIE)
        .map_or(0.0, |(t, _)| *t)
}

/// The extent of `points` along world y turned by `turn` about the vertical.
fn width_across(points: &[Vector3<f64>], turn: f64) -> f64 {
    let direction = Vector3::new(-turn.sin(), turn.cos(), 0.0);
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let s = p.dot(&direction);
            (lo.min(s), hi.max(s))
        });
    hi - lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_geometry::CollisionShape;
    use nalgebra::{Translation3, UnitQuaternion};

    fn slab(x: f64, y: f64, yaw: f64) -> (ObjectModel, Isometry3<f64>) {
        let mut object = grasp_geometry::builtin_object("box").expect("the built-in box");
        let shape = CollisionShape::Cuboid {
            half_extents: Vector3::new(x / 2.0, y / 2.0, 0.01),
        };
        object.visual = shape.to_trimesh(8).expect("a cuboid tessellates");
        object.collision = vec![(Isometry3::identity(), shape)];
        let pose = Isometry3::from_parts(
            Translation3::new(0.3, -0.2, 0.01),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        );
        (object, pose)
    }

    #[test]
    fn a_hand_closes_across_the_narrow_side_of_a_long_object_whatever_its_heading() {
        // A 2 x 12 cm marker-like slab: narrow along x at yaw 0, so the hand turns a quarter
        // turn; turned by the object's yaw otherwise.
        for yaw_deg in [0.0_f64, 20.0, 45.0, -60.0, 90.0] {
            let (object, pose) = slab(0.02, 0.12, yaw_deg.to_radians());
            let turn = narrowest_heading(&object, &pose).to_degrees();
            let expected = yaw_deg + 90.0;
            let off = ((turn - expected).rem_euclid(180.0) + 90.0).rem_euclid(180.0) - 90.0;
            assert!(off.abs() <= 1.0, "yaw {yaw_deg}°: turned {turn}°");
        }
        // Narrow along y already: no turn.
        let (object, pose) = slab(0.12, 0.02, 0.0);
        assert_eq!(narrowest_heading(&object, &pose), 0.0);
    }

    #[test]
    fn the_trials_default_top_grasp_closes_across_a_long_objects_narrow_side() {
        let (object, _) = slab(0.02, 0.12, 0.0);
        let grasp = crate::trial::default_top_grasp(Some(&object), 0.0);
        let closing = grasp.rotation * Vector3::y();
        let approach = grasp.rotation * Vector3::z();
        assert!(closing.x.abs() > 0.9999, "closes along {closing:?}");
        assert!(approach.z < -0.9999, "approaches along {approach:?}");
    }

    #[test]
    fn a_round_or_square_object_is_grasped_without_a_turn() {
        let ball = grasp_geometry::builtin_object("ball").expect("the built-in ball");
        assert_eq!(narrowest_heading(&ball, &Isometry3::identity()), 0.0);
        let (square, pose) = slab(0.06, 0.06, 0.0);
        assert_eq!(narrowest_heading(&square, &pose), 0.0);
        // A square slab turned 30°: its faces are narrowest, the nearest one 30° away.
        let (square, pose) = slab(0.06, 0.06, 30f64.to_radians());
        let turn = narrowest_heading(&square, &pose).to_degrees();
        assert!((turn - 30.0).abs() <= 1.0, "turned {turn}°");
    }
}
