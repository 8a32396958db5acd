//! The versioned C ABI between the agent and a grasp planner plugin library.
//!
//! It mirrors the hand ABI (`hand_api::abi`) and shares its plumbing (`plugin_abi`). A
//! plugin library exports two symbols:
//!
//! - `grasp_planner_abi_version() -> u32`, which never changes shape, so the host can tell a
//!   plugin built for another ABI version apart from a library that is no plugin at all;
//! - `grasp_planner_plugin_v1() -> *const PlannerVTable`, a table of `extern "C"` functions.
//!
//! Requests and responses cross as UTF-8 JSON ([`crate::PlanRequest`],
//! [`crate::PlanResponse`]); everything else is plain data. A response is owned by the
//! instance and stays valid until the next `plan` or `destroy` of that instance. After a
//! panic an instance is poisoned: every later `plan` returns [`STATUS_PANIC`].
//! Write plugins with [`crate::export_planner!`] rather than by hand.

use std::ffi::c_void;

#[doc(hidden)]
pub use plugin_abi;
use plugin_abi::{CreateFn, DestroyFn, bytes, create_instance, json_config, with_instance};
pub use plugin_abi::{ErrorBuffer, RawBytes, STATUS_ERROR, STATUS_OK, STATUS_PANIC};

use crate::planner::PlannerPlugin;
use crate::types::PlanRequest;

/// Bumped on any change to the structs or functions of this module.
pub const PLANNER_ABI_VERSION: u32 = 1;
/// The shape-stable version probe: `extern "C" fn() -> u32`.
pub const ABI_VERSION_SYMBOL: &str = "grasp_planner_abi_version";
/// The entry point of ABI version 1: `extern "C" fn() -> *const PlannerVTable`.
pub const ENTRY_SYMBOL: &str = "grasp_planner_plugin_v1";

/// The function table of a planner plugin.
#[repr(C)]
pub struct PlannerVTable {
    /// [`PLANNER_ABI_VERSION`] of the `planner-api` the plugin was built with.
    pub abi_version: u32,
    /// `size_of::<PlannerVTable>()` in the plugin, a second guard against a layout mismatch.
    pub struct_size: u32,
    /// The plugin's name (static UTF-8 bytes).
    pub name: RawBytes,
    /// Creates an instance from a JSON object of configuration (empty bytes: no
    /// configuration); writes it to `*instance`.
    pub create: CreateFn,
    /// Plans for a JSON [`crate::PlanRequest`]; writes the JSON [`crate::PlanResponse`],
    /// owned by the instance and valid until its next `plan` or `destroy`, to `*response`.
    pub plan: unsafe extern "C" fn(
        instance: *mut c_void,
        request: RawBytes,
        response: *mut RawBytes,
        error: *mut ErrorBuffer,
    ) -> u32,
    /// Frees an instance (null is ignored).
    pub destroy: DestroyFn,
}

// Raw pointers are not `Sync`, but the vtable only points at static, immutable data.
unsafe impl Sync for PlannerVTable {}

/// The plugin kind, as panic messages name it.
const PLUGIN: &str = "planner";

/// What the plugin side keeps per instance.
struct Instance<T> {
    planner: T,
    /// The last response, which the host reads until the next call.
    response_json: Vec<u8>,
}

#[doc(hidden)]
pub unsafe extern "C" fn create_shim<T: PlannerPlugin>(
    config: RawBytes,
    instance: *mut *mut c_void,
    error: *mut ErrorBuffer,
) -> u32 {
    let make = || {
        // SAFETY: the host passes a valid config buffer.
        let config: serde_json::Map<String, serde_json::Value> =
            unsafe { json_config(config, "planner configuration JSON (an object)") }?;
        let planner = T::create(&config).map_err(|e| e.to_string())?;
        Ok(Instance {
            planner,
            response_json: Vec::new(),
        })
    };
    // SAFETY: host-owned out-pointer and error buffer.
    unsafe { create_instance(instance, error, PLUGIN, make) }
}

#[doc(hidden)]
pub unsafe extern "C" fn plan_shim<T: PlannerPlugin>(
    instance: *mut c_void,
    request: RawBytes,
    response: *mut RawBytes,
    error: *mut ErrorBuffer,
) -> u32 {
    let plan = |instance: &mut Instance<T>| {
        // SAFETY: host-owned out-pointer.
        let out = unsafe { response.as_mut() }.ok_or("null response pointer")?;
        // SAFETY: the host passes a valid request buffer for the call.
        let request_bytes = unsafe { bytes(request) };
        let request: PlanRequest = serde_json::from_slice(request_bytes)
            .map_err(|e| format!("invalid plan request JSON: {e}"))?;
        let plan = instance.planner.plan(&request).map_err(|e| e.to_string())?;
        instance.response_json = serde_json::to_vec(&plan)
            .map_err(|e| format!("cannot encode the plan response: {e}"))?;
        *out = RawBytes::of(&instance.response_json);
        Ok(())
    };
    // SAFETY: `instance` came from `create_shim::<T>` and is not destroyed; the host never
    // calls one instance from two threads at once.
    unsafe { with_instance(instance, error, PLUGIN, plan) }
}

#[doc(hidden)]
pub unsafe extern "C" fn destroy_shim<T: PlannerPlugin>(instance: *mut c_void) {
    // SAFETY: `instance` came from `create_shim::<T>`; the host destroys it once.
    unsafe { plugin_abi::destroy_instance::<Instance<T>>(instance) }
}

/// Exports a [`PlannerPlugin`] type from a `cdylib` crate as a planner plugin:
///
/// ```ignore
/// planner_api::export_planner!(MyPlanner);
/// ```
///
/// It defines the two unmangled symbols of the ABI (`grasp_planner_abi_version`,
/// `grasp_planner_plugin_v1`) as `pub extern "C" fn`s of the invoking crate. Being
/// unmangled, they collide when two plugin crates are linked into one executable as
/// Rust libraries; a crate that is also used in process should invoke the macro behind a
/// cargo feature (the planners of this workspace use a default `plugin` feature).
#[macro_export]
macro_rules! export_planner {
    ($planner:ty) => {
        $crate::abi::plugin_abi::export_plugin! {
            probe: grasp_planner_abi_version,
            entry: grasp_planner_plugin_v1,
            version: $crate::abi::PLANNER_ABI_VERSION,
            table: $crate::abi::PlannerVTable,
            name: <$planner as $crate::PlannerPlugin>::NAME,
            functions: {
                create: $crate::abi::create_shim::<$planner>,
                plan: $crate::abi::plan_shim::<$planner>,
                destroy: $crate::abi::destroy_shim::<$planner>,
            },
        }
    };
}
