//! Grasp planning with a planner plugin: the request built from the hand and object models, and
//! the plan's outputs (a JSON report, a drawing, an MCAP log).

use std::path::{Path, PathBuf};

use grasp_geometry::{CollisionShape, ObjectModel};
use grasp_sim::hand::model::HandModel;
use grasp_sim::sketch::Sketch;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use planner_api::{
    HandGeometry, HandShape, ObjectGeometry, PlanRequest, PlanResponse, Planner, Shape,
};

use crate::error::{CompetitionError, Result};

fn pose_of(iso: &Isometry3<f64>) -> planner_api::Pose {
    let q = iso.rotation.quaternion();
    let t = iso.translation.vector;
    planner_api::Pose {
        translation: [t.x, t.y, t.z],
        rotation_xyzw: [q.i, q.j, q.k, q.w],
    }
}

/// A planner pose as an isometry.
pub fn isometry_of(pose: &planner_api::Pose) -> Isometry3<f64> {
    let [x, y, z, w] = pose.rotation_xyzw;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(pose.translation)),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    )
}

fn planner_shape(shape: &CollisionShape) -> Shape {
    match shape {
        CollisionShape::Cuboid { half_extents: h } => Shape::Cuboid {
            half_extents: [h.x, h.y, h.z],
        },
        CollisionShape::Ball { radius } => Shape::Ball { radius: *radius },
        CollisionShape::Cylinder {
            half_height,
            radius,
        } => Shape::Cylinder {
            half_height: *half_height,
            radius: *radius,
        },
        CollisionShape::Capsule {
            half_height,
            radius,
        } => Shape::Capsule {
            half_height: *half_height,
            radius: *radius,
        },
        CollisionShape::Convex(part) => Shape::Convex {
            points: part.vertices.iter().map(|p| [p.x, p.y, p.z]).collect(),
        },
    }
}

/// The open hand's collision shapes in its grasp frame.
pub fn hand_geometry(model: &HandModel) -> HandGeometry {
    let to_grasp = model.grasp_frame.inverse();
    let mut shapes = Vec::new();
    for body in &model.bodies {
        for c in &body.collision {
            shapes.push(HandShape {
                link: body.name.clone(),
                pose: pose_of(&(to_grasp * body.rest_pose * c.pose)),
                shape: planner_shape(&c.shape),
            });
        }
    }
    HandGeometry {
        name: model.description.name.clone(),
        shapes,
    }
}

/// The object's surface mesh as a planner sees it.
pub fn object_geometry(object: &ObjectModel) -> ObjectGeometry {
    ObjectGeometry {
        name: object.name.clone(),
        vertices: object.visual.vertex_arrays(),
        triangles: object.visual.triangles.clone(),
    }
}

/// A plan: the request, the planner's answer, and where the object was.
#[derive(Clone, Debug)]
pub struct Plan {
    pub planner: String,
    pub request: PlanRequest,
    pub response: PlanResponse,
    /// The object's world pose (candidates are in the object frame).
    pub object_pose: Isometry3<f64>,
}

impl Plan {
    /// World poses of the grasp frame of the collision-free candidates, best first.
    pub fn ranked_world_poses(&self) -> Vec<Isometry3<f64>> {
        self.response
            .ranked()
            .iter()
            .map(|c| self.object_pose * isometry_of(&c.pose))
            .collect()
    }
}

/// Plans grasps of `object` at `object_pose` for the hand. The preferred approach is straight
/// down, the paper's "hand z".
pub fn plan(
    planner: &mut dyn Planner,
    planner_name: &str,
    hand: &HandModel,
    object: &ObjectModel,
    object_pose: Isometry3<f64>,
    params: serde_json::Map<String, serde_json::Value>,
    seed: u64,
) -> Result<Plan> {
    plan_toward(
        planner,
        planner_name,
        hand,
        object,
        object_pose,
        Vector3::new(0.0, 0.0, -1.0),
        params,
        seed,
    )
}

/// As [`plan`], with the preferred approach direction given in the world frame.
#[allow(clippy::too_many_arguments)]
pub fn plan_toward(
    planner: &mut dyn Planner,
    planner_name: &str,
    hand: &HandModel,
    object: &ObjectModel,
    object_pose: Isometry3<f64>,
    approach: Vector3<f64>,
    params: serde_json::Map<String, serde_json::Value>,
    seed: u64,
) -> Result<Plan> {
    let down = object_pose.rotation.inverse() * approach.normalize();
    let request = PlanRequest {
        object: object_geometry(object),
        hand: hand_geometry(hand),
        approach: [down.x, down.y, down.z],
        params,
        seed,
    };
    let response = planner
        .plan(&request)
        .map_err(|e| plugin_host::HostError::Planner {
            planner: planner_name.to_string(),
            reason: e.to_string(),
        })?;
    Ok(Plan {
        planner: planner_name.to_string(),
        request,
        response,
        object_pose,
    })
}

/// The plan as JSON for `agent plan --json`, in the object frame.
pub fn plan_json(plan: &Plan) -> serde_json::Value {
    let r = &plan.response;
    let free = r.candidates.iter().filter(|c| c.collision_free).count();
    serde_json::json!({
        "planner": plan.planner,
        "object": plan.request.object.name,
        "hand": plan.request.hand.name,
        "seed": plan.request.seed,
        "object_pose": pose_of(&plan.object_pose),
        "boxes": r.boxes,
        "candidates": r.candidates,
        "counts": {
            "boxes": r.boxes.len(),
            "generated": r.candidates.len(),
            "collision_free": free,
            "colliding": r.candidates.len() - free,
        },
        "planning_time_s": r.planning_time_s,
    })
}

const BOX_COLOURS: [&str; 6] = [
    "#e6550d", "#31a354", "#756bb1", "#de2d26", "#3182bd", "#fdae6b",
];

/// A drawing of the plan like the paper's figures: the object, its boxes and the candidate grasp
/// frames (the first few of each box).
pub fn plan_sketch(plan: &Plan, object: &ObjectModel, frames_per_box: usize) -> Sketch {
    let mut sketch = Sketch::new(&format!(
        "{} plan for {}: {} boxes, {} of {} candidates collision-free",
        plan.planner,
        object.name,
        plan.response.boxes.len(),
        plan.response
            .candidates
            .iter()
            .filter(|c| c.collision_free)
            .count(),
        plan.response.candidates.len()
    ));
    let to_world = plan.object_pose;
    sketch.points(
        object
            .visual
            .vertices
            .iter()
            .map(|v| to_world * v)
            .collect(),
        "#9ecae1",
    );
    for (i, b) in plan.response.boxes.iter().enumerate() {
        let centre = Point3::from(b.center);
        let axes: Vec<Vector3<f64>> = b.axes.iter().map(|a| Vector3::from(*a)).collect();
        let mut corners = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let p = centre
                        + axes[0] * sx * b.half_extents[0]
                        + axes[1] * sy * b.half_extents[1]
                        + axes[2] * sz * b.half_extents[2];
                    corners.push(to_world * p);
                }
            }
        }
        sketch.points(corners, BOX_COLOURS[i % BOX_COLOURS.len()]);
        sketch.label(to_world * centre, &format!("{i}"));
    }
    let mut shown = std::collections::HashMap::<Option<usize>, usize>::new();
    for c in plan.response.candidates.iter().filter(|c| c.collision_free) {
        let n = shown.entry(c.box_index).or_default();
        if *n < frames_per_box {
            *n += 1;
            sketch.frame(&(to_world * isometry_of(&c.pose)), 0.02);
        }
    }
    sketch
}

/// Writes the plan to an MCAP log: the object mesh and the boxes (`/scene`), the
/// collision-free candidate frames (`/grasps/candidates`, `foxglove.PosesInFrame`), and the JSON
/// report as the result.
pub fn log_plan(path: &Path, plan: &Plan, object: &ObjectModel) -> Result<PathBuf> {
    use trial_log::{FrameTransform, Pose, SceneEntity, Shape as LogShape, TrialLog, WORLD_FRAME};
    let error = |e: trial_log::LogError| CompetitionError::Log {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let metadata = vec![
        ("planner".to_string(), plan.planner.clone()),
        ("object".to_string(), object.name.clone()),
        ("hand".to_string(), plan.request.hand.name.clone()),
        ("seed".to_string(), plan.request.seed.to_string()),
        (
            "params".to_string(),
            serde_json::Value::Object(plan.request.params.clone()).to_string(),
        ),
        (
            "agent_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
    ];
    let mut log = TrialLog::create(path, &metadata).map_err(error)?;
    let frame = object.name.clone();
    log.transforms(
        0.0,
        &[FrameTransform::new(
            WORLD_FRAME,
            frame.clone(),
            Pose::from(&plan.object_pose),
        )],
    )
    .map_err(error)?;
    let mut entities = vec![SceneEntity {
        id: format!("object/{}", object.name),
        frame_id: frame.clone(),
        shapes: vec![LogShape::Mesh {
            pose: Pose::IDENTITY,
            vertices: object.visual.vertex_arrays(),
            triangles: object.visual.triangles.clone(),
        }],
        color: [0.2, 0.5, 0.7, 0.5],
    }];
    for (i, b) in plan.response.boxes.iter().enumerate() {
        let rotation = nalgebra::Rotation3::from_basis_unchecked(&[
            Vector3::from(b.axes[0]),
            Vector3::from(b.axes[1]),
            Vector3::from(b.axes[2]),
        ]);
        let pose = Isometry3::from_parts(
            Translation3::from(Vector3::from(b.center)),
            UnitQuaternion::from_rotation_matrix(&rotation),
        );
        entities.push(SceneEntity {
            id: format!("box/{i}"),
            frame_id: frame.clone(),
            shapes: vec![LogShape::Cuboid {
                pose: Pose::from(&pose),
                size: [
                    2.0 * b.half_extents[0],
                    2.0 * b.half_extents[1],
                    2.0 * b.half_extents[2],
                ],
            }],
            color: [0.9, 0.4, 0.1, 0.35],
        });
    }
    log.scene(0.0, &entities).map_err(error)?;
    let poses: Vec<Pose> = plan
        .response
        .ranked()
        .iter()
        .map(|c| Pose::from(&isometry_of(&c.pose)))
        .collect();
    log.grasp_candidates(0.0, &frame, &poses).map_err(error)?;
    log.result(0.0, &plan_json(plan)).map_err(error)?;
    log.finish().map_err(error)
}
