//! Options shared by several subcommands: the hand, the plugin search path, the physics.

use std::path::{Path, PathBuf};

use clap::Args;
use competition::objects::MAX_TRIANGLES_RANGE;
use competition::trial::Approach;
use competition::{CompetitionError, Result};
use grasp_sim::{RollingJoints, SimConfig};
use plugin_host::HandRequest;
use serde::{Deserialize, Serialize};

use crate::run_record::as_text;

// The option groups are also the settings of a log's `run` record (`crate::run_record`):
// serialisable, every field read back or refused.
#[derive(Args, Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PluginArgs {
    /// Extra directory (or file) to search for plugins, hands and planners alike, before the
    /// default ones; repeatable.
    #[arg(long, alias = "hand-path", value_name = "DIR")]
    pub plugin_path: Vec<PathBuf>,
}

#[derive(Args, Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandArgs {
    /// Hand plugin name (see `agent hands`).
    #[arg(long)]
    pub hand: Option<String>,
    /// A hand URDF: given to the plugin, or run through the generic adaptive-synergy emulator
    /// when no --hand is given.
    #[arg(long, value_name = "PATH")]
    pub hand_urdf: Option<PathBuf>,
    /// Adaptive-synergy sidecar file for a URDF without transmission blocks (default:
    /// `<urdf stem>.synergy.toml` next to the URDF).
    #[arg(long, value_name = "PATH")]
    pub hand_sidecar: Option<PathBuf>,
    /// Directory that `package://NAME/...` mesh paths resolve against; repeatable.
    #[arg(long, value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
    /// Hand parameter overrides as a JSON object, e.g. '{"sigma_scaling":[7.0]}'.
    #[arg(long, value_name = "JSON")]
    pub hand_params: Option<String>,
    #[command(flatten)]
    pub plugins: PluginArgs,
}

impl HandArgs {
    /// The paths among these options, each with its flag.
    pub fn paths(&self) -> Vec<(&'static str, PathBuf)> {
        let mut paths = Vec::new();
        paths.extend(self.hand_urdf.iter().map(|p| ("--hand-urdf", p.clone())));
        paths.extend(
            self.hand_sidecar
                .iter()
                .map(|p| ("--hand-sidecar", p.clone())),
        );
        paths.extend(
            self.package_path
                .iter()
                .map(|p| ("--package-path", p.clone())),
        );
        paths.extend((self.plugins.plugin_path.iter()).map(|p| ("--plugin-path", p.clone())));
        paths
    }

    pub fn request(&self) -> Result<HandRequest> {
        let parameters = match &self.hand_params {
            Some(text) => match serde_json::from_str::<serde_json::Value>(text) {
                Ok(serde_json::Value::Object(map)) => map,
                Ok(_) => {
                    return Err(CompetitionError::invalid(
                        "--hand-params",
                        "must be a JSON object",
                    ));
                }
                Err(e) => return Err(CompetitionError::invalid("--hand-params", e.to_string())),
            },
            None => serde_json::Map::new(),
        };
        Ok(HandRequest {
            name: self.hand.clone(),
            urdf: self.hand_urdf.clone(),
            sidecar: self.hand_sidecar.clone(),
            package_paths: self.package_path.clone(),
            plugin_dirs: self.plugins.plugin_path.clone(),
            parameters,
        })
    }
}

// Numbers may be negative after a space (`--substep -1`): clap takes them for values, and the
// range checks that follow name the valid range.
#[derive(Args, Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimArgs {
    /// Physics substep, s (1e-5 to 0.01).
    #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
    #[serde(with = "as_text")]
    pub substep: f64,
    /// Control step, s: a whole number of substeps, at most 0.1 s.
    #[arg(
        long = "control-step",
        default_value_t = 0.01,
        allow_negative_numbers = true
    )]
    #[serde(with = "as_text")]
    pub control_step: f64,
    /// rapier solver iterations per substep (1 to 100).
    #[arg(long, default_value_t = 1)]
    pub solver_iterations: usize,
    /// Natural frequency of rapier's soft contacts, Hz.
    #[arg(
        long = "contact-frequency",
        default_value_t = 250.0,
        allow_negative_numbers = true
    )]
    #[serde(with = "as_text")]
    pub contact_frequency: f64,
    /// rapier's length unit, m (scales its contact tolerances).
    #[arg(
        long = "length-unit",
        default_value_t = 0.1,
        allow_negative_numbers = true
    )]
    #[serde(with = "as_text")]
    pub length_unit: f64,
    /// Rolling-contact joints: `merged` (one joint at the midpoint of the two axes, exact link
    /// orientations and synergy maths, about twice as fast) or `exact` (two axes and an exact
    /// coupling).
    #[arg(long, default_value = "merged")]
    pub rolling_joints: RollingJoints,
}

impl SimArgs {
    /// The physics settings, checked.
    pub fn config(&self) -> Result<SimConfig> {
        let config = SimConfig {
            substep: self.substep,
            control_step: self.control_step,
            solver_iterations: self.solver_iterations,
            length_unit: self.length_unit,
            contact_frequency: self.contact_frequency,
            ..SimConfig::default()
        };
        config
            .validate()
            .map_err(|e| CompetitionError::invalid("simulation settings", e.to_string()))?;
        Ok(config)
    }
}

/// How the hand reaches a grasp: the flag of every command that grasps (trial, compete, db
/// build), so that they all run the same procedure.
#[derive(Args, Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApproachArgs {
    /// How the hand reaches each grasp: `guarded` (from the grasp pose on along the grasp
    /// frame's z until it presses on something, then it closes there) or `fixed` (it closes at
    /// the grasp pose, the paper's database procedure).
    #[arg(long, default_value_t = Approach::default())]
    #[serde(with = "crate::run_record::as_text")]
    pub approach: Approach,
}

/// How big a mesh may be: the flag of every command that loads objects.
#[derive(Args, Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshArgs {
    /// Simplify meshes of more triangles than this as they are read, before collision shapes
    /// and mass properties are computed from them (4 to 1000000) [default: 100000].
    #[arg(long, value_name = "N")]
    pub max_triangles: Option<usize>,
}

impl MeshArgs {
    /// The limit, checked.
    pub fn limit(&self) -> Result<usize> {
        let limit = self
            .max_triangles
            .unwrap_or(competition::objects::DEFAULT_MAX_TRIANGLES);
        if !MAX_TRIANGLES_RANGE.contains(&limit) {
            // Named as the flag, with the valid range.
            return Err(CompetitionError::invalid(
                "--max-triangles",
                format!(
                    "{limit} is out of range: must be {} to {}",
                    MAX_TRIANGLES_RANGE.start(),
                    MAX_TRIANGLES_RANGE.end()
                ),
            ));
        }
        Ok(limit)
    }
}

/// Checks an output file before any work starts, so that a run does not end in an error after
/// minutes of simulation: its directory must exist, and the path must not be a directory.
pub fn check_output_file(flag: &str, path: Option<&Path>) -> Result<()> {
    let Some(path) = path else {
        return Ok(());
    };
    if path.is_dir() {
        return Err(CompetitionError::invalid(
            flag,
            format!("{} is a directory, not a file", path.display()),
        ));
    }
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(CompetitionError::invalid(
            flag,
            format!("directory {} does not exist", parent.display()),
        ));
    }
    Ok(())
}

/// Creates an output directory (and its parents) before any work starts; a file in its place
/// is an error that says so.
pub fn create_output_dir(flag: &str, dir: Option<&Path>) -> Result<()> {
    let Some(dir) = dir else {
        return Ok(());
    };
    if dir.exists() && !dir.is_dir() {
        return Err(CompetitionError::invalid(
            flag,
            format!("{} is a file, not a directory", dir.display()),
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| CompetitionError::Io {
        path: dir.to_path_buf(),
        source: e,
    })
}

/// `--seed`: any whole number that fits 64 bits, named with its range when it does not.
pub fn seed(text: &str) -> std::result::Result<u64, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("must be a whole number from 0 to {}", u64::MAX))
}

pub fn json_object(
    text: &Option<String>,
    what: &str,
) -> Result<serde_json::Map<String, serde_json::Value>> {
    match text {
        Some(text) => match serde_json::from_str::<serde_json::Value>(text) {
            Ok(serde_json::Value::Object(map)) => Ok(map),
            Ok(_) => Err(CompetitionError::invalid(what, "must be a JSON object")),
            Err(e) => Err(CompetitionError::invalid(what, e.to_string())),
        },
        None => Ok(serde_json::Map::new()),
    }
}

/// `text` as a path, when an option that takes a built-in name or a path (`--object`,
/// `--scene`, `--objects`) was given one: it has a directory separator or an extension.
pub fn file_like(flag: &'static str, text: &str) -> Option<(&'static str, PathBuf)> {
    let path = Path::new(text);
    (path.components().count() > 1 || path.extension().is_some())
        .then(|| (flag, path.to_path_buf()))
}
