//! Merging the shard files of a build into one database.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::DbError;
use crate::shard::Shard;
use crate::store::{NewFile, NewTrial, Store, create_file};
use crate::trial::TrialRecord;

/// Options of [`merge`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MergeOptions {
    /// Write the output even if some items have no trial (the output can then be resumed
    /// with a build of [`Shard::ALL`] to run the missing ones).
    pub allow_incomplete: bool,
}

/// What a merge did.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MergeSummary {
    /// Input files read.
    pub inputs: usize,
    /// Items in the work list.
    pub items: usize,
    /// Trials written to the output.
    pub trials: usize,
    /// Identical trials found in more than one input (kept once).
    pub duplicates: usize,
    /// Items without a trial (non-zero only with `allow_incomplete`).
    pub missing: usize,
}

/// How many missing items an [`DbError::Incomplete`] lists.
const MISSING_EXAMPLES: usize = 10;

/// Merges the shard files `shards` of one build into a new database at `out` (shard
/// [`Shard::ALL`]), written atomically: `out` appears only when complete.
///
/// All inputs must have the same hand, planner and trial parameters, the same full work list,
/// the same shard count and base seed ([`DbError::MergeMismatch`] names the field; program
/// versions and `extra` only warn). The output holds the union of their trials. An item stored
/// in several inputs must have the same result in all ([`DbError::ConflictingDuplicate`]
/// otherwise). Unless `options.allow_incomplete`, every item must have a trial
/// ([`DbError::Incomplete`] says how many are missing, which shards own them and which shards
/// had no input). `out` must not exist ([`DbError::OutputExists`]).
pub fn merge(
    out: &Path,
    shards: &[PathBuf],
    options: MergeOptions,
) -> Result<MergeSummary, DbError> {
    if shards.is_empty() {
        return Err(DbError::NoShards);
    }
    if out.exists() {
        return Err(DbError::OutputExists {
            path: out.to_owned(),
        });
    }
    let first = Store::open(&shards[0])?;
    let count = first.shard().count;
    let mut present = BTreeSet::new();
    // position -> (record, the input it came from)
    let mut trials: BTreeMap<usize, (TrialRecord, PathBuf)> = BTreeMap::new();
    let mut duplicates = 0;
    let mut base_seed = first.base_seed();
    for path in shards {
        let store = if path == &shards[0] {
            None
        } else {
            Some(Store::open(path)?)
        };
        let store = store.as_ref().unwrap_or(&first);
        check_compatible(store, &first, &mut base_seed)?;
        present.insert(store.shard().index);
        for record in store.trials()? {
            let position =
                store
                    .work_list()
                    .position(&record.item)
                    .ok_or_else(|| DbError::Corrupt {
                        path: path.clone(),
                        reason: format!("trial {} is not in the work list", record.item),
                    })?;
            match trials.get(&position) {
                None => {
                    trials.insert(position, (record, path.clone()));
                }
                Some((kept, _)) if kept.same_result(&record) => duplicates += 1,
                Some((kept, from)) => {
                    return Err(DbError::ConflictingDuplicate {
                        item: kept.item.label(),
                        first: from.clone(),
                        second: path.clone(),
                    });
                }
            }
        }
    }

    let work_list = first.work_list();
    let missing: Vec<usize> = (0..work_list.len())
        .filter(|p| !trials.contains_key(p))
        .collect();
    if !missing.is_empty() && !options.allow_incomplete {
        let owners: BTreeSet<Shard> = missing.iter().map(|&p| Shard::owner_of(p, count)).collect();
        return Err(DbError::Incomplete {
            missing: missing.len(),
            total: work_list.len(),
            shards: owners.into_iter().collect(),
            absent_shards: (0..count)
                .filter(|i| !present.contains(i))
                .map(|index| Shard { index, count })
                .collect(),
            examples: missing
                .iter()
                .take(MISSING_EXAMPLES)
                .map(|&p| work_list.items()[p].label())
                .collect(),
        });
    }

    let rows: Vec<NewTrial> = trials
        .iter()
        .map(|(&position, (record, _))| NewTrial::from_record(position, record))
        .collect();
    let merged_from = shards
        .iter()
        .filter_map(|p| p.file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ");
    let parts = NewFile {
        config: first.config(),
        work_list,
        shard: Shard::ALL,
        base_seed,
        trials: &rows,
        merged_from: Some(&merged_from),
    };
    create_file(out, &parts)?;
    Ok(MergeSummary {
        inputs: shards.len(),
        items: work_list.len(),
        trials: rows.len(),
        duplicates,
        missing: missing.len(),
    })
}

/// Checks that `store` can be merged with `first`; `base_seed` is the one seen so far.
fn check_compatible(
    store: &Store,
    first: &Store,
    base_seed: &mut Option<u64>,
) -> Result<(), DbError> {
    let mismatch = |field: &str, detail: String| DbError::MergeMismatch {
        path: store.path().to_owned(),
        first: first.path().to_owned(),
        field: field.to_owned(),
        detail,
    };
    if let Some((field, value, first_value)) = store.config().first_difference(first.config()) {
        return Err(mismatch(&field, format!("{value} vs {first_value}")));
    }
    store
        .config()
        .warn_soft_differences(first.config(), &store.path().display().to_string());
    // Before the work list: another seed plans other candidates, and the seed says why.
    match (*base_seed, store.base_seed()) {
        (Some(a), Some(b)) if a != b => {
            return Err(mismatch(
                "seed",
                format!("this input was built with --seed {b}, the first with --seed {a}"),
            ));
        }
        (None, Some(b)) => *base_seed = Some(b),
        _ => {}
    }
    if let Some(detail) = store
        .work_list()
        .first_difference(first.work_list(), ("this input", "the first"))
    {
        return Err(mismatch("work list", detail));
    }
    if store.shard().count != first.shard().count {
        return Err(mismatch(
            "shard count",
            format!("{} vs {}", store.shard().count, first.shard().count),
        ));
    }
    Ok(())
}
