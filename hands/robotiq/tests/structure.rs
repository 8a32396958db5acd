//! The gripper's joints, linkage transmission, commands and modes, masses and dimensions, and
//! its configuration errors, without physics.

mod common;

use common::{ROLES, error_on_the_public_softhand_urdf, joints_by_role, run_emulator};
use grasp_sim::hand::model::HandModel;
use hand_api::{HandConfig, HandEmulator, HandError, HandPlugin, JointRole};
use nalgebra::{Isometry3, Point3, Vector3};
use robotiq::grasp_mode::{GraspMode, PINCH_SPREAD, SCISSOR_CLOSED, SPREAD_LIMITS};
use robotiq::model::{FINGERS, Finger};
use robotiq::{Robotiq, linkage, model};

fn gripper(mode: &str) -> Robotiq {
    let mut config = HandConfig::default();
    config
        .parameters
        .insert("mode".into(), serde_json::json!(mode));
    Robotiq::create(&config).expect("the gripper builds")
}

#[test]
fn joints_actuators_and_commands() {
    let hand = Robotiq::create(&HandConfig::default()).unwrap();
    let d = hand.description();
    d.validate().expect("a consistent description");
    assert_eq!(d.name, "robotiq");
    assert_eq!(hand.options().mode, GraspMode::Basic);
    assert_eq!(
        joints_by_role(d),
        [9, 2, 0, 0, 0],
        "joints by role {ROLES:?}"
    );
    assert_eq!(d.actuators.len(), 3);
    for finger in FINGERS {
        for n in 1..=3 {
            let j = d.joint_index(&finger.joint(n)).unwrap();
            assert_eq!(d.joints[j].role, JointRole::Underactuated);
        }
    }
    for finger in [Finger::B, Finger::C] {
        let j = d.joint_index(&finger.base_joint()).unwrap();
        assert_eq!(d.joints[j].role, JointRole::Direct);
    }
    assert!(
        d.joint_index(&Finger::A.base_joint()).is_none(),
        "A's base is fixed"
    );
    let names: Vec<&str> = d.commands.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["finger_a", "finger_b", "finger_c", "scissor"]);
    assert_eq!(d.open_command, [0.0; 4]);
    assert_eq!(d.closed_command, [1.0, 1.0, 1.0, 0.0]);

    // Every mode builds; scissor mode closes with the scissor command and has its own frame.
    for mode in GraspMode::ALL {
        let hand = gripper(mode.name());
        hand.description().validate().unwrap();
        assert_eq!(hand.options().mode, mode);
    }
    let scissor = gripper("scissor");
    assert_eq!(scissor.description().closed_command, [0.0, 0.0, 0.0, 1.0]);
    assert_ne!(scissor.description().grasp_frame, d.grasp_frame);
}

#[test]
fn the_linkage_transmission_is_in_the_model() {
    let hand = Robotiq::create(&HandConfig::default()).unwrap();
    let m = hand.synergy_hand().model();
    let d = &m.description;
    let col = |name: String| {
        let j = d.joint_index(&name).unwrap();
        m.underactuated.iter().position(|&u| u == j).unwrap()
    };
    let r = &m.synergy.r;
    assert_eq!(r.shape(), (3, 9));
    for (row, finger) in FINGERS.into_iter().enumerate() {
        let [p, q, s] = [1, 2, 3].map(|n| col(finger.joint(n)));
        assert_eq!([r[(row, p)], r[(row, q)], r[(row, s)]], [1.0, 1.0, 0.0]);
        assert_eq!(r.row(row).iter().filter(|v| **v != 0.0).count(), 2);
        let e = &m.synergy.e;
        assert!((e[(p, p)] - linkage::PROXIMAL_STIFFNESS).abs() < 1e-12);
        assert!((e[(q, q)] - linkage::MIDDLE_STIFFNESS).abs() < 1e-12);
        assert!((e[(s, s)] - linkage::DISTAL_STIFFNESS).abs() < 1e-12);
        assert!((m.synergy.q_rest[q] - linkage::MIDDLE_REST).abs() < 1e-12);
    }
    // The figures reproduce spec §3.5's rates: θ₁ = 0.5° and θ₂ = 0.9° per unit of g.
    let f_per_unit = linkage::FREE_CLOSING_TENDON_FORCE / 255.0;
    assert!((f_per_unit / linkage::PROXIMAL_STIFFNESS - 0.5_f64.to_radians()).abs() < 1e-12);
    assert!((f_per_unit / linkage::MIDDLE_STIFFNESS - 0.9_f64.to_radians()).abs() < 1e-12);
    assert!((linkage::MIDDLE_REST + 126_f64.to_radians()).abs() < 1e-12);
    assert_eq!(m.sigma_scaling, [linkage::SYNERGY_SCALING; 3]);
    assert_eq!(m.synergy.effort_scaling, -1.0);
}

/// The public articulated model, and a joint's origin in it.
struct PublicModel(String);

impl PublicModel {
    fn load(data: &test_support::TestData) -> PublicModel {
        PublicModel(
            std::fs::read_to_string(data.file(
                "hands/robotiq-3f/robotiq_3f_gripper_visualization/cfg/robotiq-3f-gripper_articulated.urdf",
            ))
            .unwrap(),
        )
    }

    fn doc(&self) -> roxmltree::Document<'_> {
        roxmltree::Document::parse(&self.0).unwrap()
    }

    fn numbers(node: roxmltree::Node, tag: &str, attribute: &str) -> Vec<f64> {
        node.children()
            .find(|c| c.has_tag_name(tag))
            .and_then(|c| c.attribute(attribute))
            .unwrap_or("0 0 0")
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect()
    }

    /// (xyz, rpy) of a joint's origin.
    fn joint(&self, name: &str) -> (Vec<f64>, Vec<f64>) {
        let doc = self.doc();
        let joint = doc
            .descendants()
            .find(|n| n.has_tag_name("joint") && n.attribute("name") == Some(name))
            .unwrap_or_else(|| panic!("public joint {name}"));
        (
            Self::numbers(joint, "origin", "xyz"),
            Self::numbers(joint, "origin", "rpy"),
        )
    }

    /// Every `<mass value>` of a link (and the palm's, which the file puts outside its link).
    fn masses(&self) -> Vec<f64> {
        self.doc()
            .descendants()
            .filter(|n| n.has_tag_name("mass"))
            .map(|n| n.attribute("value").unwrap().parse().unwrap())
            .collect()
    }
}

#[test]
fn kinematics_and_masses_follow_the_public_articulated_model() {
    let Some(data) = test_support::test_data() else {
        return;
    };
    let public = PublicModel::load(&data);
    let hand = Robotiq::create(&HandConfig::default()).unwrap();
    let body_model = HandModel::from_description(hand.description()).unwrap();

    // Masses: 1.3 kg palm, per finger 0.05 + 0.15 + 0.15 + 0.05 kg.
    let total: f64 = body_model.bodies.iter().map(|b| b.mass.mass).sum();
    let public_total: f64 = public.masses().iter().sum();
    assert!((public_total - 2.5).abs() < 1e-9);
    assert!((total - public_total).abs() < 1e-9, "total mass {total} kg");

    // The finger chain's joint origins (in their parent links) are the public ones.
    let joint = |finger: Finger, n: usize| {
        let j = &body_model.joints[body_model
            .description
            .joint_index(&finger.joint(n))
            .unwrap()];
        let (_, parent_link_pose) = body_model.link(&finger.link(n - 1)).unwrap();
        parent_link_pose.inverse() * j.origin
    };
    for (finger, public_finger) in [(Finger::A, "middle"), (Finger::B, "1"), (Finger::C, "2")] {
        for n in 1..=3 {
            let ours = joint(finger, n);
            let (xyz, rpy) = public.joint(&format!("finger_{public_finger}_joint_{n}"));
            let expected =
                grasp_sim::convert::urdf_pose([xyz[0], xyz[1], xyz[2]], [rpy[0], rpy[1], rpy[2]]);
            assert!(
                (ours.translation.vector - expected.translation.vector).norm() < 1e-9
                    && ours.rotation.angle_to(&expected.rotation) < 1e-9,
                "{} vs public finger_{public_finger}_joint_{n}",
                finger.joint(n)
            );
        }
    }

    // Finger bases: the public palm frame is ours turned so that (x, y, z)_public =
    // (x, z − 0.054, −y)_ours.
    let to_public = |p: Vector3<f64>| Vector3::new(p.x, p.z - 0.054, -p.y);
    let base = |finger: Finger| {
        let (body, pose) = body_model.link(&finger.link(0)).unwrap();
        (body_model.bodies[body].rest_pose * pose)
            .translation
            .vector
    };
    for (finger, public_joint) in [
        (Finger::A, "palm_finger_middle_joint"),
        (Finger::B, "palm_finger_1_joint"),
        (Finger::C, "palm_finger_2_joint"),
    ] {
        let (xyz, _) = public.joint(public_joint);
        let ours = to_public(base(finger));
        assert!(
            (ours - Vector3::new(xyz[0], xyz[1], xyz[2])).norm() < 1e-9,
            "{finger:?}: {ours:?} vs {xyz:?}"
        );
    }
}

#[test]
fn the_mass_is_the_real_hand_s_and_the_open_fingertips_reach_beyond_the_palm() {
    let hand = Robotiq::create(&HandConfig::default()).unwrap();
    let body_model = HandModel::from_description(hand.description()).unwrap();
    // 1.3 kg palm, per finger 0.05 + 0.15 + 0.15 + 0.05 kg.
    let total: f64 = body_model.bodies.iter().map(|b| b.mass.mass).sum();
    assert!((total - 2.5).abs() < 1e-9, "total mass {total} kg");

    // The open fingertips reach OPEN_REACH beyond the palm.
    let mut reach = f64::NEG_INFINITY;
    for finger in FINGERS {
        let (body, _) = body_model.link(&finger.link(3)).unwrap();
        let b = &body_model.bodies[body];
        for c in &b.collision {
            if let grasp_geometry::CollisionShape::Cuboid { half_extents: h } = c.shape {
                for corner in 0..8 {
                    let s = |k: usize| if corner >> k & 1 == 1 { 1.0 } else { -1.0 };
                    let p: Point3<f64> =
                        b.rest_pose * c.pose * Point3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z);
                    reach = reach.max(p.z - model::PALM_SURFACE_Z);
                }
            }
        }
    }
    assert!((reach - model::OPEN_REACH).abs() < 1e-3, "reach {reach}");
    let _: Isometry3<f64> = body_model.grasp_frame;
}

#[test]
fn modes_set_the_scissor_and_which_commands_act() {
    let spread_target = |mode: &str, individual: bool, command: [f64; 4]| {
        let mut config = HandConfig::default();
        config
            .parameters
            .insert("mode".into(), serde_json::json!(mode));
        config
            .parameters
            .insert("individual_scissor".into(), serde_json::json!(individual));
        let mut hand = Robotiq::create(&config).unwrap();
        let n = hand.description().joints.len();
        let out = run_emulator(&mut hand, &command, &vec![0.0; n], 2000);
        let d = hand.description();
        // The commanded spread (the direct joints' equilibrium).
        let [b, c] = [Finger::B, Finger::C].map(|f| {
            let j = d.joint_index(&f.base_joint()).unwrap();
            // A commanded scissor squeezes with a bounded torque: the servo's target stays
            // within that torque of the joint (here at 0).
            let squeeze = out.stiffness[j] * out.target[j].abs();
            assert!(
                squeeze <= robotiq::parameters::SCISSOR_SQUEEZE_TORQUE + 1e-9
                    || !hand.options().scissor_commanded()
            );
            out.equilibrium[j]
        });
        assert!((b - c).abs() < 1e-12, "B and C spread symmetrically");
        (b, out.actuator_position)
    };
    let full = [1.0, 0.5, 0.25, 1.0];
    let (basic, motors) = spread_target("basic", false, full);
    assert!(basic.abs() < 1e-12);
    // The finger motors follow their commands.
    for (m, c) in motors.iter().zip([1.0, 0.5, 0.25]) {
        assert!((m - c).abs() < 1e-3, "{motors:?}");
    }
    assert!((spread_target("pinch", false, full).0 - PINCH_SPREAD).abs() < 1e-12);
    assert!((spread_target("wide", false, full).0 - SPREAD_LIMITS.1).abs() < 1e-12);
    // Scissor mode: the scissor command closes B and C, the fingers stay open.
    let (scissor, motors) = spread_target("scissor", false, full);
    assert!((scissor - SCISSOR_CLOSED).abs() < 1e-12);
    assert!(motors.iter().all(|m| *m == 0.0), "{motors:?}");
    assert!(
        (spread_target("scissor", false, [1.0, 1.0, 1.0, 0.0]).0 - SPREAD_LIMITS.1).abs() < 1e-12
    );
    // Individual scissor control hands the spread to the command in any mode.
    assert!(
        (spread_target("basic", true, [0.0, 0.0, 0.0, 0.5]).0
            - robotiq::grasp_mode::commanded_spread(0.5))
        .abs()
            < 1e-12
    );
    assert!((spread_target("wide", true, full).0 - SCISSOR_CLOSED).abs() < 1e-12);
}

#[test]
fn the_distal_transmission_and_rest_follow_the_linkage_state() {
    let mut hand = Robotiq::create(&HandConfig::default()).unwrap();
    let d = hand.description().clone();
    let index = |name: String| d.joint_index(&name).unwrap();
    let mut q = vec![0.0; d.joints.len()];
    // Finger A with its proximal stopped short and its middle broken away; finger B in the
    // parallel phase.
    q[index(Finger::A.joint(1))] = 0.3;
    q[index(Finger::A.joint(2))] = 0.3;
    q[index(Finger::B.joint(1))] = 0.4;
    let target = run_emulator(&mut hand, &[0.0; 4], &q, 1).target;
    assert_eq!(target[index(Finger::A.joint(3))], linkage::DISTAL_REST);
    assert!(
        (target[index(Finger::B.joint(3))] + 0.4).abs() < 1e-12,
        "kept parallel"
    );
    let m = hand.synergy_hand().model();
    let col = |name: String| {
        let j = d.joint_index(&name).unwrap();
        m.underactuated.iter().position(|&u| u == j).unwrap()
    };
    let r = hand.synergy_hand().synergy().r();
    assert!((r[(0, col(Finger::A.joint(3)))] - linkage::DISTAL_CURL_RATIO).abs() < 1e-12);
    assert_eq!(r[(1, col(Finger::B.joint(3)))], 0.0);
}

#[test]
fn bad_configurations_are_reported_clearly() {
    let config = |key: &str, value: serde_json::Value| {
        let mut c = HandConfig::default();
        c.parameters.insert(key.into(), value);
        c
    };
    let err = Robotiq::create(&config("mode", serde_json::json!("fist")))
        .err()
        .expect("rejected");
    assert!(matches!(err, HandError::Config { .. }), "{err:?}");
    let text = err.to_string();
    assert!(
        text.contains("fist") && text.contains("basic, pinch, wide or scissor"),
        "{text}"
    );
    let err = Robotiq::create(&config("mode", serde_json::json!(1)))
        .err()
        .expect("rejected");
    assert!(matches!(err, HandError::Config { .. }), "{err:?}");
    let err = Robotiq::create(&config("individual_scissor", serde_json::json!("on")))
        .err()
        .expect("rejected");
    assert!(matches!(err, HandError::Config { .. }), "{err:?}");
    let err = Robotiq::create(&config("no_such_parameter", serde_json::json!(1)))
        .err()
        .expect("rejected")
        .to_string();
    assert!(err.contains("no_such_parameter"), "{err}");
    // A valid override with a mode is applied.
    let mut c = config("mode", serde_json::json!("wide"));
    c.parameters
        .insert("tendon_force_max".into(), serde_json::json!([2.0]));
    assert_eq!(Robotiq::create(&c).unwrap().options().mode, GraspMode::Wide);
}

#[test]
fn a_urdf_with_synergies_but_not_the_gripper_s_joints_is_reported() {
    if let Some(err) = error_on_the_public_softhand_urdf(Robotiq::create) {
        assert!(err.contains("finger_a_joint_1"), "{err}");
    }
}

#[test]
fn the_plugin_library_is_built_and_speaks_the_hand_abi() {
    let (plugin, description) = test_support::hand_abi::describe_through_the_abi(
        "robotiq",
        r#"{"parameters": {"mode": "pinch"}}"#,
    );
    assert_eq!(plugin, "robotiq");
    assert_eq!(&description, gripper("pinch").description());
}
