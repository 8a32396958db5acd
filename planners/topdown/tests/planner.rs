//! The top-down planner: poses over the centroid, no kept candidate colliding on real
//! meshes, bad input, determinism and the C ABI.

#[path = "../../planner-api/tests/fixtures/mod.rs"]
mod fixtures;

use fixtures::{isometry, small_box};
use nalgebra::{Point3, Vector3};
use planner_api::{PlanRequest, PlanResponse, Planner, PlannerError};
use serde_json::json;
use topdown::TopDownPlanner;

fn plan(request: &PlanRequest) -> Result<PlanResponse, PlannerError> {
    TopDownPlanner::default().plan(request)
}

#[test]
fn candidates_hover_over_the_centroid_with_random_yaws() {
    let response = plan(&small_box()).unwrap();
    assert_eq!(response.candidates.len(), 40);
    assert!(response.boxes.is_empty());
    let mut yaws = Vec::new();
    for candidate in &response.candidates {
        let pose = isometry(&candidate.pose);
        assert!((pose * Vector3::z() + Vector3::z()).norm() < 1e-12);
        // Over the centroid, 5 mm above the top face (z = 0.06).
        let origin = pose * Point3::origin();
        assert!(
            (origin - Point3::new(0.2, -0.1, 0.065)).norm() < 1e-9,
            "{origin}"
        );
        let x = pose * Vector3::x();
        yaws.push(x.y.atan2(x.x));
        // A small box fits between the fingers: nothing collides.
        assert!(candidate.collision_free);
    }
    let spread = yaws.iter().copied().fold(f64::MIN, f64::max)
        - yaws.iter().copied().fold(f64::MAX, f64::min);
    assert!(spread > 5.0, "the yaws cover the circle: {yaws:?}");
}

#[test]
fn offsets_shift_candidates_across_the_approach_within_the_disc() {
    let centred = plan(&small_box()).unwrap();
    let mut shifted_request = small_box();
    shifted_request.params = json!({"offset": 0.02}).as_object().unwrap().clone();
    let shifted = plan(&shifted_request).unwrap();
    let mut largest: f64 = 0.0;
    for (c, s) in centred.candidates.iter().zip(&shifted.candidates) {
        let (c, s) = (isometry(&c.pose), isometry(&s.pose));
        // The same yaw and height; only the position across the approach differs.
        assert!(c.rotation.angle_to(&s.rotation) < 1e-12);
        let d = s.translation.vector - c.translation.vector;
        assert!(d.z.abs() < 1e-12, "{d}");
        assert!(d.xy().norm() <= 0.02 + 1e-12, "{d}");
        largest = largest.max(d.xy().norm());
    }
    assert!(
        largest > 0.01,
        "the shifts fill the disc: largest {largest}"
    );
}

#[test]
fn the_approach_need_not_be_vertical() {
    let mut request = small_box();
    let approach = Vector3::new(1.0, 0.0, -1.0).normalize();
    request.approach = approach.into();
    let response = plan(&request).unwrap();
    let pose = isometry(&response.candidates[0].pose);
    assert!((pose * Vector3::z() - approach).norm() < 1e-12);
    // The palm plane is 5 mm beyond the nearest vertex along the approach.
    let inverse = pose.inverse();
    let nearest = request
        .object
        .vertices
        .iter()
        .map(|&v| (inverse * Point3::from(v)).z)
        .fold(f64::INFINITY, f64::min);
    assert!((nearest - 0.005).abs() < 1e-9, "{nearest}");
}

fixtures::sampling_planner_tests! {
    plan: plan,
    table: topdown::grasp_planner_plugin_v1,
    extra_bad_params: [("offset", json!(-0.01)), ("offset", json!(0.5))],
    reason: "The thumb or fingers meet the larger objects at some yaws.",
}
