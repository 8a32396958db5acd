//! Writing a simulation to an MCAP trial log: the scene once, then every control step the
//! transform tree, joint states, the hand's synergy and tendon signals and the contact wrenches.
//!
//! Frames: `world` → `wrist` (the moving base) → one frame per hand body (named after its first
//! link); `world` → each object and each piece of scenery.

use std::path::{Path, PathBuf};

use grasp_geometry::{CollisionShape, ObjectModel, TriMesh};
use grasp_sim::contacts::wrench_about;
use grasp_sim::hand::model::Visual;
use grasp_sim::simulation::{SimFault, Simulation};
use nalgebra::Isometry3;
use trial_log::{
    ContactWrench, FrameTransform, MetadataRecord, Pose, SceneEntity, Shape, TrialLog, WORLD_FRAME,
};

use crate::error::{CompetitionError, Result};

pub const WRIST_FRAME: &str = "wrist";

/// The fields of a trial's or run's report that measure the machine, not the simulation: left
/// out of the log's result, so that the same run logs the same bytes (they stay on stdout and
/// in `--json`).
pub const WALL_CLOCK_FIELDS: [&str; 2] = ["wall_time_s", "rtf"];

pub struct Recorder {
    log: TrialLog,
    path: PathBuf,
    transforms: Vec<FrameTransform>,
    wrenches: Vec<ContactWrench>,
}

fn log_error(path: &Path, e: trial_log::LogError) -> CompetitionError {
    CompetitionError::Log {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

fn shape(pose: &Isometry3<f64>, shape: &CollisionShape) -> Option<Shape> {
    let pose = Pose::from(pose);
    Some(match shape {
        CollisionShape::Cuboid { half_extents: h } => Shape::Cuboid {
            pose,
            size: [2.0 * h.x, 2.0 * h.y, 2.0 * h.z],
        },
        CollisionShape::Ball { radius } => Shape::Sphere {
            pose,
            diameter: 2.0 * radius,
        },
        CollisionShape::Cylinder {
            half_height,
            radius,
        } => Shape::Cylinder {
            pose,
            diameter: 2.0 * radius,
            height: 2.0 * half_height,
        },
        CollisionShape::Capsule {
            half_height,
            radius,
        } => Shape::Capsule {
            pose,
            diameter: 2.0 * radius,
            height: 2.0 * half_height,
        },
        CollisionShape::Convex(part) => mesh(&pose, &part.hull_mesh().ok()?),
    })
}

fn mesh(pose: &Pose, mesh: &TriMesh) -> Shape {
    Shape::Mesh {
        pose: *pose,
        vertices: mesh.vertex_arrays(),
        triangles: mesh.triangles.clone(),
    }
}

/// Logs the simulation's control step to `recorder`, if there is one, from inside a run of the
/// simulation: an error writing the log stops the run as a fault.
pub(crate) fn log_control_step(
    recorder: &mut Option<Recorder>,
    sim: &Simulation,
) -> std::result::Result<(), SimFault> {
    if let Some(r) = recorder.as_mut() {
        r.control_step(sim).map_err(|e| SimFault::Unstable {
            time: sim.world.time(),
            reason: format!("log failure: {e}"),
        })?;
    }
    Ok(())
}

impl Recorder {
    /// Creates the log with the `"trial"` metadata record `metadata` and then `records`.
    pub fn create(
        path: &Path,
        metadata: &[(String, String)],
        records: &[MetadataRecord],
    ) -> Result<Recorder> {
        let log = TrialLog::create_with_records(path, metadata, records)
            .map_err(|e| log_error(path, e))?;
        Ok(Recorder {
            log,
            path: path.to_path_buf(),
            transforms: Vec::new(),
            wrenches: Vec::new(),
        })
    }

    /// Logs the scene's geometry, attached to its frames. `objects` are the models of the
    /// simulation's objects, in order.
    pub fn scene(&mut self, sim: &Simulation, objects: &[&ObjectModel]) -> Result<()> {
        let mut entities = Vec::new();
        if let Some(hand) = &sim.hand {
            for body in &hand.model.bodies {
                let shapes = body
                    .visual
                    .iter()
                    .filter_map(|v| match &v.shape {
                        Visual::Shape(s) => shape(&v.pose, s),
                        Visual::Mesh(m) => Some(mesh(&Pose::from(&v.pose), m)),
                    })
                    .collect();
                entities.push(SceneEntity {
                    id: format!("hand/{}", body.name),
                    frame_id: body.name.clone(),
                    shapes,
                    color: [0.35, 0.35, 0.38, 1.0],
                });
            }
        }
        for (object, model) in sim.world.objects.iter().zip(objects) {
            entities.push(SceneEntity {
                id: format!("object/{}", object.name),
                frame_id: object.name.clone(),
                shapes: vec![mesh(&Pose::IDENTITY, &model.visual)],
                color: [0.2, 0.5, 0.7, 1.0],
            });
        }
        for s in &sim.world.scenery {
            entities.push(SceneEntity {
                id: format!("scenery/{}", s.name),
                frame_id: s.name.clone(),
                shapes: s.shapes.iter().filter_map(|(p, c)| shape(p, c)).collect(),
                color: [0.6, 0.45, 0.3, 0.6],
            });
        }
        let t = sim.world.time();
        self.log
            .scene(t, &entities)
            .map_err(|e| log_error(&self.path, e))?;
        let static_frames: Vec<FrameTransform> = sim
            .world
            .scenery
            .iter()
            .map(|s| FrameTransform::new(WORLD_FRAME, s.name.clone(), Pose::from(&s.world_pose)))
            .collect();
        self.log
            .transforms(t, &static_frames)
            .map_err(|e| log_error(&self.path, e))
    }

    /// Logs the state of the simulation at its current time.
    pub fn control_step(&mut self, sim: &Simulation) -> Result<()> {
        let t = sim.world.time();
        self.transforms.clear();
        self.transforms.push(FrameTransform::new(
            WORLD_FRAME,
            WRIST_FRAME,
            Pose::from(sim.world.wrist()),
        ));
        for (i, object) in sim.world.objects.iter().enumerate() {
            self.transforms.push(FrameTransform::new(
                WORLD_FRAME,
                object.name.clone(),
                Pose::from(&sim.world.object_pose(i)),
            ));
        }
        let map = |e| log_error(&self.path, e);
        if let Some(hand) = &sim.hand {
            for (b, body) in hand.model.bodies.iter().enumerate() {
                self.transforms.push(FrameTransform::new(
                    WRIST_FRAME,
                    body.name.clone(),
                    Pose::from(&hand.physics.body_pose(&sim.world, b)),
                ));
            }
            let d = &hand.model.description;
            let names: Vec<&str> = d.joints.iter().map(|j| j.name.as_str()).collect();
            let o = &hand.outputs;
            let effort: Vec<f64> = (0..names.len())
                .map(|j| {
                    o.torque[j]
                        - o.stiffness[j] * (hand.q[j] - o.target[j])
                        - o.damping[j] * hand.qd[j]
                })
                .collect();
            self.log
                .joint_states(t, &names, &hand.q, &hand.qd, &effort)
                .map_err(map)?;
            let mut values: Vec<(String, f64)> = Vec::new();
            for (i, c) in d.commands.iter().enumerate() {
                values.push((format!("command.{}", c.name), hand.command()[i]));
            }
            for (i, a) in d.actuators.iter().enumerate() {
                values.push((format!("actuator.{}", a.name), o.actuator_position[i]));
                values.push((format!("sigma.{}", a.name), o.synergy[i]));
                values.push((format!("tendon_force.{}", a.name), o.tendon_force[i]));
            }
            let borrowed: Vec<(&str, f64)> = values.iter().map(|(k, v)| (k.as_str(), *v)).collect();
            self.log
                .values("/hand/synergy", t, &borrowed)
                .map_err(map)?;

            // Contact wrench of each body about its origin, in the world frame.
            self.wrenches.clear();
            let wrist = sim.world.wrist();
            for (b, body) in hand.model.bodies.iter().enumerate() {
                let forces: Vec<_> = hand
                    .physics
                    .contacts()
                    .iter()
                    .filter(|c| c.body == b)
                    .map(|c| c.contact)
                    .collect();
                if forces.is_empty() {
                    continue;
                }
                let origin = hand.physics.body_pose(&sim.world, b).translation.vector;
                let (force, torque) = wrench_about(&forces, &origin);
                let point = wrist * nalgebra::Point3::from(origin);
                let (force, torque) = (wrist.rotation * force, wrist.rotation * torque);
                self.wrenches.push(ContactWrench {
                    link: body.name.clone(),
                    point: [point.x, point.y, point.z],
                    force: [force.x, force.y, force.z],
                    torque: [torque.x, torque.y, torque.z],
                });
            }
            self.log
                .contact_wrenches(t, &self.wrenches)
                .map_err(|e| log_error(&self.path, e))?;
        }
        self.log
            .transforms(t, &self.transforms)
            .map_err(|e| log_error(&self.path, e))
    }

    pub fn event(&mut self, t: f64, name: &str, message: &str) -> Result<()> {
        self.log
            .event(t, name, message)
            .map_err(|e| log_error(&self.path, e))
    }

    /// Writes the result, without its [`WALL_CLOCK_FIELDS`], and closes the file.
    pub fn finish(mut self, t: f64, result: &serde_json::Value) -> Result<PathBuf> {
        let mut result = result.clone();
        if let Some(fields) = result.as_object_mut() {
            for field in WALL_CLOCK_FIELDS {
                fields.remove(field);
            }
        }
        self.log
            .result(t, &result)
            .map_err(|e| log_error(&self.path, e))?;
        let path = self.path.clone();
        self.log.finish().map_err(|e| log_error(&path, e))
    }
}
