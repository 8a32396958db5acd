//! What a hand tells the host about itself, once, when it is created.

use serde::{Deserialize, Serialize};

/// The static description of a hand: its model, its joints by role, actuators and commands.
///
/// It crosses the plugin boundary as JSON. The order of [`HandDescription::joints`] is the
/// order of every per-substep joint array.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HandDescription {
    /// Short identifier, e.g. `softhand`.
    pub name: String,
    /// One line for `agent hands`.
    pub summary: String,
    /// The kinematic and inertial model as URDF text.
    pub urdf: String,
    /// Where the URDF came from (a file path or `builtin:<name>`), for messages and for
    /// resolving relative mesh paths.
    pub urdf_source: String,
    /// Directories that `package://NAME/...` mesh paths resolve against (`<dir>/NAME/...`).
    pub package_paths: Vec<String>,
    /// Every movable joint of the model that the host must know about, by role.
    pub joints: Vec<JointSpec>,
    /// The synergy actuators (tendons), in the order of the actuator arrays.
    pub actuators: Vec<ActuatorSpec>,
    /// The command vector accepted every control step, each entry clamped to `[0, 1]`.
    pub commands: Vec<CommandSpec>,
    /// Command presets; a grasp at closure `c` commands `open + c (closed − open)`.
    pub open_command: Vec<f64>,
    pub closed_command: Vec<f64>,
    /// The frame that planners place: on the palm, z out of the palm toward the object,
    /// x along the direction an object's longest side should lie (across the fingers); the
    /// hand closes along y.
    pub grasp_frame: GraspFrame,
    /// Coulomb friction coefficient of the hand's surfaces.
    pub friction: f64,
    /// Whether the host should cancel gravity on the hand's links (the emulators of the
    /// competition add the gravity torque on every driven joint).
    pub gravity_compensation: bool,
    /// Whether the hand is made to close with its fingers on the object's support: a compliant
    /// hand whose fingers slide along the table under the object as they close, so that the
    /// palm and the table shape the grasp. A guarded approach of such a hand goes on until it
    /// touches something; one of any other hand stops before its closing fingers would reach
    /// the support. Absent from the JSON of hands that do not.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub closes_on_support: bool,
    /// Constraints that close kinematic loops (a four-bar linkage): the joints form a tree and
    /// each loop joins two of its links. Absent from the JSON of hands without loops.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub loops: Vec<LoopClosure>,
}

/// A constraint closing a kinematic loop: a point fixed on one link held at a point fixed on
/// another, free to turn about `axis` (a hinge) or about any axis (a ball joint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopClosure {
    /// For messages: the sidecar entry or URDF element it came from.
    pub name: String,
    pub link1: String,
    /// The anchor point in `link1`'s frame, m.
    pub xyz1: [f64; 3],
    pub link2: String,
    /// The anchor point in `link2`'s frame, m; it must coincide with the first anchor with every
    /// joint at its initial position.
    pub xyz2: [f64; 3],
    /// The hinge axis in `link1`'s frame; `None`: a ball joint.
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    /// A joint of the URDF that this constraint stands for: the host leaves it out of the tree.
    #[serde(default)]
    pub joint: Option<String>,
}

/// How the host treats one joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "role", rename_all = "snake_case")]
pub enum JointRole {
    /// A compliant joint moved by tendons and springs: the emulator gives its torque and its
    /// (implicit) spring.
    Underactuated,
    /// A joint that follows its partner exactly, `q = ratio q_partner + offset` (the second axis
    /// of a rolling-contact joint). The host enforces the coupling; the emulator's outputs for
    /// it are ignored. Its contact torque counts toward the partner's generalised torque.
    Matched {
        partner: String,
        ratio: f64,
        offset: f64,
    },
    /// A virtual joint standing for a synergy actuator (the model's "wire"): not simulated; its
    /// reported position is the actuator position.
    Synergy { actuator: usize },
    /// A joint driven directly by a position servo (e.g. a finger-spread motor).
    Direct,
    /// A joint the host keeps at its rest position.
    Locked,
    /// A joint with no actuator and no spring, moved only by the closed loops it is part of
    /// (see [`HandDescription::loops`]) and by contacts.
    Passive,
}

impl JointRole {
    pub fn label(&self) -> &'static str {
        match self {
            JointRole::Underactuated => "underactuated",
            JointRole::Matched { .. } => "matched",
            JointRole::Synergy { .. } => "synergy",
            JointRole::Direct => "direct",
            JointRole::Locked => "locked",
            JointRole::Passive => "passive",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointSpec {
    /// The URDF joint name.
    pub name: String,
    #[serde(flatten)]
    pub role: JointRole,
    /// Viscous joint damping, N·m·s/rad, integrated implicitly by the host.
    pub damping: f64,
    /// Reflected rotor inertia added to the joint, kg·m²; stabilises gram-scale links.
    pub armature: f64,
    /// The largest torque (N·m; force, N, for a prismatic joint) that the joint's own law can
    /// hold against a contact in a quasi-static grasp, in either direction: for an
    /// underactuated joint `Σ_a |R_aj| f_max,a` plus its spring's largest torque over the
    /// joint's range, for a direct joint its servo's. `None`: not stated (unbounded, or a
    /// hand built before hands stated it); the host then does not bound contact forces by it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_max: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActuatorSpec {
    pub name: String,
    /// The motor's stall force, in the units of the transmission (N·m per unit of `R`), as
    /// `tendon_force` is reported; `None`: no stall force (or not stated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tendon_force_max: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandSpec {
    pub name: String,
    /// What 0 and 1 mean, e.g. "0 open, 1 closed".
    pub meaning: String,
}

/// A frame fixed to a link of the hand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspFrame {
    pub link: String,
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
    pub rpy: [f64; 3],
}

/// What the host passes to a plugin's `create`, as JSON.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HandConfig {
    /// Load this URDF instead of the plugin's own model.
    #[serde(default)]
    pub urdf: Option<String>,
    /// Extra directories for `package://` mesh paths.
    #[serde(default)]
    pub package_paths: Vec<String>,
    /// Hand-specific parameter overrides (see each hand's documentation).
    #[serde(default)]
    pub parameters: serde_json::Map<String, serde_json::Value>,
}

impl HandDescription {
    /// Checks the internal consistency a host relies on; names the first problem.
    pub fn validate(&self) -> Result<(), String> {
        if self.name.is_empty() {
            return Err("hand name is empty".into());
        }
        let n_cmd = self.commands.len();
        if self.open_command.len() != n_cmd || self.closed_command.len() != n_cmd {
            return Err(format!(
                "{} commands but presets of length {} (open) and {} (closed)",
                n_cmd,
                self.open_command.len(),
                self.closed_command.len()
            ));
        }
        for (i, j) in self.joints.iter().enumerate() {
            if self.joints[..i].iter().any(|k| k.name == j.name) {
                return Err(format!("joint '{}' is listed twice", j.name));
            }
            if !(j.damping.is_finite() && j.damping >= 0.0) {
                return Err(format!(
                    "joint '{}' has invalid damping {}",
                    j.name, j.damping
                ));
            }
            if !(j.armature.is_finite() && j.armature >= 0.0) {
                return Err(format!(
                    "joint '{}' has invalid armature {}",
                    j.name, j.armature
                ));
            }
            if let Some(t) = j.torque_max
                && !(t.is_finite() && t >= 0.0)
            {
                return Err(format!(
                    "joint '{}' has invalid torque_max {t}: must be finite and at least 0",
                    j.name
                ));
            }
            match &j.role {
                JointRole::Matched {
                    partner,
                    ratio,
                    offset,
                } => {
                    let partner_role = self.joints.iter().find(|k| &k.name == partner);
                    match partner_role.map(|k| &k.role) {
                        Some(JointRole::Underactuated | JointRole::Direct) => {}
                        Some(other) => {
                            return Err(format!(
                                "joint '{}' is matched to '{}', which is {}; a partner must be underactuated or direct",
                                j.name,
                                partner,
                                other.label()
                            ));
                        }
                        None => {
                            return Err(format!(
                                "joint '{}' is matched to '{}', which is not a joint of the hand",
                                j.name, partner
                            ));
                        }
                    }
                    if !(ratio.is_finite() && offset.is_finite()) {
                        return Err(format!(
                            "joint '{}' has a non-finite mimic ratio or offset",
                            j.name
                        ));
                    }
                }
                JointRole::Synergy { actuator } if *actuator >= self.actuators.len() => {
                    return Err(format!(
                        "joint '{}' stands for actuator {} but the hand has {} actuators",
                        j.name,
                        actuator,
                        self.actuators.len()
                    ));
                }
                _ => {}
            }
        }
        for a in &self.actuators {
            if let Some(f) = a.tendon_force_max
                && !(f.is_finite() && f >= 0.0)
            {
                return Err(format!(
                    "actuator '{}' has invalid tendon_force_max {f}: must be finite and at least 0",
                    a.name
                ));
            }
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(format!("invalid friction coefficient {}", self.friction));
        }
        for l in &self.loops {
            let numbers = l.xyz1.iter().chain(&l.xyz2).chain(l.axis.iter().flatten());
            if !numbers.clone().all(|v| v.is_finite()) {
                return Err(format!("loop '{}' has a non-finite anchor or axis", l.name));
            }
            if l.axis.is_some_and(|a| a.iter().all(|v| *v == 0.0)) {
                return Err(format!("loop '{}' has a zero axis", l.name));
            }
            if l.link1 == l.link2 {
                return Err(format!(
                    "loop '{}' joins link '{}' to itself",
                    l.name, l.link1
                ));
            }
        }
        if self.loops.is_empty() && self.joints.iter().any(|j| j.role == JointRole::Passive) {
            let j = self.joints.iter().find(|j| j.role == JointRole::Passive);
            return Err(format!(
                "joint '{}' is passive but the hand closes no loop: it would hang free",
                j.map_or("", |j| j.name.as_str())
            ));
        }
        Ok(())
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The command for a grasp closed by `closure` ∈ [0, 1].
    pub fn command_at(&self, closure: f64) -> Vec<f64> {
        let c = closure.clamp(0.0, 1.0);
        self.open_command
            .iter()
            .zip(&self.closed_command)
            .map(|(open, closed)| open + c * (closed - open))
            .collect()
    }
}
