//! The normals planner: approaches against surface normals, no kept candidate colliding
//! on real meshes, bad input, determinism and the C ABI.

#[path = "../../planner-api/tests/fixtures/mod.rs"]
mod fixtures;

use fixtures::{isometry, small_box};
use nalgebra::{Point3, Vector3};
use normals::NormalsPlanner;
use planner_api::{PlanRequest, PlanResponse, Planner, PlannerError};

fn plan(request: &PlanRequest) -> Result<PlanResponse, PlannerError> {
    NormalsPlanner::default().plan(request)
}

#[test]
fn candidates_approach_against_the_surface_normal() {
    let request = small_box();
    let response = plan(&request).unwrap();
    assert_eq!(response.candidates.len(), 40);
    assert!(response.boxes.is_empty());
    let centre = Point3::new(0.2, -0.1, 0.03);
    let half = Vector3::new(0.03, 0.02, 0.03);
    let mut faces = std::collections::BTreeSet::new();
    for candidate in &response.candidates {
        let pose = isometry(&candidate.pose);
        let z = pose * Vector3::z();
        // z is minus a face normal of the box: one axis, either sign.
        let axis = (0..3)
            .max_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
            .unwrap();
        assert!((z[axis].abs() - 1.0).abs() < 1e-12, "z = {z}");
        faces.insert((axis, z[axis] > 0.0));
        // The palm is 5 mm outside that face, on the side the normal points to.
        let local = pose * Point3::origin() - centre;
        assert!(
            (-local[axis] * z[axis] - (half[axis] + 0.005)).abs() < 1e-9,
            "{local}"
        );
    }
    assert!(
        faces.len() >= 5,
        "normals of most faces are sampled: {faces:?}"
    );
}

#[test]
fn rolls_are_random() {
    let response = plan(&small_box()).unwrap();
    let x: Vec<Vector3<f64>> = response
        .candidates
        .iter()
        .map(|c| isometry(&c.pose) * Vector3::x())
        .collect();
    assert!(x.windows(2).all(|w| (w[0] - w[1]).norm() > 1e-6));
}

fixtures::sampling_planner_tests! {
    plan: plan,
    table: normals::grasp_planner_plugin_v1,
    extra_bad_params: [],
    reason: "Approaching a concave or curved surface, the hand often meets the object.",
}
