//! A complete trial written and read back with the independent `mcap` crate.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{Recording, nanos, read, test_dir, try_read};
use foxglove::messages as fg;
use prost::Message as _;
use serde_json::json;
use trial_log::{ContactWrench, FrameTransform, Pose, SceneEntity, Shape, TrialLog};

const STEPS: usize = 50;
const DT: f64 = 0.01;
const JOINTS: [&str; 2] = ["index_mcp", "index_pip"];

fn t(step: usize) -> f64 {
    step as f64 * DT
}

fn scene() -> Vec<SceneEntity> {
    vec![
        SceneEntity {
            id: "palm".into(),
            frame_id: "palm".into(),
            shapes: vec![Shape::Cuboid {
                pose: Pose::IDENTITY,
                size: [0.08, 0.1, 0.02],
            }],
            color: [0.8, 0.7, 0.6, 1.0],
        },
        SceneEntity {
            id: "index_proximal".into(),
            frame_id: "index_proximal".into(),
            shapes: vec![
                Shape::Capsule {
                    pose: Pose::IDENTITY,
                    diameter: 0.018,
                    height: 0.04,
                },
                Shape::Arrow {
                    pose: Pose::IDENTITY,
                    length: 0.03,
                    diameter: 0.002,
                },
            ],
            color: [0.8, 0.7, 0.6, 1.0],
        },
        SceneEntity {
            id: "object".into(),
            frame_id: "object".into(),
            shapes: vec![
                Shape::Mesh {
                    pose: Pose::IDENTITY,
                    vertices: vec![
                        [0.0, 0.0, 0.0],
                        [0.05, 0.0, 0.0],
                        [0.0, 0.05, 0.0],
                        [0.0, 0.0, 0.05],
                    ],
                    triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
                },
                Shape::Sphere {
                    pose: Pose::from_translation([0.0, 0.0, 0.1]),
                    diameter: 0.02,
                },
                Shape::Cylinder {
                    pose: Pose::IDENTITY,
                    diameter: 0.01,
                    height: 0.2,
                },
            ],
            color: [0.2, 0.6, 0.9, 1.0],
        },
    ]
}

/// Wrenches at `step`: both links in contact on even steps, one on odd steps (the second with
/// zero force, which gets no arrow).
fn wrenches(step: usize) -> Vec<ContactWrench> {
    let f = step as f64;
    let mut w = vec![ContactWrench {
        link: "index_distal".into(),
        point: [0.01, 0.02, 0.03],
        force: [0.0, 0.0, f],
        torque: [0.1, 0.0, 0.0],
    }];
    w.push(ContactWrench {
        link: "thumb_distal".into(),
        point: [-0.01, 0.0, 0.03],
        force: if step.is_multiple_of(2) {
            [1.0, 0.0, 0.0]
        } else {
            [0.0; 3]
        },
        torque: [0.0; 3],
    });
    w
}

fn result_json() -> serde_json::Value {
    json!({ "success": true, "lift_height": 0.05, "grasp": "power", "scores": [1, 2] })
}

/// Writes the whole trial to `path`.
fn write_trial(path: &Path) {
    let metadata = [
        ("seed".to_string(), "42".to_string()),
        ("config".to_string(), r#"{"hand":"softhand"}"#.to_string()),
    ];
    let mut log = TrialLog::create(path, &metadata).unwrap();
    log.scene(0.0, &scene()).unwrap();
    log.event(0.0, "close", "closing the hand").unwrap();
    for step in 0..STEPS {
        let t = t(step);
        let z = 0.1 + 0.001 * step as f64;
        log.transforms(
            t,
            &[
                FrameTransform::new("world", "palm", Pose::from_translation([0.0, 0.0, z])),
                FrameTransform {
                    parent: "palm".into(),
                    child: "index_proximal".into(),
                    translation: [0.02, 0.0, 0.01],
                    rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
                },
            ],
        )
        .unwrap();
        let q = 0.01 * step as f64;
        log.joint_states(t, &JOINTS, &[q, 2.0 * q], &[1.0, 2.0], &[])
            .unwrap();
        log.values("/hand/synergy", t, &[("command", q), ("sigma", q / 2.0)])
            .unwrap();
        // Names as owned strings work too.
        let owned: Vec<String> = vec!["force".into()];
        log.values("/hand/tendon", t, &[(&owned[0], 10.0 * q)])
            .unwrap();
        log.contact_wrenches(t, &wrenches(step)).unwrap();
    }
    log.event(0.25, "lift", "lifting").unwrap();
    log.event(0.4, "hold", "holding").unwrap();
    log.event(t(STEPS - 1), "result", "success").unwrap();
    log.result(t(STEPS - 1), &result_json()).unwrap();
    assert_eq!(log.finish().unwrap(), path);
}

fn written_trial(name: &str) -> Recording {
    let path = test_dir(name).join("trial.mcap");
    write_trial(&path);
    read(&path)
}

fn row(schema: &str, schema_encoding: &str, encoding: &str) -> (String, String, String) {
    (schema.into(), schema_encoding.into(), encoding.into())
}

#[test]
fn channels_have_the_documented_topics_and_schemas() {
    let rec = written_trial("channels");
    // (topic, schema, schema encoding, message encoding)
    let channels = [
        ("/tf", "foxglove.FrameTransforms", "protobuf", "protobuf"),
        ("/scene", "foxglove.SceneUpdate", "protobuf", "protobuf"),
        ("/joint_states", "grasp.JointStates", "jsonschema", "json"),
        (
            "/hand/synergy",
            "grasp.Values.hand.synergy",
            "jsonschema",
            "json",
        ),
        (
            "/hand/tendon",
            "grasp.Values.hand.tendon",
            "jsonschema",
            "json",
        ),
        ("/contacts", "grasp.ContactWrenches", "jsonschema", "json"),
        (
            "/contacts/markers",
            "foxglove.SceneUpdate",
            "protobuf",
            "protobuf",
        ),
        ("/events", "foxglove.Log", "protobuf", "protobuf"),
        ("/result", "grasp.TrialResult", "jsonschema", "json"),
    ];
    let expected: BTreeMap<String, _> = channels
        .into_iter()
        .map(|(topic, schema, schema_encoding, encoding)| {
            (topic.to_string(), row(schema, schema_encoding, encoding))
        })
        .collect();
    assert_eq!(rec.channel_table(), expected);

    // Each JSON schema is valid JSON and names itself.
    for name in [
        "grasp.JointStates",
        "grasp.Values.hand.synergy",
        "grasp.ContactWrenches",
        "grasp.TrialResult",
    ] {
        let schema: serde_json::Value = serde_json::from_slice(&rec.schema_data[name]).unwrap();
        assert_eq!(schema["title"], name);
        assert_eq!(schema["type"], "object");
    }
    let values: serde_json::Value =
        serde_json::from_slice(&rec.schema_data["grasp.Values.hand.synergy"]).unwrap();
    assert_eq!(values["required"], json!(["command", "sigma"]));

    // The protobuf schemas are the SDK's descriptor sets for those messages.
    let descriptors =
        prost_types::FileDescriptorSet::decode(&rec.schema_data["foxglove.FrameTransforms"][..])
            .unwrap();
    assert!(descriptors.file.iter().any(|f| f.package() == "foxglove"
        && f.message_type.iter().any(|m| m.name() == "FrameTransforms")));

    assert!(
        rec.library.starts_with("foxglove-sdk-rust/"),
        "{}",
        rec.library
    );
    assert!(!rec.summary.chunk_indexes.is_empty());
    for chunk in &rec.summary.chunk_indexes {
        assert_eq!(chunk.compression, "zstd");
    }
}

#[test]
fn message_counts_match_what_was_logged() {
    let rec = written_trial("counts");
    let counts: BTreeMap<&str, usize> = rec
        .topics()
        .into_iter()
        .map(|topic| (topic, rec.on(topic).len()))
        .collect();
    let expected = BTreeMap::from([
        ("/tf", STEPS),
        ("/scene", 1),
        ("/joint_states", STEPS),
        ("/hand/synergy", STEPS),
        ("/hand/tendon", STEPS),
        ("/contacts", STEPS),
        ("/contacts/markers", STEPS),
        ("/events", 4),
        ("/result", 1),
    ]);
    assert_eq!(counts, expected);

    // The summary's statistics agree with the messages actually found.
    let stats = rec.summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count as usize, rec.messages.len());
    for (id, count) in &stats.channel_message_counts {
        let topic = &rec.summary.channels[id].topic;
        assert_eq!(*count as usize, expected[topic.as_str()], "{topic}");
    }
}

#[test]
fn log_times_are_the_simulated_times() {
    let rec = written_trial("times");
    let steps: Vec<u64> = (0..STEPS).map(|s| nanos(t(s))).collect();
    for topic in [
        "/tf",
        "/joint_states",
        "/hand/synergy",
        "/contacts",
        "/contacts/markers",
    ] {
        let times: Vec<u64> = rec.on(topic).iter().map(|m| m.log_time).collect();
        assert_eq!(times, steps, "{topic}");
    }
    for m in &rec.messages {
        assert_eq!(m.publish_time, m.log_time, "{}", m.topic);
    }
    let events: Vec<u64> = rec.on("/events").iter().map(|m| m.log_time).collect();
    assert_eq!(events, [0, 250_000_000, 400_000_000, nanos(t(STEPS - 1))]);
    let stats = rec.summary.stats.as_ref().unwrap();
    assert_eq!(
        (stats.message_start_time, stats.message_end_time),
        (0, nanos(t(STEPS - 1)))
    );
}

#[test]
fn transforms_decode_as_foxglove_frame_transforms() {
    let rec = written_trial("tf");
    let step = 7;
    let msg = fg::FrameTransforms::decode(&rec.on("/tf")[step].data[..]).unwrap();
    assert_eq!(msg.transforms.len(), 2);
    let palm = &msg.transforms[0];
    assert_eq!(
        (palm.parent_frame_id.as_str(), palm.child_frame_id.as_str()),
        ("world", "palm")
    );
    let p = palm.translation.unwrap();
    assert_eq!((p.x, p.y, p.z), (0.0, 0.0, 0.1 + 0.001 * step as f64));
    let q = palm.rotation.unwrap();
    assert_eq!((q.x, q.y, q.z, q.w), (0.0, 0.0, 0.0, 1.0));
    assert_eq!(palm.timestamp.unwrap().total_nanos(), nanos(t(step)));
    assert_eq!(msg.transforms[1].child_frame_id, "index_proximal");
}

#[test]
fn scene_decodes_with_entities_attached_to_their_frames() {
    let rec = written_trial("scene");
    let update = fg::SceneUpdate::decode(&rec.on("/scene")[0].data[..]).unwrap();
    let ids: Vec<(&str, &str)> = update
        .entities
        .iter()
        .map(|e| (e.id.as_str(), e.frame_id.as_str()))
        .collect();
    assert_eq!(
        ids,
        [
            ("palm", "palm"),
            ("index_proximal", "index_proximal"),
            ("object", "object")
        ]
    );
    assert!(update.entities.iter().all(|e| e.frame_locked));

    let [palm, finger, object] = &update.entities[..] else {
        unreachable!()
    };
    assert_eq!(palm.cubes.len(), 1);
    // Capsule = cylinder + 2 spheres; plus one arrow.
    assert_eq!(
        (
            finger.cylinders.len(),
            finger.spheres.len(),
            finger.arrows.len()
        ),
        (1, 2, 1)
    );
    assert_eq!(object.triangles.len(), 1);
    assert_eq!(object.triangles[0].points.len(), 4);
    assert_eq!(
        object.triangles[0].indices,
        [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]
    );
    assert_eq!((object.spheres.len(), object.cylinders.len()), (1, 1));
    let c = object.cylinders[0].size.unwrap();
    assert_eq!((c.x, c.y, c.z), (0.01, 0.01, 0.2));
    let colour = object.triangles[0].color.unwrap();
    assert!((colour.b - 0.9).abs() < 1e-6);
}

#[test]
fn contact_wrenches_are_json_and_arrows() {
    let rec = written_trial("contacts");
    let contacts = rec.json("/contacts");
    assert_eq!(
        contacts[3]["wrenches"][0],
        json!({
            "link": "index_distal",
            "point": {"x": 0.01, "y": 0.02, "z": 0.03},
            "force": {"x": 0.0, "y": 0.0, "z": 3.0},
            "torque": {"x": 0.1, "y": 0.0, "z": 0.0},
        })
    );
    assert_eq!(contacts[3]["wrenches"][1]["link"], "thumb_distal");

    let markers = rec.on("/contacts/markers");
    // Step 0: index force is zero, thumb pushes → 1 arrow; step 1: index only; step 2: both.
    let arrows: Vec<usize> = markers[..3]
        .iter()
        .map(|m| {
            fg::SceneUpdate::decode(&m.data[..]).unwrap().entities[0]
                .arrows
                .len()
        })
        .collect();
    assert_eq!(arrows, [1, 1, 2]);
    let update = fg::SceneUpdate::decode(&markers[2].data[..]).unwrap();
    let entity = &update.entities[0];
    assert_eq!(entity.frame_id, trial_log::WORLD_FRAME);
    let arrow = entity.arrows[0];
    let tail = arrow.pose.unwrap().position.unwrap();
    assert_eq!((tail.x, tail.y, tail.z), (0.01, 0.02, 0.03));
    let length = arrow.shaft_length + arrow.head_length;
    assert!(
        (length - 2.0 * trial_log::DEFAULT_FORCE_ARROW_SCALE).abs() < 1e-12,
        "{length}"
    );
}

#[test]
fn joint_states_and_values_are_plottable_json() {
    let rec = written_trial("json");
    let joints = rec.json("/joint_states");
    assert_eq!(
        joints[10],
        json!({"joints": [
            {"name": "index_mcp", "position": 0.1, "velocity": 1.0},
            {"name": "index_pip", "position": 0.2, "velocity": 2.0},
        ]})
    );
    let synergy = rec.json("/hand/synergy");
    assert_eq!(synergy[10], json!({"command": 0.1, "sigma": 0.05}));
    let tendon = rec.json("/hand/tendon");
    assert_eq!(tendon[10], json!({"force": 1.0}));
}

#[test]
fn events_decode_as_foxglove_logs() {
    let rec = written_trial("events");
    let events: Vec<(String, String, i32, u64)> = rec
        .on("/events")
        .iter()
        .map(|m| {
            let log = fg::Log::decode(&m.data[..]).unwrap();
            (
                log.name,
                log.message,
                log.level,
                log.timestamp.unwrap().total_nanos(),
            )
        })
        .collect();
    let info = fg::log::Level::Info as i32;
    assert_eq!(
        events,
        [
            ("close".into(), "closing the hand".into(), info, 0),
            ("lift".into(), "lifting".into(), info, 250_000_000),
            ("hold".into(), "holding".into(), info, 400_000_000),
            ("result".into(), "success".into(), info, nanos(t(STEPS - 1))),
        ]
    );
}

#[test]
fn metadata_records_hold_trial_and_result() {
    let rec = written_trial("metadata");
    assert_eq!(
        rec.metadata("trial"),
        &BTreeMap::from([
            ("seed".to_string(), "42".to_string()),
            ("config".to_string(), r#"{"hand":"softhand"}"#.to_string()),
        ])
    );
    assert_eq!(
        rec.metadata("result"),
        &BTreeMap::from([
            ("success".to_string(), "true".to_string()),
            ("lift_height".to_string(), "0.05".to_string()),
            ("grasp".to_string(), "power".to_string()),
            ("scores".to_string(), "[1,2]".to_string()),
        ])
    );
    assert_eq!(rec.json("/result"), [result_json()]);

    // Indexed readers find the records through the summary, too.
    let mut indexed: Vec<String> = Vec::new();
    for index in &rec.summary.metadata_indexes {
        let record = mcap::read::metadata(&rec.bytes, index).unwrap();
        assert_eq!(&record.metadata, rec.metadata(&record.name));
        indexed.push(record.name);
    }
    assert_eq!(indexed, ["trial", "result"]);
}

#[test]
fn same_trial_gives_identical_bytes() {
    let dir = test_dir("deterministic");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    write_trial(&a);
    write_trial(&b);
    assert!(
        std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
        "logs of the same trial differ"
    );
}

/// The reader used above really checks the file: corrupting one byte of a chunk or of the
/// summary makes it fail.
#[test]
fn reader_rejects_corrupted_files() {
    let rec = written_trial("corrupt");
    let chunk = &rec.summary.chunk_indexes[0];
    let footer = mcap::read::footer(&rec.bytes).unwrap();
    let targets = [
        (chunk.chunk_start_offset + chunk.chunk_length / 2) as usize,
        footer.summary_start as usize + 20,
    ];
    for at in targets {
        let mut bytes = rec.bytes.clone();
        bytes[at] ^= 0x55;
        assert!(
            try_read(bytes).is_err(),
            "flipping byte {at} went unnoticed"
        );
    }
}
