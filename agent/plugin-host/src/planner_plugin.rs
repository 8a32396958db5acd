//! Grasp planner plugins: a `cdylib` built with `planner_api::export_planner!`.

use std::ffi::c_void;
use std::sync::Arc;

use planner_api::abi::PlannerVTable;
use planner_api::{PlanRequest, PlanResponse, Planner, PlannerError};
use plugin_abi::{RawBytes, STATUS_OK};

use crate::error::{HostError, Result};
use crate::{ErrorStorage, PluginLibrary};

/// An opened planner plugin library.
pub type PlannerLibrary = PluginLibrary<PlannerVTable>;

impl PlannerLibrary {
    /// Creates a planner instance with a JSON configuration object.
    pub fn create(
        &self,
        config: &serde_json::Map<String, serde_json::Value>,
    ) -> Result<PluginPlanner> {
        let json = serde_json::to_vec(config).expect("a JSON object always serialises");
        let mut error = ErrorStorage::new();
        let instance = error
            .create_instance(self.table().create, &json)
            .map_err(|reason| HostError::Planner {
                planner: self.name.clone(),
                reason,
            })?;
        let (library, vtable) = self.instance_parts();
        Ok(PluginPlanner {
            name: self.name.clone(),
            library,
            vtable,
            instance,
            error,
        })
    }
}

/// A planner instance living in a plugin library.
pub struct PluginPlanner {
    pub name: String,
    library: Arc<libloading::Library>,
    vtable: *const PlannerVTable,
    instance: *mut c_void,
    error: ErrorStorage,
}

// One instance is only ever used from one thread at a time (`&mut self`), as the ABI requires.
unsafe impl Send for PluginPlanner {}

impl Planner for PluginPlanner {
    fn plan(&mut self, request: &PlanRequest) -> std::result::Result<PlanResponse, PlannerError> {
        let json = serde_json::to_vec(request).map_err(|e| PlannerError::Other(e.to_string()))?;
        let mut response = RawBytes {
            ptr: std::ptr::null(),
            len: 0,
        };
        // SAFETY: live instance; the request buffer and the response slot are valid for the call.
        let status = unsafe {
            ((*self.vtable).plan)(
                self.instance,
                RawBytes {
                    ptr: json.as_ptr(),
                    len: json.len(),
                },
                &mut response,
                self.error.buffer(),
            )
        };
        if status != STATUS_OK {
            return Err(PlannerError::Other(self.error.message(status)));
        }
        // SAFETY: the response bytes are valid until the next call on this instance.
        let bytes = unsafe { plugin_abi::bytes(response) };
        serde_json::from_slice(bytes)
            .map_err(|e| PlannerError::Other(format!("the planner's response is not valid: {e}")))
    }
}

impl Drop for PluginPlanner {
    fn drop(&mut self) {
        // SAFETY: the instance was created by this library, which `self.library` keeps loaded.
        unsafe { ((*self.vtable).destroy)(self.instance) };
        let _ = &self.library;
    }
}
