//! The grasp benchmark (`agent bench --grasps`): its object class and hand-size rules on
//! constructed shapes, a small run end to end (its case count, the same JSON twice), bad input.

use std::process::Output;

use competition::grasp_bench::classes::{ObjectClass, ObjectShape};
use competition::grasp_bench::size::is_hand_sized;
use grasp_geometry::builtin::{mesh_cuboid, mesh_cylinder, mesh_sphere};
use grasp_geometry::{CollisionShape, MassProperties, ObjectModel, TriMesh};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use test_support::assert_clean_error;

fn agent(args: &[&str]) -> Output {
    test_support::run_agent(env!("CARGO_BIN_EXE_agent"), args)
}

/// An object of `mesh` (its collision shape a box of its extents, which the rules do not read)
/// turned by `rotation`.
fn object(mut mesh: TriMesh, rotation: UnitQuaternion<f64>) -> ObjectModel {
    mesh.transform(&Isometry3::from_parts(Default::default(), rotation));
    let half = mesh.aabb().unwrap().half_extents();
    ObjectModel {
        name: "constructed".into(),
        visual: mesh,
        collision: vec![(
            Isometry3::identity(),
            CollisionShape::Cuboid { half_extents: half },
        )],
        mass: MassProperties::cuboid(0.1, half),
        friction: 0.5,
        restitution: 0.0,
        source: "constructed".into(),
    }
}

fn cm(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z) * 0.01
}

/// Turned about a skew axis, so the minimum box has to be found, not read off the axes.
fn skew() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)),
        0.7,
    )
}

fn class_of(mesh: TriMesh) -> (ObjectClass, ObjectShape) {
    let shape = ObjectShape::of(&object(mesh, skew()));
    (shape.class(), shape)
}

#[test]
fn classes_of_constructed_meshes_follow_the_rules() {
    let cases = [
        (mesh_sphere(0.04, 16, 32), ObjectClass::Round),
        (mesh_cuboid(cm(5.0, 5.0, 15.0)), ObjectClass::Tall),
        (mesh_cuboid(cm(10.0, 10.0, 0.5)), ObjectClass::ThinOrFlat),
        (mesh_cuboid(cm(3.0, 3.0, 3.0)), ObjectClass::BoxLike),
        (mesh_cuboid(cm(4.0, 3.0, 2.5)), ObjectClass::BoxLike),
        (mesh_cylinder(0.035, 0.04, 48), ObjectClass::Cylindrical),
        (mesh_cylinder(0.035, 0.12, 48), ObjectClass::Tall),
        (mesh_cylinder(0.01, 0.08, 48), ObjectClass::ThinOrFlat),
    ];
    for (mesh, expected) in cases {
        let (class, shape) = class_of(mesh);
        assert_eq!(class, expected, "{shape:?}");
    }
    // The minimum box of a turned box is the box itself; the fill of a sphere is π/6.
    let (_, shape) = class_of(mesh_cuboid(cm(5.0, 5.0, 15.0)));
    for (got, want) in shape.extents.iter().zip([0.3, 0.1, 0.1]) {
        assert!((got - want).abs() < 1e-3, "{shape:?}");
    }
    let (_, sphere) = class_of(mesh_sphere(0.04, 16, 32));
    assert!(
        (sphere.fill - std::f64::consts::PI / 6.0).abs() < 0.03,
        "{sphere:?}"
    );
}

#[test]
fn class_rules_on_extents_and_fill() {
    let class =
        |e: [f64; 3], fill: f64| ObjectShape::new(e, fill * e.iter().product::<f64>()).class();
    // Any order of extents.
    assert_eq!(class([0.1, 0.3, 0.1], 1.0), ObjectClass::Tall);
    assert_eq!(class([0.2, 0.2, 0.01], 1.0), ObjectClass::ThinOrFlat);
    // A mug: compact, half full (the handle), not round.
    assert_eq!(class([0.12, 0.09, 0.08], 0.5), ObjectClass::Irregular);
    // An egg: nearly equal extents, the fill of an ellipsoid.
    assert_eq!(class([0.06, 0.045, 0.045], 0.52), ObjectClass::Round);
    // A cylinder's fill with no round cross-section is not cylindrical.
    assert_eq!(class([0.1, 0.08, 0.06], 0.78), ObjectClass::Irregular);
}

#[test]
fn hand_size_rule_on_constructed_extents() {
    let sized = |e: [f64; 3], fill: f64| {
        is_hand_sized(&ObjectShape::new(e, fill * e.iter().product::<f64>()))
    };
    // A tennis ball, a can, a cereal box, a marker, a hammer.
    assert!(sized([0.067, 0.067, 0.067], 0.52));
    assert!(sized([0.1, 0.068, 0.068], 0.78));
    assert!(sized([0.21, 0.16, 0.07], 0.9));
    assert!(sized([0.12, 0.02, 0.02], 0.6));
    assert!(sized([0.33, 0.12, 0.03], 0.2));
    // A football: wider than a grip all round.
    assert!(!sized([0.2, 0.2, 0.2], 0.52));
    // A dinner plate: too wide to reach across, and a sheet.
    assert!(!sized([0.26, 0.26, 0.025], 0.05));
    // A box of the plate's footprint is still too wide; a spoon is a sheet.
    assert!(!sized([0.26, 0.2, 0.05], 1.0));
    assert!(!sized([0.18, 0.04, 0.02], 0.1));
}

fn bench_json(jobs: &str) -> serde_json::Value {
    let o = agent(&[
        "bench", "--grasps", "--hand", "robotiq", "--only", "box", "--only", "sphere", "--mass",
        "own", "--json", "--jobs", jobs,
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON")
}

#[test]
fn a_small_benchmark_has_its_cases_and_the_same_results_twice() {
    let first = bench_json("2");
    assert_eq!(first["version"], competition::grasp_bench::CASE_SET_VERSION);
    assert_eq!(first["subset"], true);
    let cases = first["cases"].as_array().unwrap();
    assert_eq!(
        cases.len(),
        4,
        "one hand × two procedures × two objects × one mass"
    );
    let order: Vec<(&str, &str)> = cases
        .iter()
        .map(|c| {
            (
                c["approach"].as_str().unwrap(),
                c["object"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        order,
        [
            ("fixed", "box"),
            ("fixed", "sphere"),
            ("guarded", "box"),
            ("guarded", "sphere")
        ],
        "cases in set order"
    );
    assert_eq!(cases[1]["class"], "round");
    assert_eq!(cases[0]["class"], "box_like");
    for approach in ["fixed", "guarded"] {
        let all = first["summary"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["objects"] == "all" && r["approach"] == approach)
            .expect("a row over all objects for each procedure");
        assert_eq!(all["cases"], 2);
        let failed: u64 = all["failures"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(all["lifted"].as_u64().unwrap() + failed, 2, "{all}");
    }
    // One thread or two: the same numbers.
    assert_eq!(bench_json("1"), first);
}

#[test]
fn bad_benchmark_input_gets_one_clear_line() {
    let missing = test_support::scratch_dir("grasp_bench_missing").join("absent");
    let missing = missing.to_str().unwrap();
    let o = agent(&["bench", "--grasps", "--objects", missing]);
    assert_clean_error(&o, &[missing, "does not exist"]);

    let empty = test_support::scratch_dir("grasp_bench_empty");
    let empty = empty.to_str().unwrap();
    let o = agent(&["bench", "--grasps", "--objects", empty]);
    assert_clean_error(&o, &[empty, "no objects"]);

    let o = agent(&["bench", "--grasps", "--hand", "no-such-hand"]);
    assert_clean_error(&o, &["no-such-hand"]);

    let o = agent(&["bench", "--grasps", "--only", "teapot"]);
    assert_clean_error(&o, &["--only", "teapot"]);

    let o = agent(&["bench", "--grasps", "--hand", "reflex,reflex"]);
    assert_clean_error(&o, &["reflex", "once"]);

    let o = agent(&["bench", "--grasps", "--jobs", "0"]);
    assert_clean_error(&o, &["--jobs"]);
}
