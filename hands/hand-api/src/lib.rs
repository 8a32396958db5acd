//! The hand plugin API.
//!
//! A hand is a [`HandEmulator`]: given the joint state, the contact torques and a command, it
//! returns joint torques and implicit joint springs every physics substep. It never sees the
//! physics engine, only plain arrays, so the same hand runs in process or behind the versioned
//! C ABI of [`abi`] as a dynamically loaded plugin ([`HandPlugin`], [`export_hand!`]). It tells
//! the host what it is once, when it is created ([`HandDescription`]).
//!
//! Most hands are adaptive-synergy hands, built on the generic emulator of the `synergy-hand`
//! crate, which reads the transmission from the hand's URDF.

pub mod abi;
mod description;
mod emulator;
mod error;

pub use description::{
    ActuatorSpec, CommandSpec, GraspFrame, HandConfig, HandDescription, JointRole, JointSpec,
    LoopClosure,
};
pub use emulator::{HandEmulator, HandPlugin, SubstepIn, SubstepOut, SubstepOutputs};
pub use error::HandError;
