//! The JSON messages of a trial log: their JSON schemas and zero-copy serialisers.
//!
//! Foxglove reads JSON-encoded channels with a `jsonschema` schema natively (plots, raw message
//! view), and any script can read them without protobuf descriptors. The serialisers borrow the
//! caller's slices, so logging allocates nothing but the (reused) output buffer.

use std::sync::Arc;

use foxglove::{Context, FoxgloveError, RawChannel, Schema};
use serde::ser::{SerializeMap, SerializeSeq, SerializeStruct};
use serde::{Serialize, Serializer};
use serde_json::{Value, json};

use crate::contact::ContactWrench;
use crate::layout::schema_names;

/// Creates a JSON channel on `topic` in `ctx` with JSON schema `schema` named `name`.
pub(crate) fn json_channel(
    ctx: &Arc<Context>,
    topic: &str,
    name: &str,
    schema: &Value,
) -> Result<Arc<RawChannel>, FoxgloveError> {
    ctx.channel_builder(topic)
        .message_encoding("json")
        .schema(Schema::new(
            name,
            "jsonschema",
            schema.to_string().into_bytes(),
        ))
        .build_raw()
}

/// A number field. NaN and ±∞ are logged as `null` (serde_json's choice): a diverging
/// simulation is worth logging rather than refusing, so readers must accept `null`.
fn number(description: &str) -> Value {
    json!({ "type": "number", "description": description })
}

/// `{x, y, z}`, the shape of Foxglove's `Vector3`.
fn vector3(description: &str) -> Value {
    json!({
        "type": "object",
        "description": description,
        "properties": { "x": number("x"), "y": number("y"), "z": number("z") },
        "required": ["x", "y", "z"],
    })
}

/// Schema of [`JointStatesMsg`].
pub(crate) fn joint_states_schema() -> Value {
    json!({
        "title": schema_names::JOINT_STATES,
        "description": "Joint states of the simulated hand; fields absent when not logged",
        "type": "object",
        "properties": {
            "joints": {
                "type": "array",
                "items": {
                    "type": "object",
                    "properties": {
                        "name": { "type": "string" },
                        "position": number("rad (revolute) or m (prismatic)"),
                        "velocity": number("rad/s or m/s"),
                        "effort": number("N·m or N"),
                    },
                    "required": ["name"],
                },
            },
        },
        "required": ["joints"],
    })
}

/// Schema of a values topic with exactly these `keys`.
pub(crate) fn values_schema(topic: &str, keys: &[&str]) -> Value {
    let properties: serde_json::Map<String, Value> =
        keys.iter().map(|&k| (k.to_string(), number(k))).collect();
    json!({
        "title": schema_names::values(topic),
        "description": format!("Named scalar signals of {topic}"),
        "type": "object",
        "properties": properties,
        "required": keys,
    })
}

/// Schema of [`ContactWrenchesMsg`].
pub(crate) fn contact_wrenches_schema() -> Value {
    json!({
        "title": schema_names::CONTACT_WRENCHES,
        "description": "Net contact wrench per link, world frame",
        "type": "object",
        "properties": {
            "wrenches": {
                "type": "array",
                "items": {
                    "type": "object",
                    "properties": {
                        "link": { "type": "string", "description": "link frame id" },
                        "point": vector3("application point, m"),
                        "force": vector3("net contact force, N"),
                        "torque": vector3("net contact torque about point, N·m"),
                    },
                    "required": ["link", "point", "force", "torque"],
                },
            },
        },
        "required": ["wrenches"],
    })
}

/// Schema of the trial result: any JSON object; its fields are the harness's business. The
/// force check a trial reports is described (and required of no result).
pub(crate) fn trial_result_schema() -> Value {
    let newtons = |what: &str| json!({ "type": ["number", "null"], "description": what });
    json!({
        "title": schema_names::TRIAL_RESULT,
        "description": "Outcome of the trial",
        "type": "object",
        "properties": {
            "forces": {
                "type": "object",
                "description": "peak contact force per hand link against its quasi-static bound from the actuators, and the actuators' effort",
                "properties": {
                    "links": {
                        "type": "object",
                        "additionalProperties": {
                            "type": "object",
                            "properties": {
                                "peak_n": newtons("largest contact force on the link, N"),
                                "bound_n": newtons("quasi-static bound at the peak's contact point, N"),
                                "ratio": newtons("largest force-to-bound ratio"),
                            },
                        },
                    },
                    "palm": {
                        "type": "object",
                        "additionalProperties": newtons("peak contact force on a link fixed to the wrist, N"),
                    },
                    "actuators": {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "properties": {
                                "name": { "type": "string" },
                                "peak_tendon_force": newtons("largest tendon force, emulator units"),
                                "tendon_force_max": newtons("stall force, emulator units"),
                            },
                        },
                    },
                    "unphysical": {
                        "type": "boolean",
                        "description": "some link's force exceeded 3 times its bound",
                    },
                    "worst": {
                        "type": ["object", "null"],
                        "properties": {
                            "link": { "type": "string" },
                            "force_n": newtons("contact force, N"),
                            "bound_n": newtons("bound, N"),
                            "ratio": newtons("force over bound"),
                            "time_s": newtons("simulated time, s"),
                        },
                    },
                },
            },
        },
    })
}

/// `grasp.JointStates`: `{"joints": [{"name", "position"?, "velocity"?, "effort"?}, ...]}`.
///
/// One object per joint (rather than parallel arrays) so Foxglove plot paths can select by name:
/// `/joint_states.joints[:]{name=="thumb_mcp"}.position`.
pub(crate) struct JointStatesMsg<'a, S> {
    /// Joint names; the other slices are empty or the same length.
    pub(crate) names: &'a [S],
    pub(crate) position: &'a [f64],
    pub(crate) velocity: &'a [f64],
    pub(crate) effort: &'a [f64],
}

impl<S: AsRef<str>> JointStatesMsg<'_, S> {
    /// Why the slices cannot form a message, if they cannot.
    pub(crate) fn check_lengths(&self) -> Result<(), String> {
        let n = self.names.len();
        for (field, len) in [
            ("position", self.position.len()),
            ("velocity", self.velocity.len()),
            ("effort", self.effort.len()),
        ] {
            if len != 0 && len != n {
                return Err(format!(
                    "joint states: {n} names but {len} {field} values (must be {n} or 0)"
                ));
            }
        }
        Ok(())
    }
}

impl<S: AsRef<str>> Serialize for JointStatesMsg<'_, S> {
    fn serialize<Ser: Serializer>(&self, s: Ser) -> Result<Ser::Ok, Ser::Error> {
        /// The `joints` array, built on the fly.
        struct Joints<'b, 'a, S>(&'b JointStatesMsg<'a, S>);
        impl<S: AsRef<str>> Serialize for Joints<'_, '_, S> {
            fn serialize<Ser: Serializer>(&self, s: Ser) -> Result<Ser::Ok, Ser::Error> {
                let m = self.0;
                let mut seq = s.serialize_seq(Some(m.names.len()))?;
                for (i, name) in m.names.iter().enumerate() {
                    seq.serialize_element(&Joint {
                        name: name.as_ref(),
                        position: m.position.get(i).copied(),
                        velocity: m.velocity.get(i).copied(),
                        effort: m.effort.get(i).copied(),
                    })?;
                }
                seq.end()
            }
        }
        #[derive(Serialize)]
        struct Joint<'n> {
            name: &'n str,
            #[serde(skip_serializing_if = "Option::is_none")]
            position: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            velocity: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            effort: Option<f64>,
        }

        let mut st = s.serialize_struct("JointStates", 1)?;
        st.serialize_field("joints", &Joints(self))?;
        st.end()
    }
}

/// A values message: `{"command": 0.3, "sigma": 0.1}`, keys in the caller's order.
pub(crate) struct ValuesMsg<'a>(pub(crate) &'a [(&'a str, f64)]);

impl Serialize for ValuesMsg<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// `grasp.ContactWrenches`: `{"wrenches": [ContactWrench, ...]}`.
#[derive(Serialize)]
pub(crate) struct ContactWrenchesMsg<'a> {
    pub(crate) wrenches: &'a [ContactWrench],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_states_omit_fields_that_were_not_logged() {
        let msg = JointStatesMsg {
            names: &["a", "b"],
            position: &[0.5, f64::NAN],
            velocity: &[],
            effort: &[1.0, 2.0],
        };
        msg.check_lengths().unwrap();
        let v: Value = serde_json::from_slice(&serde_json::to_vec(&msg).unwrap()).unwrap();
        assert_eq!(
            v,
            json!({"joints": [
                {"name": "a", "position": 0.5, "effort": 1.0},
                {"name": "b", "position": null, "effort": 2.0},
            ]})
        );
    }

    #[test]
    fn joint_states_with_wrong_lengths_are_rejected() {
        let msg = JointStatesMsg {
            names: &["a", "b"],
            position: &[0.5],
            velocity: &[],
            effort: &[],
        };
        let err = msg.check_lengths().unwrap_err();
        assert!(err.contains("2 names but 1 position"), "{err}");
    }

    #[test]
    fn values_keep_key_order() {
        let s = serde_json::to_string(&ValuesMsg(&[("sigma", 0.1), ("command", 0.3)])).unwrap();
        assert_eq!(s, r#"{"sigma":0.1,"command":0.3}"#);
    }

    #[test]
    fn schemas_name_themselves() {
        assert_eq!(joint_states_schema()["title"], "grasp.JointStates");
        assert_eq!(contact_wrenches_schema()["title"], "grasp.ContactWrenches");
        assert_eq!(trial_result_schema()["title"], "grasp.TrialResult");
        let v = values_schema("/hand/synergy", &["command", "sigma"]);
        assert_eq!(v["title"], "grasp.Values.hand.synergy");
        assert_eq!(v["required"], json!(["command", "sigma"]));
        assert_eq!(v["properties"]["sigma"]["type"], "number");
    }
}
