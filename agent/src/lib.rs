//! The simulation core and agent: hands as plugins, the adaptive-synergy emulator on rapier
//! physics, scored grasp trials and their logs.
//!
//! Nothing here is specific to a hand: hands come from plugins (`plugin_host`) through the
//! [`hand_api`] emulator interface.

// Checks are written `!(a <= b)` on purpose: they also reject NaN, which `a > b` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod colliders;
pub mod compare;
pub mod compete;
pub mod contacts;
pub mod convert;
pub mod database;
pub mod error;
pub mod hand_model;
pub mod hand_physics;
pub mod hand_runtime;
pub mod hands;
pub mod objects;
pub mod planning;
pub mod plugin_host;
pub mod recorder;
pub mod scene;
pub mod score;
pub mod simulation;
pub mod sketch;
pub mod trial;
pub mod world;

pub use error::{AgentError, Result};
