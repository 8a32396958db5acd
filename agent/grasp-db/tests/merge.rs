//! Merging shard files.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use common::{build, config, options, outcome, rows, simulate, work_list};
use grasp_db::{DbError, MergeOptions, Shard, Store, TrialOutcome, WorkItem, merge, run_build};

fn shard(i: usize, n: usize) -> Shard {
    Shard::new(i, n).unwrap()
}

#[test]
fn merged_shards_equal_the_unsharded_build() {
    let dir = tempfile::tempdir().unwrap();
    let list = work_list(3, 9);
    let whole = rows(&build(
        &dir.path().join("whole.sqlite"),
        &list,
        Shard::ALL,
        2,
    ));
    for count in [2, 3] {
        let parts: Vec<PathBuf> = (0..count)
            .map(|i| {
                let path = dir.path().join(format!("part-{i}of{count}.sqlite"));
                let store = build(&path, &list, shard(i, count), 2);
                assert_eq!(store.done_count(), list.shard_items(shard(i, count)).len());
                path
            })
            .collect();
        let out = dir.path().join(format!("merged-{count}.sqlite"));
        let summary = merge(&out, &parts, MergeOptions::default()).unwrap();
        assert_eq!(summary.inputs, count);
        assert_eq!(summary.items, 27);
        assert_eq!(summary.trials, 27);
        assert_eq!(summary.duplicates, 0);
        assert_eq!(summary.missing, 0);
        let merged = Store::open(&out).unwrap();
        assert_eq!(merged.shard(), Shard::ALL);
        assert_eq!(merged.config(), &config());
        assert_eq!(rows(&merged), whole);
        let stats = merged.stats().unwrap();
        assert!(stats.total.complete());
        // The merged file resumes as an unsharded build with nothing left to do.
        let reopened = Store::open_or_create(&out, &config(), &list, Shard::ALL).unwrap();
        assert!(reopened.pending_items().is_empty());
    }
}

#[test]
fn a_missing_shard_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let list = work_list(2, 6);
    let parts: Vec<PathBuf> = (0..3)
        .map(|i| {
            let path = dir.path().join(format!("part-{i}.sqlite"));
            build(&path, &list, shard(i, 3), 1);
            path
        })
        .collect();
    let given = vec![parts[0].clone(), parts[2].clone()];
    let out = dir.path().join("merged.sqlite");
    match merge(&out, &given, MergeOptions::default()) {
        Err(DbError::Incomplete {
            missing,
            total,
            shards,
            absent_shards,
            examples,
        }) => {
            assert_eq!(missing, 4);
            assert_eq!(total, 12);
            assert_eq!(shards, [shard(1, 3)]);
            assert_eq!(absent_shards, [shard(1, 3)]);
            assert_eq!(examples.len(), 4);
        }
        other => panic!("expected Incomplete, got {other:?}"),
    }
    let message = merge(&out, &given, MergeOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("4 of 12") && message.contains("1/3"),
        "{message}"
    );
    assert!(!out.exists(), "no output when incomplete");

    let summary = merge(
        &out,
        &given,
        MergeOptions {
            allow_incomplete: true,
        },
    )
    .unwrap();
    assert_eq!(summary.missing, 4);
    assert_eq!(summary.trials, 8);

    // The incomplete output resumes as an unsharded build of the missing items.
    let mut store = Store::open_or_create(&out, &config(), &list, Shard::ALL).unwrap();
    let pending = store.pending_items();
    assert_eq!(pending.len(), 4);
    simulate(&mut store, &pending, 2);
    let whole = rows(&build(
        &dir.path().join("whole.sqlite"),
        &list,
        Shard::ALL,
        1,
    ));
    assert_eq!(rows(&store), whole);
}

#[test]
fn a_partly_built_shard_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let list = work_list(2, 6);
    let a = dir.path().join("a.sqlite");
    let b = dir.path().join("b.sqlite");
    build(&a, &list, shard(0, 2), 1);
    let mut store = Store::open_or_create(&b, &config(), &list, shard(1, 2)).unwrap();
    let some = store.pending_items()[..2].to_vec();
    simulate(&mut store, &some, 1);
    match merge(
        &dir.path().join("m.sqlite"),
        &[a, b],
        MergeOptions::default(),
    ) {
        Err(DbError::Incomplete {
            missing,
            shards,
            absent_shards,
            ..
        }) => {
            assert_eq!(missing, 4);
            assert_eq!(shards, [shard(1, 2)]);
            assert!(absent_shards.is_empty());
        }
        other => panic!("expected Incomplete, got {other:?}"),
    }
}

#[test]
fn shards_of_different_configs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let list = work_list(2, 4);
    let a = dir.path().join("a.sqlite");
    build(&a, &list, shard(0, 2), 1);
    let b = dir.path().join("b.sqlite");
    let mut other = config();
    other.hand.content_hash = "sha256:hand-2".into();
    let mut store = Store::open_or_create(&b, &other, &list, shard(1, 2)).unwrap();
    let pending = store.pending_items();
    simulate(&mut store, &pending, 1);
    drop(store);
    match merge(
        &dir.path().join("m.sqlite"),
        &[a.clone(), b.clone()],
        MergeOptions::default(),
    ) {
        Err(DbError::MergeMismatch {
            field, path, first, ..
        }) => {
            assert_eq!(field, "hand.content_hash");
            assert_eq!(path, b);
            assert_eq!(first, a);
        }
        other => panic!("expected MergeMismatch, got {other:?}"),
    }

    // Another work list.
    let c = dir.path().join("c.sqlite");
    build(&c, &work_list(2, 5), shard(1, 2), 1);
    assert!(matches!(
        merge(&dir.path().join("m.sqlite"), &[a.clone(), c], MergeOptions::default()),
        Err(DbError::MergeMismatch { field, .. }) if field == "work list"
    ));
    // Another shard count.
    let d = dir.path().join("d.sqlite");
    build(&d, &list, shard(1, 3), 1);
    assert!(matches!(
        merge(&dir.path().join("m.sqlite"), &[a, d], MergeOptions::default()),
        Err(DbError::MergeMismatch { field, .. }) if field == "shard count"
    ));
}

#[test]
fn duplicates_must_agree() {
    let dir = tempfile::tempdir().unwrap();
    let list = work_list(2, 4);
    let a = dir.path().join("a.sqlite");
    let b = dir.path().join("b.sqlite");
    let a_again = dir.path().join("a-again.sqlite");
    build(&a, &list, shard(0, 2), 1);
    build(&b, &list, shard(1, 2), 2);
    build(&a_again, &list, shard(0, 2), 2);
    let summary = merge(
        &dir.path().join("m.sqlite"),
        &[a.clone(), b.clone(), a_again],
        MergeOptions::default(),
    )
    .unwrap();
    assert_eq!(summary.duplicates, 4);
    assert_eq!(summary.trials, 8);

    // The same shard simulated with another (non-deterministic) outcome.
    let a_other = dir.path().join("a-other.sqlite");
    let mut store = Store::open_or_create(&a_other, &config(), &list, shard(0, 2)).unwrap();
    let pending = store.pending_items();
    let flipped = |item: &WorkItem, seed: u64| -> Result<TrialOutcome, String> {
        let mut o = outcome(item, seed);
        o.success = !o.success;
        Ok(o)
    };
    run_build(&mut store, &pending, 1, &flipped, options(Arc::default())).unwrap();
    drop(store);
    match merge(
        &dir.path().join("m2.sqlite"),
        &[a, b, a_other.clone()],
        MergeOptions::default(),
    ) {
        Err(DbError::ConflictingDuplicate { second, .. }) => assert_eq!(second, a_other),
        other => panic!("expected ConflictingDuplicate, got {other:?}"),
    }
}

#[test]
fn merge_refuses_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let list = work_list(1, 2);
    let a = dir.path().join("a.sqlite");
    build(&a, &list, Shard::ALL, 1);
    assert!(matches!(
        merge(&dir.path().join("m.sqlite"), &[], MergeOptions::default()),
        Err(DbError::NoShards)
    ));
    assert!(matches!(
        merge(&a, std::slice::from_ref(&a), MergeOptions::default()),
        Err(DbError::OutputExists { .. })
    ));
    let missing = dir.path().join("missing.sqlite");
    assert!(matches!(
        merge(
            &dir.path().join("m.sqlite"),
            &[missing],
            MergeOptions::default()
        ),
        Err(DbError::NotFound { .. })
    ));
    let noise = dir.path().join("noise.sqlite");
    std::fs::write(&noise, vec![0x5a; 10_000]).unwrap();
    assert!(matches!(
        merge(
            &dir.path().join("m.sqlite"),
            &[a, noise],
            MergeOptions::default()
        ),
        Err(DbError::Corrupt { .. })
    ));
    assert!(!dir.path().join("m.sqlite").exists());
}
