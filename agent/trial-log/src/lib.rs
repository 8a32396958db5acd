//! MCAP logs of simulated grasp trials, readable by [Foxglove](https://foxglove.dev).
//!
//! Each trial (one simulated grasp or competition run) writes one `.mcap` file through a
//! [`TrialLog`]. Log times are the simulated time, so a trial's log is deterministic. Geometry
//! goes once into `/scene`, attached to frames; motion is `/tf`; signals for plotting are JSON.
//!
//! ```no_run
//! # fn main() -> Result<(), trial_log::LogError> {
//! use trial_log::{FrameTransform, Pose, SceneEntity, Shape, TrialLog};
//!
//! let mut log = TrialLog::create("trial-0001.mcap", &[("seed".into(), "1".into())])?;
//! log.scene(0.0, &[SceneEntity {
//!     id: "object".into(),
//!     frame_id: "object".into(),
//!     shapes: vec![Shape::Sphere { pose: Pose::IDENTITY, diameter: 0.06 }],
//!     color: [0.2, 0.6, 0.9, 1.0],
//! }])?;
//! for step in 0..100 {
//!     let t = step as f64 * 0.01;
//!     let z = 0.03 + 0.001 * step as f64;
//!     log.transforms(t, &[FrameTransform::new("world", "object", Pose::from_translation([0.0, 0.0, z]))])?;
//!     log.values("/hand/synergy", t, &[("command", 0.5), ("sigma", 0.4)])?;
//! }
//! log.event(1.0, "result", "object lifted")?;
//! log.result(1.0, &serde_json::json!({ "success": true }))?;
//! log.finish()?;
//! # Ok(()) }
//! ```
//!
//! # Contents of a log
//!
//! | Topic | Schema | Encoding | Written by |
//! |---|---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | protobuf | [`TrialLog::transforms`] |
//! | `/scene` | `foxglove.SceneUpdate` | protobuf | [`TrialLog::scene`] |
//! | `/joint_states` | `grasp.JointStates` | JSON | [`TrialLog::joint_states`] |
//! | *caller's*, e.g. `/hand/synergy` | `grasp.Values.hand.synergy` (`grasp.Values` + topic, `/` → `.`) | JSON | [`TrialLog::values`] |
//! | `/contacts` | `grasp.ContactWrenches` | JSON | [`TrialLog::contact_wrenches`] |
//! | `/contacts/markers` | `foxglove.SceneUpdate` | protobuf | [`TrialLog::contact_wrenches`] |
//! | `/events` | `foxglove.Log` | protobuf | [`TrialLog::event`] |
//! | `/result` | `grasp.TrialResult` | JSON | [`TrialLog::result`] |
//!
//! Metadata records: `"trial"` (from [`TrialLog::create`]), `"result"` (from
//! [`TrialLog::result`]) and the caller's (from [`TrialLog::create_with_records`]; the agent's
//! commands add `"run"`). [`read_log`] reads them and `/result` back. Chunks are
//! zstd-compressed. A channel appears in the file only once something was logged on it. The
//! names are also constants in [`topics`], [`schema_names`] and [`metadata_names`].

mod contact;
mod error;
mod frame_transform;
mod io_latch;
mod json_messages;
mod layout;
mod pose;
mod read;
mod scene;
mod sim_time;
mod trial_log;

pub use contact::{ContactWrench, WORLD_FRAME};
pub use error::LogError;
pub use frame_transform::FrameTransform;
pub use layout::{metadata_names, schema_names, topics};
pub use pose::Pose;
pub use read::{LogContents, first_log_difference, read_log};
pub use scene::{SceneEntity, Shape};
pub use trial_log::{DEFAULT_FORCE_ARROW_SCALE, MetadataRecord, TrialLog};
