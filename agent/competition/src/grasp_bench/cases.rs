//! The benchmark's case set: objects × hands × masses, in a fixed order, under a version.

use std::path::{Path, PathBuf};

use grasp_geometry::ObjectModel;
use plugin_host::HandRequest;
use serde::Serialize;

use super::classes::{ObjectClass, ObjectShape};
use super::size::is_hand_sized;
use crate::error::{CompetitionError, Result};
use crate::scene::{ObjectSource, object_set_in_dir};
use crate::trial::Approach;

/// The version of the case set: the objects' order and masses, the hands' defaults, the trial
/// procedures and seed, the class and size rules. It changes whenever any of them does, so that
/// two tables with the same version are comparable.
pub const CASE_SET_VERSION: &str = "grasp-bench-6";

/// The grasp procedures of the case set, in case order: the paper's fixed pose, and the guarded
/// approach.
pub const APPROACHES: [Approach; 2] = [Approach::Fixed, Approach::Guarded];

/// The built-in objects of the case set, in case order.
pub const BUILTIN_OBJECTS: [&str; 6] = ["box", "cylinder", "sphere", "mug", "bottle", "ball"];

/// The hands of the case set when none are given: the shipped plugins.
pub const DEFAULT_HANDS: [&str; 3] = ["softhand", "reflex", "robotiq"];

/// The competition's mass of dataset objects, kg.
pub const COMPETITION_MASS: f64 = 0.5;

/// The seed of every trial.
pub const SEED: u64 = 0;

/// Which mass a case gives its object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MassChoice {
    /// The object's own mass (its URDF's, or the built-in's).
    Own,
    /// [`COMPETITION_MASS`].
    Competition,
}

impl MassChoice {
    pub const ALL: [MassChoice; 2] = [MassChoice::Own, MassChoice::Competition];

    /// The name on the command line and in the JSON.
    pub fn key(self) -> &'static str {
        match self {
            MassChoice::Own => "own",
            MassChoice::Competition => "competition",
        }
    }

    fn mass(self) -> Option<f64> {
        match self {
            MassChoice::Own => None,
            MassChoice::Competition => Some(COMPETITION_MASS),
        }
    }
}

/// One object of the set, loaded once at each mass.
#[derive(Clone, Debug)]
pub struct BenchObject {
    pub name: String,
    /// `builtin`, or the dataset directory's name.
    pub dataset: String,
    pub shape: ObjectShape,
    pub class: ObjectClass,
    pub hand_sized: bool,
    /// The model at each [`MassChoice`], in [`MassChoice::ALL`] order.
    pub models: [ObjectModel; 2],
}

impl BenchObject {
    /// Loads `source` at both masses and classifies it.
    pub fn load(source: &ObjectSource, dataset: &str) -> Result<BenchObject> {
        let own = source.load(None)?;
        let competition = source.load(MassChoice::Competition.mass())?;
        let shape = ObjectShape::of(&own);
        Ok(BenchObject {
            name: source.name().to_string(),
            dataset: dataset.to_string(),
            class: shape.class(),
            hand_sized: is_hand_sized(&shape),
            shape,
            models: [own, competition],
        })
    }

    pub fn model(&self, mass: MassChoice) -> &ObjectModel {
        &self.models[mass as usize]
    }
}

/// The objects of the case set: the built-ins, then each dataset directory's objects (sorted by
/// name, as the dataset reader lists them), in the order given.
pub fn object_sources(datasets: &[PathBuf]) -> Result<Vec<(ObjectSource, String)>> {
    let mut sources: Vec<(ObjectSource, String)> = BUILTIN_OBJECTS
        .iter()
        .map(|n| (ObjectSource::Builtin(n.to_string()), "builtin".to_string()))
        .collect();
    for dir in datasets {
        let found = object_set_in_dir(dir).map_err(|reason| CompetitionError::Model {
            file: dir.display().to_string(),
            element: "--objects".into(),
            reason,
        })?;
        let dataset = dataset_name(dir);
        sources.extend(found.into_iter().map(|s| (s, dataset.clone())));
    }
    Ok(sources)
}

fn dataset_name(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string())
}

/// A hand of the case set: how to create it, and the name its model reports.
#[derive(Clone, Debug)]
pub struct BenchHand {
    pub name: String,
    pub request: HandRequest,
}

impl BenchHand {
    /// Checks that the hand can be created (an unknown name, a missing URDF fail here, before
    /// any case runs) and takes its name from its description.
    pub fn new(request: HandRequest) -> Result<BenchHand> {
        let hand = request.create()?;
        Ok(BenchHand {
            name: hand_api::HandEmulator::description(hand.as_ref())
                .name
                .clone(),
            request,
        })
    }
}

/// One case: indices into the set's objects and hands, the grasp procedure and the mass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Case {
    pub hand: usize,
    pub approach: Approach,
    pub object: usize,
    pub mass: MassChoice,
}

/// The cases of `hands` × `approaches` × `objects` × `masses`, hand-major: the order of the
/// JSON and of every table.
pub fn cases(
    hands: usize,
    approaches: &[Approach],
    objects: usize,
    masses: &[MassChoice],
) -> Vec<Case> {
    let mut all = Vec::with_capacity(hands * approaches.len() * objects * masses.len());
    for hand in 0..hands {
        for &approach in approaches {
            for object in 0..objects {
                for &mass in masses {
                    all.push(Case {
                        hand,
                        approach,
                        object,
                        mass,
                    });
                }
            }
        }
    }
    all
}

/// `sources` restricted to the objects named in `only` (all of them when `only` is empty);
/// a name that is not in the set is an error.
pub fn restricted(
    sources: Vec<(ObjectSource, String)>,
    only: &[String],
) -> Result<Vec<(ObjectSource, String)>> {
    if only.is_empty() {
        return Ok(sources);
    }
    if let Some(missing) = only
        .iter()
        .find(|name| !sources.iter().any(|(s, _)| s.name() == name.as_str()))
    {
        let names: Vec<&str> = sources.iter().map(|(s, _)| s.name()).collect();
        return Err(CompetitionError::invalid(
            "--only",
            format!(
                "'{missing}' is not an object of the set ({})",
                names.join(", ")
            ),
        ));
    }
    Ok(sources
        .into_iter()
        .filter(|(s, _)| only.iter().any(|n| n == s.name()))
        .collect())
}
