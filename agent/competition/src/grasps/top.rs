//! Top grasps: the hand over the object, its approach straight down.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use grasp_geometry::ObjectModel;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::error::Result;
use crate::grasps::{GraspSource, narrowest_heading};
use crate::hand_shapes::world_aabb;
use crate::trial::{default_top_grasp, top_grasp_height};

/// How far [`TopGrasp`] shifts its grasps off the object's centre, m, when the centred ones
/// are blocked (an object a few centimetres from a shelf wall) or have failed.
pub(crate) const TOP_GRASP_SHIFTS: [f64; 3] = [0.015, 0.03, 0.045];

/// Top grasps over the object's bounding box, as the lift trial's default, at eight headings
/// from the one closing across its narrowest width ([`narrowest_heading`]): centred first,
/// then, if `off_centre`, shifted horizontally by each of [`TOP_GRASP_SHIFTS`] in the eight
/// directions of the compass (the grasp filter keeps those clear of the scenery).
pub struct TopGrasp {
    /// How far the open hand reaches beyond its grasp frame.
    pub reach: f64,
    /// Whether to offer the shifted grasps: in the shelf, not for the balls, which an
    /// off-centre grasp from above pushes aside (with them the Robotiq-like hand's ball score
    /// over seeds 1-5 fell from +3.0 to +0.9).
    pub off_centre: bool,
}

impl GraspSource for TopGrasp {
    fn name(&self) -> String {
        "top".into()
    }

    fn grasps(
        &mut self,
        object: &ObjectModel,
        pose: &Isometry3<f64>,
    ) -> Result<Vec<Isometry3<f64>>> {
        let aabb = world_aabb(object, pose);
        let local = default_top_grasp(None, 0.0);
        // Over the object's centre, as the lift trial's default grasp.
        let z = top_grasp_height(aabb.0.z, aabb.1.z, self.reach);
        let centre = (aabb.0 + aabb.1) / 2.0;
        // Headings about the vertical for the scenery filter to choose from: the hand closing
        // across the object's narrowest width and the three square to it (a box's faces)
        // first, then the four diagonals.
        let heading = narrowest_heading(object, pose);
        let headings = [
            0.0,
            PI,
            FRAC_PI_2,
            -FRAC_PI_2,
            FRAC_PI_4,
            -FRAC_PI_4,
            3.0 * FRAC_PI_4,
            -3.0 * FRAC_PI_4,
        ];
        let shifts: &[f64] = if self.off_centre {
            &TOP_GRASP_SHIFTS
        } else {
            &[]
        };
        let offsets: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
            .chain(shifts.iter().flat_map(|&d| {
                [
                    (d, 0.0),
                    (-d, 0.0),
                    (0.0, d),
                    (0.0, -d),
                    (d, d),
                    (d, -d),
                    (-d, d),
                    (-d, -d),
                ]
            }))
            .collect();
        Ok(offsets
            .iter()
            .flat_map(|&(dx, dy)| {
                headings.iter().map(move |&yaw| {
                    Isometry3::from_parts(
                        Translation3::new(centre.x + dx, centre.y + dy, z),
                        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), heading + yaw)
                            * local.rotation,
                    )
                })
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasps::GraspFilter;
    use crate::scene::SceneryPart;
    use grasp_geometry::CollisionShape;

    #[test]
    fn top_grasps_start_centred_then_shift_off_centre_away_from_a_wall_that_blocks_them() {
        let object = grasp_geometry::builtin_object("box").expect("the built-in box");
        let pose = Isometry3::translation(0.1, 0.6, 0.73);
        let mut centred_only = TopGrasp {
            reach: 0.0,
            off_centre: false,
        };
        assert_eq!(centred_only.grasps(&object, &pose).unwrap().len(), 8);
        let grasps = TopGrasp {
            reach: 0.0,
            off_centre: true,
        }
        .grasps(&object, &pose)
        .unwrap();
        assert_eq!(grasps.len(), 8 * (1 + 8 * TOP_GRASP_SHIFTS.len()));
        let (lo, hi) = world_aabb(&object, &pose);
        let centre = (lo + hi) / 2.0;
        let largest = TOP_GRASP_SHIFTS[TOP_GRASP_SHIFTS.len() - 1] * 2f64.sqrt();
        for (k, g) in grasps.iter().enumerate() {
            let shift = (g.translation.vector - centre).xy().norm();
            if k < 8 {
                assert!(shift < 1e-12, "grasp {k} shifted {shift} m");
            } else {
                assert!(
                    (0.0149..=largest + 1e-12).contains(&shift),
                    "grasp {k}: {shift} m"
                );
            }
            assert!((g.translation.z - grasps[0].translation.z).abs() < 1e-12);
            assert!(
                (g.rotation * Vector3::z()).z < -0.999,
                "grasp {k} is not from above"
            );
        }

        // A hand 8 cm square around its grasp frame, a wall 3.5 cm from the object's centre
        // along +x: no centred grasp clears it; the first that does is shifted 1.5 cm to -x.
        let filter = GraspFilter {
            hand: vec![(
                Isometry3::identity(),
                CollisionShape::Cuboid {
                    half_extents: Vector3::new(0.04, 0.04, 0.005),
                },
            )],
            scenery: vec![SceneryPart {
                name: "wall".into(),
                pose: Isometry3::translation(centre.x + 0.0375, centre.y, 0.8),
                shapes: vec![(
                    Isometry3::identity(),
                    CollisionShape::Cuboid {
                        half_extents: Vector3::new(0.0025, 0.2, 0.15),
                    },
                )],
                friction: 0.5,
            }],
            approach_distance: 0.1,
            way_in: crate::grasps::WayIn::FromAbove,
            max_back_off: 0.0,
        };
        let first = grasps
            .iter()
            .position(|g| filter.usable(g, &centre).is_some())
            .expect("a shifted grasp clears the wall");
        assert!(first >= 8, "centred grasp {first} passes through the wall");
        let shift = grasps[first].translation.vector - centre;
        assert!(
            (shift.x + 0.015).abs() < 1e-12 && shift.y.abs() < 1e-12,
            "first clear grasp shifted by {shift}"
        );
    }
}
