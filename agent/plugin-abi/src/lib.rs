//! The plain-data C ABI plumbing that the hand plugin ABI (`hand_api::abi`) and the planner
//! plugin ABI (`planner_api::abi`) share, on both sides of the boundary:
//!
//! - the `#[repr(C)]` views of byte and `f64` buffers ([`RawBytes`], [`RawSlice`],
//!   [`RawSliceMut`]) and of the host-owned error buffer ([`ErrorBuffer`]);
//! - the status codes every ABI function returns ([`STATUS_OK`], [`STATUS_ERROR`],
//!   [`STATUS_PANIC`]);
//! - on the plugin side, the guard that turns an error or a panic into a status and a message
//!   ([`guarded`]), and the life of a plugin instance behind an opaque pointer
//!   ([`create_instance`], [`with_instance`], [`destroy_instance`]): an instance that panicked
//!   is poisoned, and every later call on it fails with [`STATUS_PANIC`].
//!
//! Nothing here allocates across the boundary: the host owns every buffer it passes, for the
//! duration of the call.

use std::ffi::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The call succeeded.
pub const STATUS_OK: u32 = 0;
/// The call failed; the error buffer holds the reason.
pub const STATUS_ERROR: u32 = 1;
/// The plugin panicked; the error buffer holds the panic message. The instance is poisoned.
pub const STATUS_PANIC: u32 = 2;

/// `len` bytes at `ptr` (UTF-8 where the ABI says text).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RawBytes {
    pub ptr: *const u8,
    pub len: usize,
}

impl RawBytes {
    /// A view of `bytes`, valid while they are neither moved nor freed.
    pub fn of(bytes: &[u8]) -> Self {
        RawBytes {
            ptr: bytes.as_ptr(),
            len: bytes.len(),
        }
    }
}

/// A plugin's `create` entry: makes an instance from the configuration bytes `config` and
/// writes it to `*instance`, or fails with a status and a message in `error`.
pub type CreateFn = unsafe extern "C" fn(
    config: RawBytes,
    instance: *mut *mut c_void,
    error: *mut ErrorBuffer,
) -> u32;

/// A plugin's `destroy` entry: frees an instance (null is ignored).
pub type DestroyFn = unsafe extern "C" fn(instance: *mut c_void);

/// `len` readable `f64` at `ptr`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RawSlice {
    pub ptr: *const f64,
    pub len: usize,
}

/// `len` writable `f64` at `ptr`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RawSliceMut {
    pub ptr: *mut f64,
    pub len: usize,
}

/// A host-owned buffer the plugin writes an error message into (truncated to `capacity`).
#[repr(C)]
#[derive(Debug)]
pub struct ErrorBuffer {
    pub ptr: *mut u8,
    pub capacity: usize,
    pub len: usize,
}

/// Writes `message` into the host's error buffer, truncated to its capacity at a character
/// boundary. `error` is the host's `error` argument of an ABI call: null or a valid buffer by
/// the ABI contract.
#[allow(clippy::not_unsafe_ptr_arg_deref)]
pub fn write_error(error: *mut ErrorBuffer, message: &str) {
    // SAFETY: the host passes either null or a valid buffer it owns for the duration of the call.
    let Some(buffer) = (unsafe { error.as_mut() }) else {
        return;
    };
    let mut len = message.len().min(buffer.capacity);
    while !message.is_char_boundary(len) {
        len -= 1;
    }
    if len > 0 && !buffer.ptr.is_null() {
        // SAFETY: `len <= capacity` bytes of a host buffer of that capacity.
        unsafe { std::ptr::copy_nonoverlapping(message.as_ptr(), buffer.ptr, len) };
    }
    buffer.len = len;
}

thread_local! {
    /// Where the last panic in this plugin happened, recorded by [`quiet_panic_hook`].
    static PANIC_LOCATION: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// The plugin's panics come back to the host as errors, so the default hook's report (and
/// backtrace note) on stderr would only repeat them; this hook records the location instead.
fn quiet_panic_hook() {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            let location = info
                .location()
                .map(|l| format!("{}:{}", l.file(), l.line()));
            PANIC_LOCATION.with(|p| *p.borrow_mut() = location);
        }));
    });
}

fn panic_message(plugin: &str, payload: &(dyn std::any::Any + Send)) -> String {
    let location = PANIC_LOCATION
        .with(|p| p.borrow_mut().take())
        .map(|l| format!(" ({l})"))
        .unwrap_or_default();
    if let Some(s) = payload.downcast_ref::<&str>() {
        format!("the {plugin} plugin panicked{location}: {s}")
    } else if let Some(s) = payload.downcast_ref::<String>() {
        format!("the {plugin} plugin panicked{location}: {s}")
    } else {
        format!("the {plugin} plugin panicked{location}")
    }
}

/// Runs `body`, turning an error into [`STATUS_ERROR`] and a panic into [`STATUS_PANIC`], with
/// the message in `error`. `plugin` names the kind of plugin in panic messages (`hand`,
/// `planner`).
pub fn guarded(
    error: *mut ErrorBuffer,
    plugin: &str,
    body: impl FnOnce() -> Result<(), String>,
) -> u32 {
    quiet_panic_hook();
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => STATUS_OK,
        Ok(Err(message)) => {
            write_error(error, &message);
            STATUS_ERROR
        }
        Err(payload) => {
            write_error(error, &panic_message(plugin, payload.as_ref()));
            STATUS_PANIC
        }
    }
}

/// What stands behind a plugin instance's opaque pointer.
struct Instance<T> {
    state: T,
    /// Set after a panic: the state may be half-updated, so it is not used again.
    poisoned: bool,
}

/// Creates an instance with `make` (guarded as by [`guarded`]) and writes its opaque pointer to
/// `*instance`; free it with [`destroy_instance`] of the same `T`.
///
/// # Safety
/// `instance` must be null or a valid out-pointer, `error` null or a valid buffer, both owned by
/// the host for the call.
pub unsafe fn create_instance<T>(
    instance: *mut *mut c_void,
    error: *mut ErrorBuffer,
    plugin: &str,
    make: impl FnOnce() -> Result<T, String>,
) -> u32 {
    guarded(error, plugin, || {
        if instance.is_null() {
            return Err("null instance pointer".into());
        }
        let boxed = Box::new(Instance {
            state: make()?,
            poisoned: false,
        });
        // SAFETY: checked non-null; the host owns this out-pointer.
        unsafe { *instance = Box::into_raw(boxed).cast() };
        Ok(())
    })
}

/// Runs `body` on the state of an instance made by [`create_instance`], guarded as by
/// [`guarded`]. A poisoned instance is refused with [`STATUS_PANIC`]; a panic in `body`
/// poisons it.
///
/// # Safety
/// `instance` must be null or a live instance of the same `T`, used by no other call at the
/// same time; `error` null or a valid host buffer.
pub unsafe fn with_instance<T>(
    instance: *mut c_void,
    error: *mut ErrorBuffer,
    plugin: &str,
    body: impl FnOnce(&mut T) -> Result<(), String>,
) -> u32 {
    // SAFETY: guaranteed by the caller.
    let Some(instance) = (unsafe { instance.cast::<Instance<T>>().as_mut() }) else {
        write_error(error, "null instance");
        return STATUS_ERROR;
    };
    if instance.poisoned {
        write_error(
            error,
            &format!("the {plugin} plugin panicked earlier; this instance cannot be used"),
        );
        return STATUS_PANIC;
    }
    let status = guarded(error, plugin, || body(&mut instance.state));
    if status == STATUS_PANIC {
        instance.poisoned = true;
    }
    status
}

/// Frees an instance made by [`create_instance`] (null is ignored). A panicking destructor does
/// not unwind into the host.
///
/// # Safety
/// `instance` must be null or a live instance of the same `T`, not used again.
pub unsafe fn destroy_instance<T>(instance: *mut c_void) {
    if instance.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `instance` came from `Box::into_raw` in `create_instance::<T>`, destroyed once.
        drop(unsafe { Box::from_raw(instance.cast::<Instance<T>>()) });
    }));
}

/// The bytes `raw` describes.
///
/// # Safety
/// `raw` must describe `len` readable bytes that outlive `'a` (or be empty).
pub unsafe fn bytes<'a>(raw: RawBytes) -> &'a [u8] {
    if raw.len == 0 || raw.ptr.is_null() {
        &[]
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts(raw.ptr, raw.len) }
    }
}

/// The JSON configuration `config` of a plugin's `create`, or `C::default()` when it is empty;
/// a parse error reads "invalid WHAT: ...".
///
/// # Safety
/// As for [`bytes`].
pub unsafe fn json_config<C: serde::de::DeserializeOwned + Default>(
    config: RawBytes,
    what: &str,
) -> Result<C, String> {
    // SAFETY: guaranteed by the caller.
    let config = unsafe { bytes(config) };
    if config.is_empty() {
        Ok(C::default())
    } else {
        serde_json::from_slice(config).map_err(|e| format!("invalid {what}: {e}"))
    }
}

/// The `f64` `raw` describes.
///
/// # Safety
/// `raw` must describe `len` readable `f64` that outlive `'a` (or be empty).
pub unsafe fn slice<'a>(raw: RawSlice) -> &'a [f64] {
    if raw.len == 0 || raw.ptr.is_null() {
        &[]
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts(raw.ptr, raw.len) }
    }
}

/// The `f64` `raw` describes, writable.
///
/// # Safety
/// `raw` must describe `len` writable `f64` that outlive `'a`, not aliased by any other
/// argument (or be empty).
pub unsafe fn slice_mut<'a>(raw: RawSliceMut) -> &'a mut [f64] {
    if raw.len == 0 || raw.ptr.is_null() {
        &mut []
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts_mut(raw.ptr, raw.len) }
    }
}

/// Defines the two symbols a plugin library exports for one plugin ABI: the version probe
/// `probe() -> u32`, whose shape never changes, and the entry `entry() -> *const table`, a
/// static function table. Every table starts with the same head, which the host reads before
/// anything else: its `abi_version`, its `struct_size` and the plugin's `name` (static UTF-8
/// bytes); the `functions` follow. The plugin APIs' export macros (`hand_api::export_hand!`,
/// `planner_api::export_planner!`) are written with it.
#[macro_export]
macro_rules! export_plugin {
    (
        probe: $probe:ident,
        entry: $entry:ident,
        version: $version:expr,
        table: $table:ty,
        name: $name:expr,
        functions: { $($function:ident: $shim:expr),+ $(,)? } $(,)?
    ) => {
        /// The plugin ABI version this library was built for (the shape-stable probe).
        #[unsafe(no_mangle)]
        pub extern "C" fn $probe() -> u32 {
            $version
        }

        /// The plugin's function table.
        #[unsafe(no_mangle)]
        pub extern "C" fn $entry() -> *const $table {
            type Table = $table;
            static TABLE: Table = Table {
                abi_version: $version,
                struct_size: ::std::mem::size_of::<Table>() as u32,
                name: $crate::RawBytes {
                    ptr: $name.as_ptr(),
                    len: $name.len(),
                },
                $($function: $shim),+
            };
            &TABLE
        }
    };
}

#[cfg(test)]
mod tests;
