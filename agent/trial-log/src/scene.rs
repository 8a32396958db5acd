//! Static scene geometry (links, objects, table) as Foxglove scene entities.
//!
//! Geometry is described once, in each body's own frame; the bodies then move through `/tf`
//! alone. That keeps per-step logging to a handful of transforms instead of re-sending meshes.

use foxglove::messages as fg;

use crate::pose::{Pose, color, offset_along, vector3};

/// A visual body: shapes rigidly attached to frame `frame_id`.
///
/// Logged as a `foxglove.SceneEntity` that follows its frame (`frame_locked`), so it moves with the
/// transform tree. A later [`TrialLog::scene`](crate::TrialLog::scene) call with the same `id`
/// replaces the entity.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneEntity {
    /// Unique id on the scene topic, e.g. the link or object name.
    pub id: String,
    /// The frame the shapes are expressed in (a child frame of the transform tree).
    pub frame_id: String,
    /// The shapes, each with its pose in `frame_id`.
    pub shapes: Vec<Shape>,
    /// `[r, g, b, a]` in 0..=1, shared by all shapes.
    pub color: [f32; 4],
}

/// A primitive shape, posed in its entity's frame. Lengths are metres.
///
/// Round shapes follow Foxglove's convention: **the axis of cylinders and capsules is the local
/// z axis** (parry/rapier use y; rotate by 90° about x when converting).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box with full edge lengths `size` along local x, y, z, centred on `pose`.
    Cuboid {
        /// Centre and orientation.
        pose: Pose,
        /// Full edge lengths.
        size: [f64; 3],
    },
    /// A sphere centred on `pose`.
    Sphere {
        /// Centre.
        pose: Pose,
        /// Diameter.
        diameter: f64,
    },
    /// A cylinder along local z, centred on `pose`.
    Cylinder {
        /// Centre and orientation.
        pose: Pose,
        /// Diameter.
        diameter: f64,
        /// Full length along local z.
        height: f64,
    },
    /// A capsule along local z, centred on `pose`: drawn as a cylinder and two spheres, since
    /// Foxglove has no capsule primitive.
    Capsule {
        /// Centre and orientation.
        pose: Pose,
        /// Diameter of the cylinder and the end spheres.
        diameter: f64,
        /// Distance between the end-sphere centres (the length of the cylindrical part; the
        /// overall length is `height + diameter`).
        height: f64,
    },
    /// A triangle mesh (a `foxglove.TriangleListPrimitive`); vertices in the local frame of `pose`.
    Mesh {
        /// Origin of the vertex coordinates.
        pose: Pose,
        /// Vertex positions.
        vertices: Vec<[f64; 3]>,
        /// Vertex indices of each triangle, counter-clockwise seen from outside.
        triangles: Vec<[u32; 3]>,
    },
    /// An arrow from `pose` along its local +x axis.
    Arrow {
        /// Tail position and orientation (local +x is the direction).
        pose: Pose,
        /// Overall length, tail to tip.
        length: f64,
        /// Shaft diameter (the head is twice as wide).
        diameter: f64,
    },
}

/// The part of an arrow's length taken by its head.
const ARROW_HEAD_FRACTION: f64 = 0.25;

/// A Foxglove arrow of overall `length` from `pose` along local +x.
pub(crate) fn arrow_primitive(
    pose: Pose,
    length: f64,
    diameter: f64,
    rgba: fg::Color,
) -> fg::ArrowPrimitive {
    fg::ArrowPrimitive {
        pose: Some(pose.to_foxglove()),
        shaft_length: length * (1.0 - ARROW_HEAD_FRACTION),
        shaft_diameter: diameter,
        head_length: length * ARROW_HEAD_FRACTION,
        head_diameter: 2.0 * diameter,
        color: Some(rgba),
    }
}

impl SceneEntity {
    /// The Foxglove message form, stamped with the simulated time.
    ///
    /// Fails (with a reason naming the entity) if a mesh indexes a vertex it does not have:
    /// Foxglove would otherwise drop or garble the mesh without telling anyone.
    pub(crate) fn to_foxglove(&self, stamp: fg::Timestamp) -> Result<fg::SceneEntity, String> {
        let rgba = color(self.color);
        let mut entity = fg::SceneEntity {
            timestamp: Some(stamp),
            frame_id: self.frame_id.clone(),
            id: self.id.clone(),
            // Follow the frame as /tf moves it, instead of staying where it was first drawn.
            frame_locked: true,
            ..Default::default()
        };
        for shape in &self.shapes {
            match shape {
                Shape::Cuboid { pose, size } => entity.cubes.push(fg::CubePrimitive {
                    pose: Some(pose.to_foxglove()),
                    size: Some(vector3(*size)),
                    color: Some(rgba),
                }),
                Shape::Sphere { pose, diameter } => {
                    entity.spheres.push(sphere(*pose, *diameter, rgba))
                }
                Shape::Cylinder {
                    pose,
                    diameter,
                    height,
                }
                | Shape::Capsule {
                    pose,
                    diameter,
                    height,
                } => {
                    entity
                        .cylinders
                        .push(cylinder(*pose, *diameter, *height, rgba));
                    // A capsule: the cylinder, and a sphere on each end.
                    if matches!(shape, Shape::Capsule { .. }) {
                        for end in [-0.5, 0.5] {
                            let centre = offset_along(pose, [0.0, 0.0, end * height]);
                            entity.spheres.push(sphere(centre, *diameter, rgba));
                        }
                    }
                }
                Shape::Mesh {
                    pose,
                    vertices,
                    triangles,
                } => {
                    entity
                        .triangles
                        .push(mesh(&self.id, *pose, vertices, triangles, rgba)?);
                }
                Shape::Arrow {
                    pose,
                    length,
                    diameter,
                } => {
                    entity
                        .arrows
                        .push(arrow_primitive(*pose, *length, *diameter, rgba));
                }
            }
        }
        Ok(entity)
    }
}

fn sphere(pose: Pose, diameter: f64, rgba: fg::Color) -> fg::SpherePrimitive {
    fg::SpherePrimitive {
        pose: Some(pose.to_foxglove()),
        size: Some(vector3([diameter; 3])),
        color: Some(rgba),
    }
}

fn cylinder(pose: Pose, diameter: f64, height: f64, rgba: fg::Color) -> fg::CylinderPrimitive {
    fg::CylinderPrimitive {
        pose: Some(pose.to_foxglove()),
        size: Some(vector3([diameter, diameter, height])),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(rgba),
    }
}

fn mesh(
    entity: &str,
    pose: Pose,
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    rgba: fg::Color,
) -> Result<fg::TriangleListPrimitive, String> {
    if let Some(bad) = triangles
        .iter()
        .flatten()
        .find(|&&i| i as usize >= vertices.len())
    {
        return Err(format!(
            "mesh of scene entity {entity:?} uses vertex {bad} but has {} vertices",
            vertices.len()
        ));
    }
    Ok(fg::TriangleListPrimitive {
        pose: Some(pose.to_foxglove()),
        points: vertices
            .iter()
            .map(|&[x, y, z]| fg::Point3 { x, y, z })
            .collect(),
        color: Some(rgba),
        colors: Vec::new(),
        indices: triangles.iter().flatten().copied().collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entity(shapes: Vec<Shape>) -> SceneEntity {
        SceneEntity {
            id: "palm".into(),
            frame_id: "palm".into(),
            shapes,
            color: [0.5, 0.5, 0.5, 1.0],
        }
    }

    #[test]
    fn capsule_is_a_cylinder_and_two_end_spheres() {
        let e = entity(vec![Shape::Capsule {
            pose: Pose::from_translation([1.0, 0.0, 0.0]),
            diameter: 0.02,
            height: 0.1,
        }])
        .to_foxglove(fg::Timestamp::new(0, 0))
        .unwrap();
        assert_eq!(e.cylinders.len(), 1);
        let z: Vec<f64> = e
            .spheres
            .iter()
            .map(|s| s.pose.unwrap().position.unwrap().z)
            .collect();
        assert_eq!(z, [-0.05, 0.05]);
        assert_eq!(e.cylinders[0].size.unwrap().z, 0.1);
        assert!(e.frame_locked);
    }

    #[test]
    fn mesh_with_out_of_range_index_is_rejected() {
        let e = entity(vec![Shape::Mesh {
            pose: Pose::IDENTITY,
            vertices: vec![[0.0; 3]; 3],
            triangles: vec![[0, 1, 3]],
        }]);
        let err = e.to_foxglove(fg::Timestamp::new(0, 0)).unwrap_err();
        assert!(
            err.contains("\"palm\"") && err.contains("vertex 3"),
            "{err}"
        );
    }

    #[test]
    fn arrow_length_is_shaft_plus_head() {
        let a = arrow_primitive(Pose::IDENTITY, 0.2, 0.01, fg::Color::default());
        assert!((a.shaft_length + a.head_length - 0.2).abs() < 1e-15);
        assert_eq!(a.head_diameter, 0.02);
    }
}
