//! Running the benchmark's cases on a pool of threads, results in case order.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use grasp_sim::{RollingJoints, SimConfig};
use serde::Serialize;

use super::cases::{BenchHand, BenchObject, Case, MassChoice, SEED};
use super::classes::ObjectClass;
use crate::error::Result;
use crate::hand_shapes::ClosingSweep;
use crate::trial::{Approach, GraspOutcome, TrialParams, TrialReport, TrialSetup, run_trial};

/// The result of one case, as the JSON lists it. Nothing here depends on timing, so two runs
/// of the same set give the same results.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResult {
    pub hand: String,
    pub approach: Approach,
    pub object: String,
    pub dataset: String,
    pub class: ObjectClass,
    pub hand_sized: bool,
    pub mass: MassChoice,
    pub mass_kg: f64,
    /// The trial lifted the object with physical contact forces.
    pub success: bool,
    /// The trial's outcome; `None` when it ended in an error.
    pub outcome: Option<GraspOutcome>,
    /// Rise of the object's centre of mass, m.
    pub object_dz: f64,
    pub unstable: bool,
    /// The trial's failure line, or the error that stopped the trial (a hand fault).
    pub failure: Option<String>,
    /// The trial ended in an error instead of a result.
    pub error: bool,
    /// The trial's contact forces exceeded the quasi-static bound from the hand's actuators
    /// by more than [`crate::trial::UNPHYSICAL_FORCE_RATIO`] on some link.
    pub unphysical_force: bool,
    /// The trial's largest ratio of a link's contact force to its bound, if any bounded link
    /// was touched.
    pub force_ratio: Option<f64>,
    pub sim_time_s: f64,
}

/// The failure kinds a case can end in: key (JSON) and label (tables), in column order.
pub const FAILURE_KINDS: [(&str, &str); 8] = [
    ("never_touched", "never touched"),
    ("pushed_away", "pushed away"),
    ("slipped_during_lift", "slipped during lift"),
    ("squeezed_out", "squeezed out"),
    ("does_not_fit", "does not fit"),
    ("unstable", "unstable"),
    ("unphysical_force", "unphysical force"),
    ("error", "error"),
];

impl CaseResult {
    /// The key in [`FAILURE_KINDS`] of a failed case; `None` for a success.
    pub fn failure_kind(&self) -> Option<&'static str> {
        match self.outcome {
            _ if self.success => None,
            None => Some("error"),
            Some(GraspOutcome::NeverTouched) => Some("never_touched"),
            Some(GraspOutcome::PushedAway) => Some("pushed_away"),
            Some(GraspOutcome::SlippedDuringLift) => Some("slipped_during_lift"),
            Some(GraspOutcome::SqueezedOut) => Some("squeezed_out"),
            Some(GraspOutcome::DoesNotFit) => Some("does_not_fit"),
            Some(GraspOutcome::Unstable) => Some("unstable"),
            // Lifted, but by more force than the actuators can make.
            Some(GraspOutcome::Lifted) if self.unphysical_force => Some("unphysical_force"),
            // A trial with an object is never `no_object`.
            Some(GraspOutcome::Lifted | GraspOutcome::NoObject) => Some("error"),
        }
    }
}

/// What every case shares: the physics and the trial settings.
#[derive(Clone, Debug)]
pub struct RunSettings {
    pub sim: SimConfig,
    pub rolling: RollingJoints,
}

/// Calls `f` on every item on `jobs` threads (at least one) and returns the results in the
/// items' order; `done` is called after each item with the number finished so far.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    f: impl Fn(&T) -> R + Sync,
    done: impl Fn(usize) + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<R>>> = items.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, items.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let index = next.fetch_add(1, Ordering::SeqCst);
                    let Some(item) = items.get(index) else {
                        break;
                    };
                    let result = f(item);
                    *slots[index].lock().expect("a slot lock") = Some(result);
                    done(finished.fetch_add(1, Ordering::SeqCst) + 1);
                }
            });
        }
    });
    slots
        .into_iter()
        .map(|s| {
            s.into_inner()
                .expect("a slot lock")
                .expect("every item ran")
        })
        .collect()
}

/// Runs one case.
pub fn run_case(
    case: &Case,
    hands: &[BenchHand],
    sweeps: &[std::result::Result<ClosingSweep, String>],
    objects: &[BenchObject],
    settings: &RunSettings,
) -> CaseResult {
    let hand = &hands[case.hand];
    let object = &objects[case.object];
    let model = object.model(case.mass);
    let report = match &sweeps[case.hand] {
        Ok(sweep) => trial(hand, sweep, model, case.approach, settings).map_err(|e| e.to_string()),
        Err(e) => Err(e.clone()),
    };
    let base = CaseResult {
        hand: hand.name.clone(),
        approach: case.approach,
        object: object.name.clone(),
        dataset: object.dataset.clone(),
        class: object.class,
        hand_sized: object.hand_sized,
        mass: case.mass,
        mass_kg: model.mass.mass,
        success: false,
        outcome: None,
        object_dz: 0.0,
        unstable: false,
        failure: None,
        error: false,
        unphysical_force: false,
        force_ratio: None,
        sim_time_s: 0.0,
    };
    match report {
        Ok(r) => CaseResult {
            success: r.success && !r.forces.unphysical,
            unphysical_force: r.forces.unphysical,
            force_ratio: r.forces.worst.as_ref().map(|w| w.ratio),
            outcome: Some(r.outcome),
            object_dz: r.object_dz,
            unstable: r.unstable,
            failure: r.failure,
            sim_time_s: r.sim_time_s,
            ..base
        },
        Err(e) => CaseResult {
            failure: Some(e),
            error: true,
            ..base
        },
    }
}

/// Each hand's closing sweep in free air, measured once for all its cases (the failure text
/// of a hand that cannot close becomes each of its cases' failure).
pub fn closing_sweeps(
    hands: &[BenchHand],
    settings: &RunSettings,
) -> Vec<std::result::Result<ClosingSweep, String>> {
    hands
        .iter()
        .map(|hand| {
            let measure = || -> Result<ClosingSweep> {
                ClosingSweep::measure(hand.request.create()?, settings.rolling, &settings.sim)
            };
            measure().map_err(|e| e.to_string())
        })
        .collect()
}

/// One trial as `agent trial --approach` runs it: the default top grasp from the hand's closing
/// sweep.
fn trial(
    hand: &BenchHand,
    sweep: &ClosingSweep,
    object: &grasp_geometry::ObjectModel,
    approach: Approach,
    settings: &RunSettings,
) -> Result<TrialReport> {
    let sweep = sweep.clone();
    run_trial(TrialSetup {
        hand: hand.request.create()?,
        object: Some(object.clone()),
        grasp_pose: None,
        closing_sweep: Some(sweep),
        params: TrialParams {
            seed: SEED,
            approach,
            ..TrialParams::default()
        },
        sim: settings.sim.clone(),
        rolling: settings.rolling,
        log: None,
        sketch: None,
        metadata: Vec::new(),
    })
}

/// Loads every object on `jobs` threads; the first failure (in set order) is the error.
pub fn load_objects(
    sources: &[(crate::scene::ObjectSource, String)],
    jobs: usize,
) -> Result<Vec<BenchObject>> {
    parallel_map(
        sources,
        jobs,
        |(source, dataset)| BenchObject::load(source, dataset),
        |_| {},
    )
    .into_iter()
    .collect()
}
