//! The `run` metadata record of a trial's or competition run's log: the command line it came
//! from and every setting, from which `agent replay` re-runs it.
//!
//! Keys (all values are text; version [`RUN_RECORD_VERSION`]):
//! - `version`: the record's layout version;
//! - `command`: `trial` or `compete`;
//! - `argv`: the command line as a JSON array of strings;
//! - `cwd`: the directory it ran in, which relative paths in it are relative to;
//! - `agent_version`: the agent's crate version;
//! - `settings`: the command's options as a JSON object, defaults filled in (for `compete`, of
//!   the one run the log holds: its seed and `runs` 1); outputs (`--log`, `--log-dir`,
//!   `--svg`, `--json`) are left out; fractional numbers are text, which reads back
//!   exactly;
//! - `hand`: which hand ran, as JSON: a plugin's name, library file and its SHA-256, or a URDF
//!   (and sidecar) file and their SHA-256.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use competition::{CompetitionError, Result};
use plugin_host::HandRequest;
use serde::Serialize;
use sha2::{Digest, Sha256};
use trial_log::{MetadataRecord, metadata_names};

/// The layout version of the `run` record this agent writes and reads.
pub const RUN_RECORD_VERSION: u32 = 1;

/// Where a command came from: its command line and working directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Origin {
    pub argv: Vec<String>,
    pub cwd: PathBuf,
}

impl Origin {
    /// This process's command line and working directory.
    pub fn current() -> Result<Origin> {
        let cwd = std::env::current_dir().map_err(|e| CompetitionError::Io {
            path: PathBuf::from("."),
            source: e,
        })?;
        Ok(Origin {
            argv: std::env::args().collect(),
            cwd,
        })
    }
}

/// The `run` record of `command` (`trial`, `compete`) run from `origin` with `settings`.
pub fn run_record(
    command: &str,
    origin: &Origin,
    settings: &impl Serialize,
    hand: &HandRequest,
) -> Result<MetadataRecord> {
    let settings = serde_json::to_string(settings)
        .map_err(|e| CompetitionError::invalid("the command's settings", e.to_string()))?;
    let entries = BTreeMap::from([
        ("version".to_string(), RUN_RECORD_VERSION.to_string()),
        ("command".to_string(), command.to_string()),
        (
            "argv".to_string(),
            serde_json::to_string(&origin.argv).expect("strings are JSON"),
        ),
        ("cwd".to_string(), text(&origin.cwd, "working directory")?),
        (
            "agent_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
        ("settings".to_string(), settings),
        ("hand".to_string(), hand_identity(hand)?.to_string()),
    ]);
    Ok(MetadataRecord {
        name: metadata_names::RUN.to_string(),
        entries,
    })
}

/// Which hand `request` makes: the plugin library or the URDF and sidecar, each with the
/// SHA-256 of its file, so that a replay can tell a rebuilt or edited hand.
fn hand_identity(request: &HandRequest) -> Result<serde_json::Value> {
    let mut identity = serde_json::Map::new();
    if let Some(name) = &request.name {
        let library = request.library()?;
        identity.insert("name".into(), name.clone().into());
        identity.insert("library".into(), text(&library.path, "plugin")?.into());
        identity.insert("library_sha256".into(), sha256_of(&library.path)?.into());
    }
    if let Some(urdf) = &request.urdf {
        identity.insert("urdf".into(), text(urdf, "--hand-urdf")?.into());
        identity.insert("urdf_sha256".into(), sha256_of(urdf)?.into());
        // The sidecar the generic emulator reads: given, or the default next to the URDF.
        let sidecar = request
            .sidecar
            .clone()
            .or_else(|| Some(urdf.with_extension("synergy.toml")).filter(|p| p.is_file()));
        if let Some(sidecar) = sidecar.filter(|_| request.name.is_none()) {
            identity.insert("sidecar".into(), text(&sidecar, "--hand-sidecar")?.into());
            identity.insert("sidecar_sha256".into(), sha256_of(&sidecar)?.into());
        }
    }
    Ok(identity.into())
}

fn sha256_of(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| CompetitionError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// A path as text; the record is text, so a path that is not UTF-8 cannot go into it.
fn text(path: &Path, what: &str) -> Result<String> {
    path.to_str().map(str::to_string).ok_or_else(|| {
        CompetitionError::invalid(
            what,
            format!("{} is not UTF-8, which a log cannot record", path.display()),
        )
    })
}

/// Serde for numbers and choices as their text (`Display` and `FromStr`): Rust prints a float
/// as the shortest text that parses back to the same bits, so settings read back exactly.
pub mod as_text {
    use std::fmt::Display;
    use std::str::FromStr;

    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<T: Display, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(value)
    }

    pub fn deserialize<'de, T, D>(d: D) -> Result<T, D::Error>
    where
        T: FromStr<Err: Display>,
        D: Deserializer<'de>,
    {
        let text = String::deserialize(d)?;
        text.parse()
            .map_err(|e| D::Error::custom(format!("{text:?}: {e}")))
    }

    /// The same for an optional value (`null` when absent).
    pub mod option {
        use std::fmt::Display;
        use std::str::FromStr;

        use serde::{Deserialize, Deserializer, Serializer, de::Error};

        pub fn serialize<T: Display, S: Serializer>(
            value: &Option<T>,
            s: S,
        ) -> Result<S::Ok, S::Error> {
            match value {
                Some(v) => s.collect_str(v),
                None => s.serialize_none(),
            }
        }

        pub fn deserialize<'de, T, D>(d: D) -> Result<Option<T>, D::Error>
        where
            T: FromStr<Err: Display>,
            D: Deserializer<'de>,
        {
            Option::<String>::deserialize(d)?
                .map(|text| {
                    text.parse()
                        .map_err(|e| D::Error::custom(format!("{text:?}: {e}")))
                })
                .transpose()
        }
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct Numbers {
        #[serde(with = "super::as_text")]
        x: f64,
        #[serde(with = "super::as_text::option")]
        y: Option<f64>,
    }

    #[test]
    fn numbers_as_text_read_back_to_the_same_bits() {
        // Values whose shortest decimal text has 17 digits, and extremes.
        for x in [
            0.1 + 0.2,
            1.0 / 3.0,
            1e-5,
            f64::MIN_POSITIVE,
            f64::MAX,
            -0.0,
            5e-324,
        ] {
            let n = Numbers {
                x,
                y: Some(x * 7.0),
            };
            let text = serde_json::to_string(&n).unwrap();
            let back: Numbers = serde_json::from_str(&text).unwrap();
            assert_eq!(back.x.to_bits(), x.to_bits(), "{text}");
            assert_eq!(back.y.unwrap().to_bits(), (x * 7.0).to_bits(), "{text}");
        }
        let none: Numbers = serde_json::from_str(r#"{"x":"1","y":null}"#).unwrap();
        assert_eq!(none.y, None);
        let bad = serde_json::from_str::<Numbers>(r#"{"x":"one","y":null}"#).unwrap_err();
        assert!(bad.to_string().contains("\"one\""), "{bad}");
    }
}
