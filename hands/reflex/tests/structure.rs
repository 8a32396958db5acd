//! The ReFlex's joints, transmission, commands, masses and dimensions, and its configuration
//! errors, without physics.

mod common;

use std::f64::consts::FRAC_PI_2;

use common::{ROLES, error_on_the_public_softhand_urdf, joints_by_role, run_emulator};
use grasp_sim::hand::model::HandModel;
use hand_api::{HandConfig, HandEmulator, HandError, HandPlugin, JointRole};
use reflex::{Reflex, model};

fn reflex() -> Reflex {
    Reflex::create(&HandConfig::default()).expect("the built-in ReFlex builds")
}

#[test]
fn joints_have_the_roles_of_the_competition_model() {
    let hand = reflex();
    let d = hand.description();
    d.validate().expect("a consistent description");
    assert_eq!(d.name, "reflex");
    assert_eq!(
        joints_by_role(d),
        [6, 2, 3, 0, 0],
        "joints by role {ROLES:?}"
    );
    assert_eq!(d.actuators.len(), 3);
    let role = |name: &str| &d.joints[d.joint_index(name).expect(name)].role;
    for f in 1..=3 {
        assert_eq!(role(&model::proximal_joint(f)), &JointRole::Underactuated);
        assert_eq!(role(&model::distal_joint(f)), &JointRole::Underactuated);
        assert_eq!(
            role(&model::wire_joint(f)),
            &JointRole::Synergy { actuator: f - 1 }
        );
    }
    assert_eq!(role("preshape_1"), &JointRole::Direct);
    assert_eq!(role("preshape_2"), &JointRole::Direct);

    let names: Vec<&str> = d.commands.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["finger_1", "finger_2", "finger_3", "preshape"]);
    assert_eq!(d.open_command, [0.0, 0.0, 0.0, 0.0]);
    assert_eq!(d.closed_command, [1.0, 1.0, 1.0, 0.0]);
    assert!(d.gravity_compensation);
}

#[test]
fn transmission_stiffness_and_rest_are_the_competition_figures() {
    let hand = reflex();
    let m = hand.synergy_hand().model();
    let d = &m.description;
    let r = &m.synergy.r;
    assert_eq!(r.shape(), (3, 6));
    for f in 1..=3 {
        let col = |name: String| {
            let j = d.joint_index(&name).unwrap();
            m.underactuated.iter().position(|&u| u == j).unwrap()
        };
        let (p, q) = (col(model::proximal_joint(f)), col(model::distal_joint(f)));
        let row = f - 1;
        for c in 0..6 {
            let expected = if c == p {
                1.0
            } else if c == q {
                0.234126
            } else {
                0.0
            };
            assert!(
                (r[(row, c)] - expected).abs() < 1e-6,
                "R[{row}, {c}] = {}",
                r[(row, c)]
            );
        }
        assert_eq!(m.synergy.e[(p, p)], 1.0);
        assert_eq!(m.synergy.e[(q, q)], 2.0);
        assert_eq!(m.synergy.q_rest[p], -0.34);
        assert_eq!(m.synergy.q_rest[q], 0.0);
    }
    assert_eq!(m.sigma_scaling, [3.6; 3]);
    assert_eq!(m.sigma_offset, [-0.1; 3]);
    assert_eq!(m.synergy.effort_scaling, -1.0);
}

#[test]
fn masses_and_dimensions_follow_the_real_hand() {
    let hand = reflex();
    let body_model = HandModel::from_description(hand.description()).unwrap();
    let total: f64 = body_model.bodies.iter().map(|b| b.mass.mass).sum();
    assert!((total - 0.93).abs() < 1e-9, "total mass {total} kg");

    // 66 mm from the proximal joint to the flexure along the phalanx.
    for f in 1..=3 {
        let j = body_model
            .description
            .joint_index(&model::distal_joint(f))
            .unwrap();
        let origin = body_model.joints[j].origin.translation.vector;
        assert!((origin.x - 0.066).abs() < 1e-12, "finger {f}: {origin:?}");
    }
}

#[test]
fn finger_bases_axes_and_base_follow_the_public_model() {
    let Some(data) = test_support::test_data() else {
        return;
    };
    let hand = reflex();
    let body_model = HandModel::from_description(hand.description()).unwrap();
    // Finger bases and joint axes where the public RightHand Robotics model has them.
    let text = std::fs::read_to_string(
        data.file("hands/reflex-righthand/reflex_visualizer/urdf/rhr_visualization.URDF"),
    )
    .unwrap();
    // The public file is a xacro fragment: give it a root and the xacro namespace.
    let wrapped =
        format!(r#"<robot name="rhr" xmlns:xacro="http://www.ros.org/wiki/xacro">{text}</robot>"#);
    let doc = roxmltree::Document::parse(&wrapped).unwrap();
    let public_joint = |name: &str| {
        let joint = doc
            .descendants()
            .find(|n| n.has_tag_name("joint") && n.attribute("name") == Some(name))
            .unwrap_or_else(|| panic!("public joint {name}"));
        let numbers = |tag: &str, attribute: &str| -> Vec<f64> {
            joint
                .children()
                .find(|c| c.has_tag_name(tag))
                .and_then(|c| c.attribute(attribute))
                .unwrap()
                .split_whitespace()
                .map(|v| v.parse().unwrap())
                .collect()
        };
        (numbers("origin", "xyz"), numbers("axis", "xyz"))
    };
    let ours = |name: &str| {
        let j = &body_model.joints[body_model.description.joint_index(name).unwrap()];
        let frame = body_model.bodies[j.parent_body].rest_pose * j.origin;
        (
            frame.translation.vector,
            frame.rotation * j.axis.into_inner(),
        )
    };
    for (name, public_name) in [
        ("preshape_1", "preshape_1"),
        ("preshape_2", "preshape_2"),
        ("proximal_joint_3", "proximal_joint_3"),
    ] {
        let (xyz, axis) = public_joint(public_name);
        let (position, our_axis) = ours(name);
        for k in 0..3 {
            assert!(
                (position[k] - xyz[k]).abs() < 1e-6,
                "{name} origin {position:?} vs {xyz:?}"
            );
        }
        if name.starts_with("preshape") {
            assert!((our_axis - nalgebra::Vector3::from_column_slice(&axis)).norm() < 1e-9);
        }
    }

    // The base box spans the public base mesh's footprint.
    let mesh = grasp_geometry::load_mesh(
        data.file("hands/reflex-righthand/reflex_visualizer/meshes/base_link.STL"),
        nalgebra::Vector3::repeat(1.0),
    )
    .unwrap();
    let public = mesh.aabb().unwrap();
    // The base is the largest box of the base body.
    let (pose, half) = body_model.bodies[0]
        .collision
        .iter()
        .filter_map(|c| match &c.shape {
            grasp_geometry::CollisionShape::Cuboid { half_extents } => {
                Some((c.pose, *half_extents))
            }
            _ => None,
        })
        .max_by(|a, b| a.1.product().total_cmp(&b.1.product()))
        .unwrap();
    let base_box = (
        pose.translation.vector - half,
        pose.translation.vector + half,
    );
    for k in 0..2 {
        assert!(
            (base_box.0[k] - public.mins[k]).abs() < 2e-3,
            "base min {k}"
        );
        assert!(
            (base_box.1[k] - public.maxs[k]).abs() < 2e-3,
            "base max {k}"
        );
    }
}

#[test]
fn commands_drive_the_wires_and_swivels_in_the_project_convention() {
    let mut hand = reflex();
    let n = hand.description().joints.len();
    let out = run_emulator(&mut hand, &[1.0, 0.5, 0.0, 1.0], &vec![0.0; n], 3000);
    let (target, position, sigma) = (&out.target, &out.actuator_position, &out.synergy);
    // Wire reference c − 0.1, stopped at 0: σ = 3.6 max(c, 0.1) (spec §3.4 with c = 1 − f).
    for (a, (s, expected_sigma)) in [(0.9, 3.6), (0.4, 1.8), (0.0, 0.36)]
        .into_iter()
        .enumerate()
    {
        assert!((position[a] - s).abs() < 2e-3, "wire {a}: {}", position[a]);
        assert!(
            (sigma[a] - expected_sigma).abs() < 1e-2,
            "σ {a}: {}",
            sigma[a]
        );
    }
    // Preshape 1: the pinch, fingers 1 and 2 turned by ±π/2.
    let d = hand.description();
    let swivel = |name: &str| target[d.joint_index(name).unwrap()];
    assert!((swivel("preshape_1") - FRAC_PI_2).abs() < 1e-12);
    assert!((swivel("preshape_2") + FRAC_PI_2).abs() < 1e-12);
    let out = run_emulator(&mut hand, &[0.0, 0.0, 0.0, 0.25], &vec![0.0; n], 1);
    let target = &out.target;
    let d = hand.description();
    assert!((target[d.joint_index("preshape_1").unwrap()] - FRAC_PI_2 / 4.0).abs() < 1e-12);
    assert!((target[d.joint_index("preshape_2").unwrap()] + FRAC_PI_2 / 4.0).abs() < 1e-12);
}

#[test]
fn the_transmission_follows_the_flexure_angle() {
    let mut hand = reflex();
    let d = hand.description().clone();
    let mut q = vec![0.0; d.joints.len()];
    q[d.joint_index("distal_joint_2").unwrap()] = 1.0;
    run_emulator(&mut hand, &[0.0; 4], &q, 1);
    let m = hand.synergy_hand().model();
    let col = |name: &str| {
        let j = d.joint_index(name).unwrap();
        m.underactuated.iter().position(|&u| u == j).unwrap()
    };
    let r = hand.synergy_hand().synergy().r();
    assert!((r[(1, col("distal_joint_2"))] - 0.665619).abs() < 1e-5);
    assert!((r[(0, col("distal_joint_1"))] - 0.234126).abs() < 1e-5);
}

#[test]
fn bad_configurations_are_reported_clearly() {
    let mut config = HandConfig::default();
    config
        .parameters
        .insert("no_such_parameter".into(), serde_json::json!(1.0));
    let err = Reflex::create(&config).err().expect("rejected");
    assert!(matches!(err, HandError::Config { .. }), "{err:?}");
    assert!(err.to_string().contains("no_such_parameter"), "{err}");

    let mut config = HandConfig::default();
    config
        .parameters
        .insert("tendon_force_max".into(), serde_json::json!([1.0, 2.0]));
    let err = Reflex::create(&config).err().expect("rejected").to_string();
    assert!(
        err.contains("tendon_force_max") && err.contains("3 actuators"),
        "{err}"
    );

    let err = Reflex::create(&HandConfig {
        urdf: Some("no/such/reflex.urdf".into()),
        ..HandConfig::default()
    })
    .err()
    .expect("rejected");
    assert!(matches!(err, HandError::Read { .. }), "{err:?}");

    // Overrides that are valid are applied.
    let mut config = HandConfig::default();
    config
        .parameters
        .insert("tendon_force_max".into(), serde_json::json!([3.0]));
    assert!(Reflex::create(&config).is_ok());
}

#[test]
fn a_urdf_with_synergies_but_not_the_reflex_joints_is_reported() {
    if let Some(err) = error_on_the_public_softhand_urdf(Reflex::create) {
        assert!(err.contains("distal_joint_1"), "{err}");
    }
}

#[test]
fn the_plugin_library_is_built_and_speaks_the_hand_abi() {
    let (plugin, description) = test_support::hand_abi::describe_through_the_abi("reflex", "{}");
    assert_eq!(plugin, "reflex");
    assert_eq!(&description, reflex().description());
}
