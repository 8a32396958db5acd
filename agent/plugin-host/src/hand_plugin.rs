//! Hand plugins: a `cdylib` built with `hand_api::export_hand!`.

use std::ffi::c_void;
use std::sync::Arc;

use hand_api::abi::{
    HandVTable, RawBytes, RawSlice, RawSliceMut, RawSubstepInput, RawSubstepOutput, STATUS_OK,
};
use hand_api::{HandConfig, HandDescription, HandEmulator, HandError, SubstepIn, SubstepOut};

use crate::error::{HostError, Result};
use crate::{ErrorStorage, PluginLibrary};

/// An opened hand plugin library.
pub type HandLibrary = PluginLibrary<HandVTable>;

impl HandLibrary {
    /// Creates a hand instance.
    pub fn create(&self, config: &HandConfig) -> Result<PluginHand> {
        let json = serde_json::to_vec(config).expect("a config always serialises");
        let mut error = ErrorStorage::new();
        let hand_error = |reason: String| HostError::Hand {
            hand: self.name.clone(),
            source: HandError::Other(reason),
        };
        let instance = error
            .create_instance(self.table().create, &json)
            .map_err(hand_error)?;
        let mut described = RawBytes {
            ptr: std::ptr::null(),
            len: 0,
        };
        // SAFETY: a live instance; output pointer owned here.
        let status = unsafe { (self.table().describe)(instance, &mut described, error.buffer()) };
        let description = if status == STATUS_OK && !described.ptr.is_null() {
            // SAFETY: the bytes live until `destroy`.
            let bytes = unsafe { std::slice::from_raw_parts(described.ptr, described.len) };
            serde_json::from_slice::<HandDescription>(bytes)
                .map_err(|e| format!("the plugin's hand description is not valid: {e}"))
        } else {
            Err(error.message(status))
        };
        let description = match description.and_then(|d| d.validate().map(|()| d)) {
            Ok(d) => d,
            Err(reason) => {
                // SAFETY: destroy the instance we created.
                unsafe { (self.table().destroy)(instance) };
                return Err(hand_error(reason));
            }
        };
        let (library, vtable) = self.instance_parts();
        Ok(PluginHand {
            library,
            vtable,
            instance,
            description,
            error,
        })
    }
}

/// A hand instance living in a plugin library.
pub struct PluginHand {
    library: Arc<libloading::Library>,
    vtable: *const HandVTable,
    instance: *mut c_void,
    description: HandDescription,
    error: ErrorStorage,
}

// One instance is only ever used from one thread at a time (`&mut self`), as the ABI requires.
unsafe impl Send for PluginHand {}

fn raw(slice: &[f64]) -> RawSlice {
    RawSlice {
        ptr: slice.as_ptr(),
        len: slice.len(),
    }
}

fn raw_mut(slice: &mut [f64]) -> RawSliceMut {
    RawSliceMut {
        ptr: slice.as_mut_ptr(),
        len: slice.len(),
    }
}

impl HandEmulator for PluginHand {
    fn description(&self) -> &HandDescription {
        &self.description
    }

    fn substep(
        &mut self,
        input: &SubstepIn<'_>,
        output: &mut SubstepOut<'_>,
    ) -> std::result::Result<(), HandError> {
        let raw_input = RawSubstepInput {
            time: input.time,
            dt: input.dt,
            command: raw(input.command),
            q: raw(input.q),
            qd: raw(input.qd),
            contact_torque: raw(input.contact_torque),
        };
        let mut raw_output = RawSubstepOutput {
            torque: raw_mut(output.torque),
            stiffness: raw_mut(output.stiffness),
            target: raw_mut(output.target),
            damping: raw_mut(output.damping),
            actuator_position: raw_mut(output.actuator_position),
            tendon_force: raw_mut(output.tendon_force),
            synergy: raw_mut(output.synergy),
            equilibrium: raw_mut(output.equilibrium),
        };
        // SAFETY: live instance, host buffers valid and distinct for the call.
        let status = unsafe {
            ((*self.vtable).substep)(
                self.instance,
                &raw_input,
                &mut raw_output,
                self.error.buffer(),
            )
        };
        if status == STATUS_OK {
            Ok(())
        } else {
            Err(HandError::Other(self.error.message(status)))
        }
    }
}

impl Drop for PluginHand {
    fn drop(&mut self) {
        // SAFETY: the instance was created by this library, which `self.library` keeps loaded.
        unsafe { ((*self.vtable).destroy)(self.instance) };
        let _ = &self.library;
    }
}
