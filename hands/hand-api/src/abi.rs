//! The versioned C ABI between the agent and a hand plugin library.
//!
//! A plugin library exports two symbols:
//!
//! - `grasp_hand_abi_version() -> u32`, which never changes shape, so the host can tell a
//!   plugin built for another ABI version apart from a library that is no plugin at all;
//! - `grasp_hand_plugin_v1() -> *const HandVTable`, a table of `extern "C"` functions.
//!
//! Every argument is plain data: pointers and lengths into buffers the host owns and keeps
//! alive for the call, so nothing is allocated across the boundary per call and no Rust type
//! layout other than the `#[repr(C)]` structs below and those of [`plugin_abi`] is shared.
//! Strings are UTF-8 bytes. After a panic an instance is poisoned: every later `substep`
//! returns [`STATUS_PANIC`]. Write plugins with [`crate::export_hand!`] rather than by hand.

use std::ffi::c_void;

#[doc(hidden)]
pub use plugin_abi;
use plugin_abi::{
    CreateFn, DestroyFn, create_instance, json_config, slice, slice_mut, with_instance,
};
pub use plugin_abi::{
    ErrorBuffer, RawBytes, RawSlice, RawSliceMut, STATUS_ERROR, STATUS_OK, STATUS_PANIC,
};

use crate::{HandConfig, HandPlugin, SubstepIn, SubstepOut};

/// Bumped on any change to the structs or functions of this module.
pub const HAND_ABI_VERSION: u32 = 1;
pub const ABI_VERSION_SYMBOL: &str = "grasp_hand_abi_version";
pub const ENTRY_SYMBOL: &str = "grasp_hand_plugin_v1";

/// The plugin kind, as panic messages name it.
const PLUGIN: &str = "hand";

#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RawSubstepInput {
    pub time: f64,
    pub dt: f64,
    pub command: RawSlice,
    pub q: RawSlice,
    pub qd: RawSlice,
    pub contact_torque: RawSlice,
}

#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RawSubstepOutput {
    pub torque: RawSliceMut,
    pub stiffness: RawSliceMut,
    pub target: RawSliceMut,
    pub damping: RawSliceMut,
    pub actuator_position: RawSliceMut,
    pub tendon_force: RawSliceMut,
    pub synergy: RawSliceMut,
    pub equilibrium: RawSliceMut,
}

/// The function table of a hand plugin.
#[repr(C)]
pub struct HandVTable {
    /// [`HAND_ABI_VERSION`] of the `hand-api` the plugin was built with.
    pub abi_version: u32,
    /// `size_of::<HandVTable>()` in the plugin, a second guard against a layout mismatch.
    pub struct_size: u32,
    /// The plugin's name (static bytes).
    pub name: RawBytes,
    /// Creates an instance from a JSON [`HandConfig`]; writes it to `*instance`.
    pub create: CreateFn,
    /// The instance's [`crate::HandDescription`] as JSON, valid until `destroy`.
    pub describe: unsafe extern "C" fn(
        instance: *mut c_void,
        json: *mut RawBytes,
        error: *mut ErrorBuffer,
    ) -> u32,
    pub substep: unsafe extern "C" fn(
        instance: *mut c_void,
        input: *const RawSubstepInput,
        output: *mut RawSubstepOutput,
        error: *mut ErrorBuffer,
    ) -> u32,
    pub destroy: DestroyFn,
}

// Raw pointers are not `Sync`, but the vtable only points at static, immutable data.
unsafe impl Sync for HandVTable {}

/// What the plugin side keeps per instance.
struct Instance<T> {
    hand: T,
    description_json: Vec<u8>,
}

#[doc(hidden)]
pub unsafe extern "C" fn create_shim<T: HandPlugin>(
    config: RawBytes,
    instance: *mut *mut c_void,
    error: *mut ErrorBuffer,
) -> u32 {
    let make = || {
        // SAFETY: the host passes a valid config buffer.
        let config: HandConfig = unsafe { json_config(config, "hand configuration JSON") }?;
        let hand = T::create(&config).map_err(|e| e.to_string())?;
        let description_json = serde_json::to_vec(hand.description())
            .map_err(|e| format!("cannot encode the hand description: {e}"))?;
        Ok(Instance {
            hand,
            description_json,
        })
    };
    // SAFETY: host-owned out-pointer and error buffer.
    unsafe { create_instance(instance, error, PLUGIN, make) }
}

#[doc(hidden)]
pub unsafe extern "C" fn describe_shim<T: HandPlugin>(
    instance: *mut c_void,
    json: *mut RawBytes,
    error: *mut ErrorBuffer,
) -> u32 {
    let describe = |instance: &mut Instance<T>| {
        // SAFETY: host-owned out-pointer.
        let out = unsafe { json.as_mut() }.ok_or("null output pointer")?;
        *out = RawBytes::of(&instance.description_json);
        Ok(())
    };
    // SAFETY: `instance` came from `create_shim::<T>` and is not destroyed.
    unsafe { with_instance(instance, error, PLUGIN, describe) }
}

#[doc(hidden)]
pub unsafe extern "C" fn substep_shim<T: HandPlugin>(
    instance: *mut c_void,
    input: *const RawSubstepInput,
    output: *mut RawSubstepOutput,
    error: *mut ErrorBuffer,
) -> u32 {
    let substep = |instance: &mut Instance<T>| {
        // SAFETY: host-owned, valid for the call.
        let (raw_in, raw_out) = unsafe { (input.as_ref(), output.as_mut()) };
        let (raw_in, raw_out) = (raw_in.ok_or("null input")?, raw_out.ok_or("null output")?);
        // SAFETY: the host's buffers are valid and distinct for the call.
        let input = unsafe {
            SubstepIn {
                time: raw_in.time,
                dt: raw_in.dt,
                command: slice(raw_in.command),
                q: slice(raw_in.q),
                qd: slice(raw_in.qd),
                contact_torque: slice(raw_in.contact_torque),
            }
        };
        // SAFETY: as above.
        let mut output = unsafe {
            SubstepOut {
                torque: slice_mut(raw_out.torque),
                stiffness: slice_mut(raw_out.stiffness),
                target: slice_mut(raw_out.target),
                damping: slice_mut(raw_out.damping),
                actuator_position: slice_mut(raw_out.actuator_position),
                tendon_force: slice_mut(raw_out.tendon_force),
                synergy: slice_mut(raw_out.synergy),
                equilibrium: slice_mut(raw_out.equilibrium),
            }
        };
        instance
            .hand
            .substep(&input, &mut output)
            .map_err(|e| e.to_string())
    };
    // SAFETY: `instance` came from `create_shim::<T>` and is not destroyed; the host never
    // calls one instance from two threads at once.
    unsafe { with_instance(instance, error, PLUGIN, substep) }
}

#[doc(hidden)]
pub unsafe extern "C" fn destroy_shim<T: HandPlugin>(instance: *mut c_void) {
    // SAFETY: `instance` came from `create_shim::<T>`; the host destroys it once.
    unsafe { plugin_abi::destroy_instance::<Instance<T>>(instance) }
}

/// Exports a [`HandPlugin`] type from a `cdylib` crate as a hand plugin:
///
/// ```ignore
/// hand_api::export_hand!(MyHand);
/// ```
///
/// It defines the two unmangled symbols of the ABI (`grasp_hand_abi_version`,
/// `grasp_hand_plugin_v1`) in the invoking crate, so a library exports at most one hand.
#[macro_export]
macro_rules! export_hand {
    ($hand:ty) => {
        $crate::abi::plugin_abi::export_plugin! {
            probe: grasp_hand_abi_version,
            entry: grasp_hand_plugin_v1,
            version: $crate::abi::HAND_ABI_VERSION,
            table: $crate::abi::HandVTable,
            name: <$hand as $crate::HandPlugin>::NAME,
            functions: {
                create: $crate::abi::create_shim::<$hand>,
                describe: $crate::abi::describe_shim::<$hand>,
                substep: $crate::abi::substep_shim::<$hand>,
                destroy: $crate::abi::destroy_shim::<$hand>,
            },
        }
    };
}
