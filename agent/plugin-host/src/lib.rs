//! Loading plugins (hands and grasp planners) from shared libraries.
//!
//! A plugin is a `cdylib` built with `hand_api::export_hand!` or `planner_api::export_planner!`.
//! The host looks for `lib*.so` (`.dylib`, `.dll`) files on a search path, opens each, asks the
//! shape-stable version probe of each plugin kind (`grasp_hand_abi_version`,
//! `grasp_planner_abi_version`) which ABI the library was built for, and only then reads the
//! versioned function table. A library that is no plugin, or one built for another ABI version,
//! is reported with what is wrong and skipped; nothing else from it is called.
//!
//! Libraries are never unloaded while anything created from them lives: every plugin instance
//! holds an `Arc` of its library.
//!
//! [`HandRequest`] and [`PlannerChoice`] choose a hand or a planner by name (or a hand by its
//! URDF alone) and create it.

pub mod error;
mod hand_plugin;
mod hand_request;
mod planner_choice;
mod planner_plugin;

use std::ffi::c_void;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use error::{HostError, Result};
pub use hand_plugin::{HandLibrary, PluginHand};
pub use hand_request::{HandRequest, generic_urdf_hand};
pub use planner_choice::PlannerChoice;
pub use planner_plugin::{PlannerLibrary, PluginPlanner};
use plugin_abi::{ErrorBuffer, RawBytes, STATUS_OK, STATUS_PANIC};

/// Environment variable with extra plugin directories (`:`-separated).
pub const PLUGIN_PATH_ENV: &str = "GRASP_PLUGIN_PATH";
/// The older name of [`PLUGIN_PATH_ENV`], still read.
pub const HAND_PATH_ENV: &str = "GRASP_HAND_PATH";

fn plugin_error(path: &Path, reason: impl Into<String>) -> HostError {
    HostError::Plugin {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// The static name bytes of a plugin's vtable as a string.
///
/// # Safety
/// `raw` must point at `len` bytes that live as long as the library.
unsafe fn plugin_name(path: &Path, raw: RawBytes) -> Result<String> {
    // SAFETY: guaranteed by the caller.
    let bytes = unsafe { plugin_abi::bytes(raw) };
    std::str::from_utf8(bytes)
        .map(str::to_string)
        .map_err(|_| plugin_error(path, "the plugin's name is not UTF-8"))
}

/// The fields every plugin function table starts with, in this order (`HandVTable` and
/// `PlannerVTable` are `#[repr(C)]`): read through this prefix, the check never reads past
/// what a table of another layout is sure to hold.
#[repr(C)]
struct TableHead {
    abi_version: u32,
    struct_size: u32,
    name: RawBytes,
}

/// An opened plugin library and its checked function table `V` ([`HandLibrary`],
/// [`PlannerLibrary`]).
pub struct PluginLibrary<V> {
    pub path: PathBuf,
    pub name: String,
    library: Arc<libloading::Library>,
    vtable: *const V,
}

// The vtable points at static data inside the library, which `library` keeps loaded.
unsafe impl<V> Send for PluginLibrary<V> {}
unsafe impl<V> Sync for PluginLibrary<V> {}

impl<V> PluginLibrary<V> {
    /// The plugin of `kind` in an opened library (its entry found by [`open_library`]).
    fn from_entry(
        path: &Path,
        library: &Arc<libloading::Library>,
        entry: *const c_void,
        kind: &PluginKind,
    ) -> Result<Self> {
        let (vtable, name) = checked_table::<V>(path, entry, kind)?;
        Ok(PluginLibrary {
            path: path.to_path_buf(),
            name,
            library: Arc::clone(library),
            vtable,
        })
    }

    fn table(&self) -> &V {
        // SAFETY: checked in `from_entry`; the library stays loaded while `self` lives.
        unsafe { &*self.vtable }
    }

    /// What an instance created from this library holds: the library, kept loaded while the
    /// instance lives, and the table.
    fn instance_parts(&self) -> (Arc<libloading::Library>, *const V) {
        (Arc::clone(&self.library), self.vtable)
    }
}

/// The function table `entry` returned, checked to be a `T` (the table of `kind` this agent
/// speaks): its ABI version and size. Returns it with the plugin's name.
fn checked_table<T>(
    path: &Path,
    entry: *const c_void,
    kind: &PluginKind,
) -> Result<(*const T, String)> {
    // SAFETY: a non-null pointer from the entry points at a static table that starts with
    // the head (the version probe said the library speaks `kind`'s ABI).
    let head = unsafe { entry.cast::<TableHead>().as_ref() }
        .ok_or_else(|| plugin_error(path, "the entry returned no function table"))?;
    let expected_size = std::mem::size_of::<T>();
    if head.abi_version != kind.version || head.struct_size as usize != expected_size {
        return Err(plugin_error(
            path,
            format!(
                "{} function table of ABI version {} and size {} (expected {} and {expected_size})",
                kind.what, head.abi_version, head.struct_size, kind.version
            ),
        ));
    }
    // SAFETY: the name is static bytes of the library.
    let name = unsafe { plugin_name(path, head.name)? };
    Ok((entry.cast::<T>(), name))
}

/// One kind of plugin: its version probe, entry symbol and the ABI version this agent speaks.
struct PluginKind {
    what: &'static str,
    version_symbol: &'static str,
    entry_symbol: &'static str,
    version: u32,
    api_crate: &'static str,
}

const HAND: PluginKind = PluginKind {
    what: "hand",
    version_symbol: hand_api::abi::ABI_VERSION_SYMBOL,
    entry_symbol: hand_api::abi::ENTRY_SYMBOL,
    version: hand_api::abi::HAND_ABI_VERSION,
    api_crate: "hand-api",
};

const PLANNER: PluginKind = PluginKind {
    what: "planner",
    version_symbol: planner_api::abi::ABI_VERSION_SYMBOL,
    entry_symbol: planner_api::abi::ENTRY_SYMBOL,
    version: planner_api::abi::PLANNER_ABI_VERSION,
    api_crate: "planner-api",
};

/// The entry of one plugin kind in an opened library: `Ok(None)` when the library is not a
/// plugin of that kind.
fn entry(
    path: &Path,
    library: &libloading::Library,
    kind: &PluginKind,
) -> Result<Option<*const c_void>> {
    // SAFETY: the probe's type is fixed forever by the ABI (`extern "C" fn() -> u32`).
    let version = unsafe {
        match library.get::<unsafe extern "C" fn() -> u32>(kind.version_symbol.as_bytes()) {
            Ok(probe) => probe(),
            Err(_) => return Ok(None),
        }
    };
    if version != kind.version {
        return Err(plugin_error(
            path,
            format!(
                "built for {} ABI version {version}, but this agent speaks version {}; rebuild the plugin against this {}",
                kind.what, kind.version, kind.api_crate
            ),
        ));
    }
    // SAFETY: the ABI version matches, so the entry symbol has this type.
    unsafe {
        let entry = library
            .get::<unsafe extern "C" fn() -> *const c_void>(kind.entry_symbol.as_bytes())
            .map_err(|_| {
                plugin_error(
                    path,
                    format!(
                        "{} plugin without its `{}` entry symbol",
                        kind.what, kind.entry_symbol
                    ),
                )
            })?;
        Ok(Some(entry()))
    }
}

/// The plugins one library holds.
pub struct OpenedLibrary {
    pub hand: Option<HandLibrary>,
    pub planner: Option<PlannerLibrary>,
}

/// Opens a library and reads the plugins it exports.
pub fn open_library(path: &Path) -> Result<OpenedLibrary> {
    // SAFETY: opening a library runs its initialisers; the search path holds the user's
    // plugin directories, which they chose to trust.
    let library = Arc::new(
        unsafe { libloading::Library::new(path) }
            .map_err(|e| plugin_error(path, format!("cannot load the library: {e}")))?,
    );
    let hand = match entry(path, &library, &HAND)? {
        Some(e) => Some(HandLibrary::from_entry(path, &library, e, &HAND)?),
        None => None,
    };
    let planner = match entry(path, &library, &PLANNER)? {
        Some(e) => Some(PlannerLibrary::from_entry(path, &library, e, &PLANNER)?),
        None => None,
    };
    if hand.is_none() && planner.is_none() {
        return Err(plugin_error(
            path,
            format!(
                "{NOT_A_PLUGIN} (no `{}` or `{}` symbol: build it with hand_api::export_hand! or planner_api::export_planner!); skipped",
                HAND.version_symbol, PLANNER.version_symbol
            ),
        ));
    }
    Ok(OpenedLibrary { hand, planner })
}

/// The default plugin directories: `GRASP_PLUGIN_PATH` (and `GRASP_HAND_PATH`), then, next to
/// the running executable, `deps/` (where cargo puts plugins built as dependencies, e.g. for
/// tests), `../lib/grasp-agent/` (an installed layout) and the executable's own directory (a
/// workspace build). The first library of a given plugin name wins.
pub fn default_search_path() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    for var in [PLUGIN_PATH_ENV, HAND_PATH_ENV] {
        if let Ok(extra) = std::env::var(var) {
            dirs.extend(std::env::split_paths(&extra).filter(|p| !p.as_os_str().is_empty()));
        }
    }
    if let Some(exe_dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        dirs.push(exe_dir.join("deps"));
        dirs.push(exe_dir.join("../lib/grasp-agent"));
        dirs.push(exe_dir);
    }
    dirs
}

/// A shared library that may be a plugin. Cargo's hashed artifacts (`libname-HASH.so`, such as
/// proc-macro libraries) never are, so they are not opened.
fn is_candidate_library(path: &Path) -> bool {
    let stem = path.file_stem().and_then(|n| n.to_str()).unwrap_or("");
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let shared = (stem.starts_with("lib") && matches!(ext, "so" | "dylib")) || ext == "dll";
    shared && !stem.contains('-')
}

/// What a search of the plugin path found.
#[derive(Default)]
pub struct Discovery {
    pub hands: Vec<HandLibrary>,
    pub planners: Vec<PlannerLibrary>,
    /// Libraries that looked like plugins but could not be used, with the reason.
    pub rejected: Vec<HostError>,
    /// Libraries in a searched directory that export no plugin symbol at all (a plugin's own
    /// dependency, or a library built without `export_hand!`), with the reason.
    pub not_plugins: Vec<HostError>,
}

/// Opens every shared library in `dirs` (in order; the first library of a given plugin name
/// wins) and keeps the plugins. Files given directly (not directories) are opened too, and a
/// file that is no plugin is reported.
pub fn discover(dirs: &[PathBuf]) -> Discovery {
    let mut found = Discovery::default();
    for dir in dirs {
        let mut files: Vec<PathBuf> = if dir.is_file() {
            vec![dir.clone()]
        } else {
            match std::fs::read_dir(dir) {
                Ok(entries) => entries
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| is_candidate_library(p))
                    .collect(),
                Err(_) => continue,
            }
        };
        files.sort();
        for file in files {
            match open_library(&file) {
                Ok(opened) => {
                    if let Some(h) = opened
                        .hand
                        .filter(|h| !found.hands.iter().any(|k| k.name == h.name))
                    {
                        found.hands.push(h);
                    }
                    if let Some(p) = opened
                        .planner
                        .filter(|p| !found.planners.iter().any(|k| k.name == p.name))
                    {
                        found.planners.push(p);
                    }
                }
                // Libraries without a version probe are not plugins (often dependencies living in
                // the same directory): kept apart from the misfits, which are errors when asked
                // for. A file named directly is a misfit.
                Err(e @ HostError::Plugin { .. }) if is_not_a_plugin(&e) && dir.is_dir() => {
                    found.not_plugins.push(e)
                }
                Err(e) => found.rejected.push(e),
            }
        }
    }
    found
}

fn is_not_a_plugin(error: &HostError) -> bool {
    matches!(error, HostError::Plugin { reason, .. } if reason.starts_with(NOT_A_PLUGIN))
}

/// How [`open_library`]'s message for a library without plugin symbols starts.
const NOT_A_PLUGIN: &str = "not a plugin";

/// A host-owned buffer for plugin error messages.
pub(crate) struct ErrorStorage {
    bytes: Vec<u8>,
    raw: ErrorBuffer,
}

impl ErrorStorage {
    pub(crate) fn new() -> Self {
        ErrorStorage {
            bytes: vec![0; 4096],
            raw: ErrorBuffer {
                ptr: std::ptr::null_mut(),
                capacity: 0,
                len: 0,
            },
        }
    }

    pub(crate) fn buffer(&mut self) -> *mut ErrorBuffer {
        self.raw = ErrorBuffer {
            ptr: self.bytes.as_mut_ptr(),
            capacity: self.bytes.len(),
            len: 0,
        };
        &mut self.raw
    }

    /// Calls a plugin's `create` with the configuration `config`: the new instance, or the
    /// plugin's error message.
    pub(crate) fn create_instance(
        &mut self,
        create: plugin_abi::CreateFn,
        config: &[u8],
    ) -> std::result::Result<*mut c_void, String> {
        let mut instance = std::ptr::null_mut();
        // SAFETY: valid buffers for the call; the table holding `create` is checked.
        let status = unsafe { create(RawBytes::of(config), &mut instance, self.buffer()) };
        if status != STATUS_OK || instance.is_null() {
            return Err(self.message(status));
        }
        Ok(instance)
    }

    pub(crate) fn message(&self, status: u32) -> String {
        let len = self.raw.len.min(self.bytes.len());
        let text = String::from_utf8_lossy(&self.bytes[..len]).into_owned();
        match (text.is_empty(), status) {
            (false, _) => text,
            (true, STATUS_PANIC) => "the plugin panicked".into(),
            (true, _) => format!("the plugin failed (status {status})"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn head(abi_version: u32, struct_size: usize, name: &'static [u8]) -> TableHead {
        TableHead {
            abi_version,
            struct_size: struct_size as u32,
            name: RawBytes {
                ptr: name.as_ptr(),
                len: name.len(),
            },
        }
    }

    fn check(head: &TableHead) -> Result<String> {
        let entry = (head as *const TableHead).cast::<c_void>();
        checked_table::<hand_api::abi::HandVTable>(Path::new("libodd.so"), entry, &HAND)
            .map(|(_, name)| name)
    }

    #[test]
    fn a_function_table_of_another_version_or_size_is_refused_with_what_it_is() {
        let size = std::mem::size_of::<hand_api::abi::HandVTable>();
        assert_eq!(check(&head(HAND.version, size, b"odd")).unwrap(), "odd");

        let shorter = check(&head(HAND.version, size - 8, b"odd")).unwrap_err();
        let message = shorter.to_string();
        assert!(message.contains("libodd.so"), "{message}");
        assert!(
            message.contains(&format!("size {}", size - 8)) && message.contains(&size.to_string()),
            "{message}"
        );

        let newer = check(&head(HAND.version + 1, size, b"odd")).unwrap_err();
        assert!(
            newer.to_string().contains(&format!(
                "hand function table of ABI version {}",
                HAND.version + 1
            )),
            "{newer}"
        );

        let null = checked_table::<hand_api::abi::HandVTable>(
            Path::new("libodd.so"),
            std::ptr::null(),
            &HAND,
        )
        .unwrap_err();
        assert!(null.to_string().contains("no function table"), "{null}");

        let not_utf8 = check(&head(HAND.version, size, b"\xff\xfe")).unwrap_err();
        assert!(not_utf8.to_string().contains("not UTF-8"), "{not_utf8}");
    }
}
