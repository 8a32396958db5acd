//! The grasp benchmark (`agent bench --grasps`): a fixed, versioned set of trials — objects ×
//! hands × masses — run deterministically on a pool of threads, summed up per hand and object
//! class.
//!
//! Every case is the scored trial of [`crate::trial`] with the default top grasp and a fixed
//! seed; nothing in a case depends on another or on timing, so the results are the same on
//! every run and for any number of threads.

pub mod cases;
pub mod classes;
pub mod run;
pub mod size;
pub mod tables;

use std::path::PathBuf;

use plugin_host::HandRequest;
use serde::Serialize;

pub use cases::{APPROACHES, CASE_SET_VERSION};
use cases::{BenchHand, BenchObject, MassChoice, cases, object_sources, restricted};
use classes::ObjectClass;
use run::{CaseResult, RunSettings, closing_sweeps, load_objects, parallel_map, run_case};
use tables::SummaryRow;

use crate::error::{CompetitionError, Result};
use crate::trial::Approach;

/// What to benchmark.
#[derive(Clone, Debug)]
pub struct BenchInputs {
    pub hands: Vec<HandRequest>,
    /// Dataset directories whose objects join the built-ins.
    pub datasets: Vec<PathBuf>,
    /// Only these objects of the set (all when empty): a subset, for a quick look.
    pub only: Vec<String>,
    /// The grasp procedures of every case (the set has both of [`APPROACHES`]).
    pub approaches: Vec<Approach>,
    /// The masses of every object (the set has both).
    pub masses: Vec<MassChoice>,
    pub settings: RunSettings,
    pub jobs: usize,
}

/// Every case with its result, and the summary.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub version: &'static str,
    pub hands: Vec<String>,
    pub objects: Vec<ObjectEntry>,
    pub approaches: Vec<Approach>,
    pub masses: Vec<MassChoice>,
    /// Whether objects, procedures or masses were left out: then the figures are not the set's.
    pub subset: bool,
    pub cases: Vec<CaseResult>,
    pub summary: Vec<SummaryRow>,
}

impl BenchReport {
    /// The line above the tables: the version and the size of the set.
    pub fn title(&self) -> String {
        format!(
            "Grasp benchmark {}{}: {} cases ({} hands × {} procedures × {} objects × {} masses)",
            self.version,
            if self.subset { ", a subset" } else { "" },
            self.cases.len(),
            self.hands.len(),
            self.approaches.len(),
            self.objects.len(),
            self.masses.len()
        )
    }
}

/// An object of the set as the report lists it: what its class and size were decided on.
#[derive(Clone, Debug, Serialize)]
pub struct ObjectEntry {
    pub name: String,
    pub dataset: String,
    /// Minimum bounding box, longest first, m.
    pub extents: [f64; 3],
    pub fill: f64,
    /// Solid volume over the footprint of the box, m.
    pub mean_thickness: f64,
    pub class: ObjectClass,
    pub hand_sized: bool,
    /// The object's own mass, kg.
    pub mass_kg: f64,
}

impl ObjectEntry {
    fn of(object: &BenchObject) -> ObjectEntry {
        ObjectEntry {
            name: object.name.clone(),
            dataset: object.dataset.clone(),
            extents: object.shape.extents,
            fill: object.shape.fill,
            mean_thickness: size::mean_thickness(&object.shape),
            class: object.class,
            hand_sized: object.hand_sized,
            mass_kg: object.model(MassChoice::Own).mass.mass,
        }
    }
}

/// The objects of the set (the built-ins, then the datasets', restricted to `only`), loaded on
/// `jobs` threads.
pub fn bench_objects(inputs: &BenchInputs) -> Result<Vec<BenchObject>> {
    if inputs.jobs == 0 {
        return Err(CompetitionError::invalid("--jobs", "must be at least 1"));
    }
    let sources = restricted(object_sources(&inputs.datasets)?, &inputs.only)?;
    load_objects(&sources, inputs.jobs)
}

/// The objects of the set as the report lists them.
pub fn object_entries(objects: &[BenchObject]) -> Vec<ObjectEntry> {
    objects.iter().map(ObjectEntry::of).collect()
}

/// Runs the benchmark; `progress` is called with the number of cases done and the total.
pub fn run_benchmark(
    inputs: &BenchInputs,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<BenchReport> {
    if inputs.jobs == 0 {
        return Err(CompetitionError::invalid("--jobs", "must be at least 1"));
    }
    if inputs.hands.is_empty() {
        return Err(CompetitionError::invalid("hands", "no hand given"));
    }
    let hands = inputs
        .hands
        .iter()
        .cloned()
        .map(BenchHand::new)
        .collect::<Result<Vec<_>>>()?;
    // The summary tells hands apart by name.
    if let Some((i, hand)) = hands
        .iter()
        .enumerate()
        .find(|(i, h)| hands[..*i].iter().any(|other| other.name == h.name))
    {
        return Err(CompetitionError::invalid(
            "hands",
            format!(
                "hand {} is '{}', as an earlier one: give each hand once",
                i + 1,
                hand.name
            ),
        ));
    }
    if inputs.masses.is_empty() {
        return Err(CompetitionError::invalid("masses", "no mass given"));
    }
    if inputs.approaches.is_empty() {
        return Err(CompetitionError::invalid(
            "approaches",
            "no grasp procedure given",
        ));
    }
    let objects = bench_objects(inputs)?;
    let all = cases(
        hands.len(),
        &inputs.approaches,
        objects.len(),
        &inputs.masses,
    );
    let total = all.len();
    let sweeps = closing_sweeps(&hands, &inputs.settings);
    let results = parallel_map(
        &all,
        inputs.jobs,
        |case| run_case(case, &hands, &sweeps, &objects, &inputs.settings),
        |done| progress(done, total),
    );
    Ok(BenchReport {
        version: CASE_SET_VERSION,
        hands: hands.iter().map(|h| h.name.clone()).collect(),
        objects: object_entries(&objects),
        approaches: inputs.approaches.clone(),
        masses: inputs.masses.clone(),
        subset: !inputs.only.is_empty()
            || inputs.masses.len() < MassChoice::ALL.len()
            || APPROACHES.iter().any(|a| !inputs.approaches.contains(a)),
        summary: tables::summarize(&results),
        cases: results,
    })
}
