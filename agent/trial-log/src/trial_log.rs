//! The trial log: one MCAP file per simulated trial.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use foxglove::messages as fg;
use foxglove::{
    Channel, Context, McapCompression, McapWriteOptions, McapWriterHandle, PartialMetadata,
    RawChannel,
};
use serde::Serialize;

use crate::contact::{ContactWrench, force_arrows};
use crate::error::LogError;
use crate::frame_transform::FrameTransform;
use crate::io_latch::{IoErrors, IoLatch};
use crate::json_messages::{self as json, ContactWrenchesMsg, JointStatesMsg, ValuesMsg};
use crate::layout::{metadata_names, schema_names, topics};
use crate::pose::Pose;
use crate::scene::SceneEntity;
use crate::sim_time::SimTime;

/// A named MCAP metadata record: string keys and values.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MetadataRecord {
    pub name: String,
    pub entries: BTreeMap<String, String>,
}

/// The file under the SDK's MCAP writer.
type LogFile = IoLatch<BufWriter<File>>;

/// Default length of contact force arrows: 1 cm per newton (fingertip forces of a few newtons
/// give arrows the size of a finger link).
pub const DEFAULT_FORCE_ARROW_SCALE: f64 = 0.01;

/// An MCAP log of one trial (one simulated grasp or competition run), readable by Foxglove.
///
/// All logging methods take the simulated time `t` in seconds and use it as the message's log
/// time, so a trial logged twice gives byte-identical files. See the crate docs for the topics.
///
/// Each log has its own Foxglove SDK [`Context`], so any number of logs can be open at once in
/// one process (e.g. trials on parallel threads), each writing only to its own file, and nothing
/// logged on the SDK's global default context ends up in them.
///
/// Call [`finish`](Self::finish) to close the file and see any error. Dropping an unfinished log
/// (an early `?` return, a panic) still closes the file, best effort, so it stays readable.
pub struct TrialLog {
    path: PathBuf,
    /// The SDK's MCAP sink; `None` once closed.
    writer: Option<McapWriterHandle<LogFile>>,
    io_errors: IoErrors,
    /// Binds the channels below to `writer` and to nothing else (see the type docs).
    context: Arc<Context>,
    transforms: Channel<fg::FrameTransforms>,
    scene: Channel<fg::SceneUpdate>,
    contact_markers: Channel<fg::SceneUpdate>,
    events: Channel<fg::Log>,
    grasp_candidates: Channel<fg::PosesInFrame>,
    joint_states: Arc<RawChannel>,
    contacts: Arc<RawChannel>,
    result: Arc<RawChannel>,
    /// `values` topics, created on first use.
    values: HashMap<String, ValuesTopic>,
    /// Reused JSON output buffer, so JSON messages allocate nothing once it has grown.
    json_buf: Vec<u8>,
    result_logged: bool,
    force_arrow_scale: f64,
}

/// A `values` channel and the keys its schema declares.
struct ValuesTopic {
    channel: Arc<RawChannel>,
    keys: Vec<String>,
}

impl TrialLog {
    /// Creates (or truncates) the log file at `path` and stores `metadata` as an MCAP metadata
    /// record named `"trial"` (seed, versions, configuration as JSON strings, ...).
    ///
    /// The parent directory must exist. Metadata keys must be unique; an empty list writes no
    /// record (the SDK skips empty metadata).
    pub fn create(path: impl AsRef<Path>, metadata: &[(String, String)]) -> Result<Self, LogError> {
        Self::create_with_records(path, metadata, &[])
    }

    /// [`create`](Self::create), and after the `"trial"` record, `records` (a command's
    /// [`metadata_names::RUN`] record, ...) in their order. Their names must differ from the
    /// `"trial"` and `"result"` records' and from each other.
    pub fn create_with_records(
        path: impl AsRef<Path>,
        metadata: &[(String, String)],
        records: &[MetadataRecord],
    ) -> Result<Self, LogError> {
        let path = path.as_ref().to_path_buf();
        for (i, record) in records.iter().enumerate() {
            let reserved = [metadata_names::TRIAL, metadata_names::RESULT];
            if reserved.contains(&record.name.as_str())
                || records[..i].iter().any(|r| r.name == record.name)
            {
                return Err(LogError::InvalidInput {
                    path,
                    reason: format!(
                        "metadata record {:?} is repeated or one of {reserved:?}",
                        record.name
                    ),
                });
            }
        }
        let mut trial = BTreeMap::new();
        for (key, value) in metadata {
            if trial.insert(key.clone(), value.clone()).is_some() {
                return Err(LogError::InvalidInput {
                    path,
                    reason: format!("trial metadata key {key:?} given twice"),
                });
            }
        }

        let file = match File::create(&path) {
            Ok(file) => file,
            Err(source) => return Err(LogError::Create { path, source }),
        };
        let (file, io_errors) = IoLatch::new(BufWriter::new(file));

        let options = McapWriteOptions::new()
            .compression(Some(McapCompression::Zstd))
            // Single-threaded compression: trials already run in parallel, and zstd's output
            // then does not depend on the machine's core count (deterministic logs).
            .compression_threads(0);
        let context = Context::new();
        let sdk = |source| sdk_error(&path, &io_errors, source);
        let writer = context
            .mcap_writer_with_options(options)
            .create(file)
            .map_err(sdk)?;
        writer
            .write_metadata(metadata_names::TRIAL, trial)
            .map_err(sdk)?;
        for record in records {
            writer
                .write_metadata(&record.name, record.entries.clone())
                .map_err(sdk)?;
        }

        // Channel and schema records are written lazily with a channel's first message, so
        // channels a trial never uses do not appear in its file.
        let log = Self {
            transforms: context.channel_builder(topics::TRANSFORMS).build(),
            scene: context.channel_builder(topics::SCENE).build(),
            contact_markers: context.channel_builder(topics::CONTACT_MARKERS).build(),
            events: context.channel_builder(topics::EVENTS).build(),
            grasp_candidates: context.channel_builder(topics::GRASP_CANDIDATES).build(),
            joint_states: json::json_channel(
                &context,
                topics::JOINT_STATES,
                schema_names::JOINT_STATES,
                &json::joint_states_schema(),
            )
            .map_err(sdk)?,
            contacts: json::json_channel(
                &context,
                topics::CONTACTS,
                schema_names::CONTACT_WRENCHES,
                &json::contact_wrenches_schema(),
            )
            .map_err(sdk)?,
            result: json::json_channel(
                &context,
                topics::RESULT,
                schema_names::TRIAL_RESULT,
                &json::trial_result_schema(),
            )
            .map_err(sdk)?,
            values: HashMap::new(),
            json_buf: Vec::new(),
            result_logged: false,
            force_arrow_scale: DEFAULT_FORCE_ARROW_SCALE,
            writer: Some(writer),
            io_errors,
            context,
            path,
        };
        log.check_io()?;
        Ok(log)
    }

    /// The log file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Sets the length of contact force arrows, metres per newton (must be finite and > 0).
    pub fn set_force_arrow_scale(&mut self, metres_per_newton: f64) -> Result<(), LogError> {
        if !(metres_per_newton.is_finite() && metres_per_newton > 0.0) {
            return Err(self.invalid(format!(
                "force arrow scale {metres_per_newton} m/N is not finite and positive"
            )));
        }
        self.force_arrow_scale = metres_per_newton;
        Ok(())
    }

    /// Logs transforms (`foxglove.FrameTransforms` on `/tf`), stamped `t`.
    pub fn transforms(&mut self, t: f64, tfs: &[FrameTransform]) -> Result<(), LogError> {
        let time = self.time(t)?;
        let msg = fg::FrameTransforms {
            transforms: tfs.iter().map(|tf| tf.to_foxglove(time.stamp)).collect(),
        };
        self.transforms.log_with_time(&msg, time.nanos);
        self.check_io()
    }

    /// Logs a set of poses in `frame_id` (`foxglove.PosesInFrame` on `/grasps/candidates`):
    /// the candidate grasp frames of a plan.
    pub fn grasp_candidates(
        &mut self,
        t: f64,
        frame_id: &str,
        poses: &[Pose],
    ) -> Result<(), LogError> {
        let time = self.time(t)?;
        let msg = fg::PosesInFrame {
            timestamp: Some(time.stamp),
            frame_id: frame_id.to_string(),
            poses: poses.iter().map(|p| p.to_foxglove()).collect(),
        };
        self.grasp_candidates.log_with_time(&msg, time.nanos);
        self.check_io()
    }

    /// Adds or replaces scene entities (`foxglove.SceneUpdate` on `/scene`).
    ///
    /// Geometry is static: call once at t = 0 with every body, attached to its frame in `/tf`;
    /// the entities then follow their frames. A later call with an existing `id` replaces that
    /// entity.
    pub fn scene(&mut self, t: f64, entities: &[SceneEntity]) -> Result<(), LogError> {
        let time = self.time(t)?;
        let entities = entities
            .iter()
            .map(|e| e.to_foxglove(time.stamp))
            .collect::<Result<_, _>>()
            .map_err(|reason| self.invalid(reason))?;
        let msg = fg::SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        self.scene.log_with_time(&msg, time.nanos);
        self.check_io()
    }

    /// Logs joint states (`grasp.JointStates` on `/joint_states`).
    ///
    /// `position`, `velocity` and `effort` each have one value per name, or are empty when not
    /// available.
    pub fn joint_states<S: AsRef<str>>(
        &mut self,
        t: f64,
        names: &[S],
        position: &[f64],
        velocity: &[f64],
        effort: &[f64],
    ) -> Result<(), LogError> {
        let time = self.time(t)?;
        let msg = JointStatesMsg {
            names,
            position,
            velocity,
            effort,
        };
        msg.check_lengths().map_err(|reason| self.invalid(reason))?;
        log_json(&mut self.json_buf, &self.joint_states, &msg, time)
            .map_err(|e| self.invalid(e))?;
        self.check_io()
    }

    /// Logs named scalars on `topic` for plotting, e.g. `("/hand/synergy", [("command", c),
    /// ("sigma", s)])` → plot path `/hand/synergy.command`.
    ///
    /// `topic` starts with `/` and is not one of the fixed [`topics`]. Its first call fixes its
    /// keys (unique, non-empty), which its schema `grasp.Values.<topic>` declares; later calls
    /// must pass the same keys in the same order.
    pub fn values(&mut self, topic: &str, t: f64, values: &[(&str, f64)]) -> Result<(), LogError> {
        let time = self.time(t)?;
        if !self.values.contains_key(topic) {
            self.new_values_topic(topic, values)?;
        }
        let Some(known) = self.values.get(topic) else {
            return Err(self.invalid(format!("values topic {topic} was not created")));
        };
        if !known
            .keys
            .iter()
            .map(String::as_str)
            .eq(values.iter().map(|(k, _)| *k))
        {
            return Err(self.invalid(format!(
                "values on {topic}: keys {:?} differ from its first message's {:?}",
                values.iter().map(|(k, _)| k).collect::<Vec<_>>(),
                known.keys
            )));
        }
        log_json(&mut self.json_buf, &known.channel, &ValuesMsg(values), time)
            .map_err(|e| self.invalid(e))?;
        self.check_io()
    }

    /// Logs per-link contact wrenches (`grasp.ContactWrenches` on `/contacts`) and draws the
    /// forces as arrows (`foxglove.SceneUpdate` on `/contacts/markers`, frame
    /// [`WORLD_FRAME`](crate::WORLD_FRAME)). Pass every link in contact, every step: each call
    /// replaces all previous arrows, so an empty slice clears them.
    pub fn contact_wrenches(&mut self, t: f64, wrenches: &[ContactWrench]) -> Result<(), LogError> {
        let time = self.time(t)?;
        log_json(
            &mut self.json_buf,
            &self.contacts,
            &ContactWrenchesMsg { wrenches },
            time,
        )
        .map_err(|e| self.invalid(e))?;
        let markers = fg::SceneUpdate {
            deletions: Vec::new(),
            entities: vec![force_arrows(wrenches, time.stamp, self.force_arrow_scale)],
        };
        self.contact_markers.log_with_time(&markers, time.nanos);
        self.check_io()
    }

    /// Logs an event (`foxglove.Log`, level INFO, on `/events`): `name` is the trial phase
    /// (`"close"`, `"lift"`, `"hold"`, `"result"`, ...) and shows as the log line's name;
    /// `message` is free text.
    pub fn event(&mut self, t: f64, name: &str, message: &str) -> Result<(), LogError> {
        let time = self.time(t)?;
        let msg = fg::Log {
            timestamp: Some(time.stamp),
            level: fg::log::Level::Info as i32,
            message: message.to_string(),
            name: name.to_string(),
            file: String::new(),
            line: 0,
        };
        self.events.log_with_time(&msg, time.nanos);
        self.check_io()
    }

    /// Logs the trial result, a JSON object: as a message (`grasp.TrialResult` on `/result`)
    /// and as the metadata record `"result"` (top-level fields; strings as they are, other
    /// values as compact JSON), so tools can read the outcome without scanning messages.
    ///
    /// Once per log.
    pub fn result(&mut self, t: f64, json: &serde_json::Value) -> Result<(), LogError> {
        let time = self.time(t)?;
        let Some(fields) = json.as_object() else {
            return Err(self.invalid(format!("trial result must be a JSON object, not {json}")));
        };
        if self.result_logged {
            return Err(self.invalid("trial result logged twice".to_string()));
        }
        self.result_logged = true;
        log_json(&mut self.json_buf, &self.result, json, time).map_err(|e| self.invalid(e))?;

        let record = fields
            .iter()
            .map(|(k, v)| {
                let v = match v {
                    serde_json::Value::String(s) => s.clone(),
                    other => other.to_string(),
                };
                (k.clone(), v)
            })
            .collect();
        self.writer()?
            .write_metadata(metadata_names::RESULT, record)
            .map_err(|source| self.mcap_error(source))?;
        self.check_io()
    }

    /// Writes the summary and closes the file; returns its path.
    pub fn finish(mut self) -> Result<PathBuf, LogError> {
        self.close()?;
        Ok(std::mem::take(&mut self.path))
    }

    /// Closes the file once; later calls do nothing.
    fn close(&mut self) -> Result<(), LogError> {
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        let file = writer.close().map_err(|source| self.mcap_error(source))?;
        self.check_io()?;
        let mut file = file.into_inner();
        file.flush().map_err(|source| LogError::Write {
            path: self.path.clone(),
            source,
        })
    }

    /// Creates the channel of a new `values` topic, after checking topic and keys.
    fn new_values_topic(&mut self, topic: &str, values: &[(&str, f64)]) -> Result<(), LogError> {
        if !topic.starts_with('/') || topics::ALL.contains(&topic) {
            return Err(self.invalid(format!(
                "values topic {topic:?} must start with '/' and not be one of {:?}",
                topics::ALL
            )));
        }
        let keys: Vec<&str> = values.iter().map(|(k, _)| *k).collect();
        for (i, key) in keys.iter().enumerate() {
            if key.is_empty() || keys[..i].contains(key) {
                return Err(self.invalid(format!(
                    "values on {topic}: key {key:?} is empty or repeated"
                )));
            }
        }
        let schema = json::values_schema(topic, &keys);
        let channel =
            json::json_channel(&self.context, topic, &schema_names::values(topic), &schema)
                .map_err(|source| self.mcap_error(source))?;
        let keys = keys.iter().map(|k| k.to_string()).collect();
        self.values
            .insert(topic.to_string(), ValuesTopic { channel, keys });
        Ok(())
    }

    fn time(&self, t: f64) -> Result<SimTime, LogError> {
        SimTime::from_secs(t).ok_or_else(|| LogError::InvalidTime {
            path: self.path.clone(),
            t,
        })
    }

    fn writer(&self) -> Result<&McapWriterHandle<LogFile>, LogError> {
        // Only `close` empties it, and nothing logs after that; still, no panics.
        self.writer
            .as_ref()
            .ok_or_else(|| self.mcap_error(foxglove::FoxgloveError::SinkClosed))
    }

    /// `Err` once any write to the file has failed.
    fn check_io(&self) -> Result<(), LogError> {
        self.io_errors.check().map_err(|source| LogError::Write {
            path: self.path.clone(),
            source,
        })
    }

    fn invalid(&self, reason: String) -> LogError {
        LogError::InvalidInput {
            path: self.path.clone(),
            reason,
        }
    }

    fn mcap_error(&self, source: foxglove::FoxgloveError) -> LogError {
        sdk_error(&self.path, &self.io_errors, source)
    }
}

impl Drop for TrialLog {
    /// Closes the file if [`finish`](TrialLog::finish) was not called, so an error or panic
    /// mid-trial still leaves a valid MCAP file. Errors cannot be reported here and are dropped.
    fn drop(&mut self) {
        let _ = self.close();
    }
}

impl std::fmt::Debug for TrialLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrialLog")
            .field("path", &self.path)
            .field("open", &self.writer.is_some())
            .finish_non_exhaustive()
    }
}

/// The error for an SDK failure: the file's I/O error if there was one (it says what actually
/// went wrong; the SDK error only wraps it), else the SDK error.
fn sdk_error(path: &Path, io_errors: &IoErrors, source: foxglove::FoxgloveError) -> LogError {
    match io_errors.check() {
        Err(io) => LogError::Write {
            path: path.to_path_buf(),
            source: io,
        },
        Ok(()) => LogError::Mcap {
            path: path.to_path_buf(),
            source,
        },
    }
}

/// Serialises `msg` into `buf` (reused, so it stops allocating once grown) and logs it on
/// `channel`. The error explains a message that cannot be JSON.
fn log_json(
    buf: &mut Vec<u8>,
    channel: &RawChannel,
    msg: &impl Serialize,
    time: SimTime,
) -> Result<(), String> {
    buf.clear();
    serde_json::to_writer(&mut *buf, msg).map_err(|e| {
        format!(
            "cannot encode a message on {} as JSON: {e}",
            channel.topic()
        )
    })?;
    channel.log_with_meta(buf, PartialMetadata::with_log_time(time.nanos));
    Ok(())
}
