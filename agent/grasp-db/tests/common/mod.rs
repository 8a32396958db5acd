//! Helpers shared by the integration tests: a config, a work list, a fake deterministic
//! runner, and a comparison of stored rows that ignores what is not deterministic.

#![allow(dead_code)] // each test file uses a different subset

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use grasp_db::{
    BuildOptions, BuildSummary, DbConfig, Identity, ObjectId, ProgressMode, Shard, Store,
    TrialOutcome, TrialRecord, WorkItem, WorkList, run_build,
};

pub const BASE_SEED: u64 = 20160101;

pub fn config() -> DbConfig {
    DbConfig {
        hand: Identity {
            name: "softhand".into(),
            content_hash: "sha256:hand-1".into(),
            config: r#"{"synergy_stiffness": 0.5}"#.into(),
        },
        planner: Identity {
            name: "mvbb".into(),
            content_hash: "sha256:planner-1".into(),
            config: r#"{"max_boxes": 4}"#.into(),
        },
        program_version: "0.1.0".into(),
        trial_params: r#"{"lift_m": 0.2, "hold_s": 1.0}"#.into(),
        extra: BTreeMap::from([("host".to_owned(), "test".to_owned())]),
    }
}

/// `objects` objects with `candidates` candidates each, given in a scrambled order.
pub fn items(objects: usize, candidates: usize) -> Vec<WorkItem> {
    let mut items = Vec::new();
    for o in (0..objects).rev() {
        for c in (0..candidates).rev() {
            items.push(WorkItem {
                object: ObjectId {
                    name: format!("object-{o}"),
                    content_hash: format!("sha256:object-{o}"),
                    source: format!("objects/object-{o}.obj"),
                },
                candidate: c,
                // -0.0 on purpose: SQLite may give it back as 0.0.
                pose: [
                    0.01 * c as f64,
                    -0.0,
                    0.1,
                    0.0,
                    0.0,
                    (c as f64).sin() * 0.1,
                    1.0,
                ],
                box_index: Some(c % 3),
                variation: None,
            });
        }
    }
    items
}

pub fn work_list(objects: usize, candidates: usize) -> WorkList {
    WorkList::new(items(objects, candidates)).expect("valid work list")
}

/// A deterministic outcome from the item and seed only, like a deterministic simulator.
pub fn outcome(item: &WorkItem, seed: u64) -> TrialOutcome {
    let success = !seed.is_multiple_of(3);
    TrialOutcome {
        success,
        object_dz: if success {
            0.15 + (seed % 1000) as f64 * 1e-5
        } else {
            (seed % 100) as f64 * 1e-4
        },
        unstable: seed.is_multiple_of(17),
        failure: (!success).then(|| format!("object slipped ({})", item.candidate)),
        sim_time_s: 1.5 + (seed % 10) as f64 * 0.01,
        // Deliberately not deterministic: comparisons must ignore it.
        wall_time_s: (seed % 7) as f64 + std::process::id() as f64 * 1e-9,
    }
}

/// A runner that counts its calls and sleeps `sleep` per trial.
pub struct CountingRunner {
    pub calls: AtomicUsize,
    pub sleep: Duration,
    /// Set after `cancel_after` calls have returned (if any).
    pub cancel_after: Option<(usize, Arc<AtomicBool>)>,
}

impl CountingRunner {
    pub fn new(sleep: Duration) -> CountingRunner {
        CountingRunner {
            calls: AtomicUsize::new(0),
            sleep,
            cancel_after: None,
        }
    }

    pub fn run(&self, item: &WorkItem, seed: u64) -> Result<TrialOutcome, String> {
        std::thread::sleep(self.sleep);
        let calls = self.calls.fetch_add(1, Ordering::SeqCst) + 1;
        if let Some((after, cancel)) = &self.cancel_after
            && calls >= *after
        {
            cancel.store(true, Ordering::SeqCst);
        }
        Ok(outcome(item, seed))
    }

    pub fn calls(&self) -> usize {
        self.calls.load(Ordering::SeqCst)
    }
}

pub fn options(cancel: Arc<AtomicBool>) -> BuildOptions {
    BuildOptions {
        base_seed: BASE_SEED,
        progress: ProgressMode::Quiet,
        cancel,
    }
}

/// Runs the trials of `items` into `store` with `jobs` workers, each trial's outcome that of
/// [`outcome`].
pub fn simulate(store: &mut Store, items: &[WorkItem], jobs: usize) -> BuildSummary {
    run_build(
        store,
        items,
        jobs,
        &|item: &WorkItem, seed| Ok(outcome(item, seed)),
        options(Arc::default()),
    )
    .expect("build")
}

/// Builds `shard` of `list` into a new file at `path` with `jobs` workers, uninterrupted.
pub fn build(path: &Path, list: &WorkList, shard: Shard, jobs: usize) -> Store {
    let mut store = Store::open_or_create(path, &config(), list, shard).expect("open");
    let pending = store.pending_items();
    let summary = simulate(&mut store, &pending, jobs);
    assert!(!summary.interrupted);
    assert_eq!(summary.remaining, 0);
    store
}

/// A stored trial without its non-deterministic fields (wall time, timestamp), as text so
/// that NaN compares equal to NaN.
pub fn row(record: &TrialRecord) -> String {
    let o = &record.outcome;
    format!(
        "{} {}/{} box {:?} var {:?} pose {:?} | success {} dz {:?} unstable {} failure {:?} \
         runner_error {} sim {:?} seed {} version {}",
        record.item,
        record.item.object.content_hash,
        record.item.object.source,
        record.item.box_index,
        record.item.variation,
        record.item.pose.map(|v| if v == 0.0 { 0.0 } else { v }),
        o.success,
        o.object_dz,
        o.unstable,
        o.failure,
        record.runner_error,
        o.sim_time_s,
        record.seed,
        record.program_version,
    )
}

pub fn rows(store: &Store) -> Vec<String> {
    store.trials().expect("trials").iter().map(row).collect()
}
