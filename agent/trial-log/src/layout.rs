//! Where things go in a trial log: topic, schema and metadata record names.
//!
//! These names are the file format other tools (Foxglove layouts, Python analysis) depend on;
//! change them only deliberately.

/// Topics of the fixed channels. [`TrialLog::values`](crate::TrialLog::values) topics are chosen
/// by the caller and may be any other topic starting with `/`.
pub mod topics {
    /// `foxglove.FrameTransforms`: the transform tree.
    pub const TRANSFORMS: &str = "/tf";
    /// `foxglove.SceneUpdate`: static geometry attached to frames.
    pub const SCENE: &str = "/scene";
    /// `grasp.JointStates` (JSON): joint positions, velocities, efforts.
    pub const JOINT_STATES: &str = "/joint_states";
    /// `grasp.ContactWrenches` (JSON): per-link contact wrenches.
    pub const CONTACTS: &str = "/contacts";
    /// `foxglove.SceneUpdate`: the contact forces as arrows.
    pub const CONTACT_MARKERS: &str = "/contacts/markers";
    /// `foxglove.Log`: trial phases and other events.
    pub const EVENTS: &str = "/events";
    /// `grasp.TrialResult` (JSON): the trial outcome.
    pub const RESULT: &str = "/result";
    /// `foxglove.PosesInFrame`: candidate grasp poses of a plan.
    pub const GRASP_CANDIDATES: &str = "/grasps/candidates";

    /// All fixed topics; `values` refuses them.
    pub const ALL: [&str; 8] = [
        GRASP_CANDIDATES,
        TRANSFORMS,
        SCENE,
        JOINT_STATES,
        CONTACTS,
        CONTACT_MARKERS,
        EVENTS,
        RESULT,
    ];
}

/// Names of the JSON schemas defined by this crate (the Foxglove ones are `foxglove.*`).
pub mod schema_names {
    /// Schema of [`JOINT_STATES`](super::topics::JOINT_STATES).
    pub const JOINT_STATES: &str = "grasp.JointStates";
    /// Schema of [`CONTACTS`](super::topics::CONTACTS).
    pub const CONTACT_WRENCHES: &str = "grasp.ContactWrenches";
    /// Schema of [`RESULT`](super::topics::RESULT).
    pub const TRIAL_RESULT: &str = "grasp.TrialResult";
    /// Prefix of the schema of a values topic; see [`values`].
    pub const VALUES_PREFIX: &str = "grasp.Values";

    /// The schema name of values topic `topic`: `/hand/synergy` → `grasp.Values.hand.synergy`.
    ///
    /// Why one name per topic: each topic's schema lists its own keys (so Foxglove can offer and
    /// check plot paths), and Foxglove keys message definitions by schema name, so two topics
    /// with different keys must not share a name.
    pub fn values(topic: &str) -> String {
        format!("{VALUES_PREFIX}{}", topic.replace('/', "."))
    }
}

/// Names of the MCAP metadata records.
pub mod metadata_names {
    /// Written by [`TrialLog::create`](crate::TrialLog::create): seed, versions, configuration.
    pub const TRIAL: &str = "trial";
    /// Written by [`TrialLog::result`](crate::TrialLog::result): the result's top-level fields.
    pub const RESULT: &str = "result";
    /// Written by the `agent` command that ran the trial or competition run: its command line
    /// and every setting, which `agent replay` re-runs it from.
    pub const RUN: &str = "run";
}
