//! A grasp database file: opening, creating, checking and writing it.
//!
//! A [`Store`] is one SQLite file bound to one [`DbConfig`], one full [`WorkList`] and one
//! [`Shard`] of it. Creation is atomic: the file is written under a temporary name and renamed
//! into place once its schema, config and work list are committed, so a file at the requested
//! path is always a complete database (or damaged, which [`DbError::Corrupt`] reports).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use rusqlite::{Connection, ErrorCode, OpenFlags, Row, params};

use crate::error::DbError;
use crate::identity::{DbConfig, Identity};
use crate::lock::BuildLock;
use crate::schema::{self, APPLICATION_ID, SCHEMA_VERSION, keys};
use crate::shard::Shard;
use crate::trial::{TrialOutcome, TrialRecord};
use crate::work::{ObjectId, WorkItem, WorkList};

/// An open grasp database.
#[derive(Debug)]
pub struct Store {
    pub(crate) conn: Connection,
    path: PathBuf,
    config: DbConfig,
    shard: Shard,
    work_list: WorkList,
    base_seed: Option<u64>,
    /// `done[position]`: whether the item has a trial in this file.
    done: Vec<bool>,
    /// Held while the store is open for building.
    _lock: Option<BuildLock>,
}

/// A trial to insert, keyed by its position in the work list.
#[derive(Debug, Clone)]
pub(crate) struct NewTrial {
    pub position: usize,
    pub outcome: TrialOutcome,
    pub runner_error: bool,
    pub seed: u64,
    pub program_version: String,
    pub recorded_at_ms: i64,
}

impl NewTrial {
    /// The row to insert for a record read from another file (merge).
    pub(crate) fn from_record(position: usize, record: &TrialRecord) -> NewTrial {
        NewTrial {
            position,
            outcome: record.outcome.clone(),
            runner_error: record.runner_error,
            seed: record.seed,
            program_version: record.program_version.clone(),
            recorded_at_ms: record.recorded_at_ms,
        }
    }
}

impl Store {
    /// Opens the database at `path` for a build of `shard` of `work_list` with `config`,
    /// creating it if it does not exist.
    ///
    /// An existing file must have been created with the same hand and planner identities and
    /// trial parameters ([`DbError::ConfigMismatch`] names the first field that differs), the
    /// same work list ([`DbError::WorkListMismatch`]) and the same shard
    /// ([`DbError::ShardMismatch`]). A different program version or `extra` metadata only warns.
    /// Which items are already stored is then known: [`Store::pending_items`],
    /// [`Store::is_done`], [`Store::done_count`].
    ///
    /// The file's [`BuildLock`] is taken first and held while the store is open: another
    /// process building the same file is refused with [`DbError::Locked`].
    pub fn open_or_create(
        path: &Path,
        config: &DbConfig,
        work_list: &WorkList,
        shard: Shard,
    ) -> Result<Store, DbError> {
        Store::open_or_create_locked(BuildLock::acquire(path)?, config, work_list, shard)
    }

    /// [`Store::open_or_create`] with the lock already taken (by a caller that refuses a
    /// second builder before its own preparations): opens [`BuildLock::database`].
    pub fn open_or_create_locked(
        lock: BuildLock,
        config: &DbConfig,
        work_list: &WorkList,
        shard: Shard,
    ) -> Result<Store, DbError> {
        config.validate()?;
        let path = lock.database().to_path_buf();
        let mut store = if path.exists() {
            let store = Store::open(&path)?;
            store.check_binding(config, work_list, shard)?;
            store
        } else {
            let parts = NewFile {
                config,
                work_list,
                shard,
                base_seed: None,
                trials: &[],
                merged_from: None,
            };
            create_file(&path, &parts)?;
            Store::open(&path)?
        };
        store._lock = Some(lock);
        Ok(store)
    }

    /// Opens an existing database, e.g. for queries or to merge it. Its config, shard and work
    /// list are read from the file.
    ///
    /// Errors: [`DbError::NotFound`]; [`DbError::Corrupt`] if the file is not SQLite, is
    /// truncated or damaged (SQLite's `quick_check` is run), or is not a grasp database;
    /// [`DbError::SchemaVersion`] if it was written by an incompatible version.
    pub fn open(path: &Path) -> Result<Store, DbError> {
        match std::fs::metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(DbError::NotFound {
                    path: path.to_owned(),
                });
            }
            Err(source) => {
                return Err(DbError::Io {
                    path: path.to_owned(),
                    source,
                });
            }
            // SQLite would take an empty file for an empty database; ours are never empty
            // (they are created complete, then renamed into place).
            Ok(metadata) if metadata.len() == 0 => {
                return Err(DbError::Corrupt {
                    path: path.to_owned(),
                    reason: "the file is empty".to_owned(),
                });
            }
            Ok(_) => {}
        }
        // No CREATE flag: a file that vanished meanwhile is not silently recreated empty.
        let flags = OpenFlags::SQLITE_OPEN_READ_WRITE | OpenFlags::SQLITE_OPEN_NO_MUTEX;
        let conn = Connection::open_with_flags(path, flags).map_err(|e| classify(path, e))?;
        schema::configure(&conn).map_err(|e| classify(path, e))?;
        schema::check_integrity(&conn, path)?;
        schema::check_schema(&conn, path)?;
        let values = read_config_table(&conn, path)?;
        let config = config_from_values(&values, path)?;
        let corrupt = |reason: String| DbError::Corrupt {
            path: path.to_owned(),
            reason,
        };
        let number = |key: &str| -> Result<u64, DbError> {
            let text = values
                .get(key)
                .ok_or_else(|| corrupt(format!("config key {key:?} is missing")))?;
            text.parse::<u64>()
                .map_err(|_| corrupt(format!("config key {key:?} is not a number: {text:?}")))
        };
        let shard = Shard::new(
            number(keys::SHARD_INDEX)? as usize,
            number(keys::SHARD_COUNT)? as usize,
        )
        .map_err(|e| corrupt(format!("invalid shard: {e}")))?;
        let base_seed = match values.get(keys::BASE_SEED) {
            None => None,
            Some(_) => Some(number(keys::BASE_SEED)?),
        };
        let work_list = read_work_list(&conn, path, shard)?;
        let mut done = vec![false; work_list.len()];
        {
            let mut statement = conn
                .prepare("SELECT position FROM trials ORDER BY position")
                .map_err(|e| classify(path, e))?;
            let positions = statement
                .query_map([], |row| row.get::<_, i64>(0))
                .map_err(|e| classify(path, e))?;
            for position in positions {
                let position = position.map_err(|e| classify(path, e))?;
                match usize::try_from(position).ok().and_then(|p| done.get_mut(p)) {
                    Some(slot) => *slot = true,
                    None => {
                        return Err(corrupt(format!(
                            "trial at position {position} is outside the work list"
                        )));
                    }
                }
            }
        }
        Ok(Store {
            conn,
            path: path.to_owned(),
            config,
            shard,
            work_list,
            base_seed,
            done,
            _lock: None,
        })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The configuration the file is bound to (as stored when it was created).
    pub fn config(&self) -> &DbConfig {
        &self.config
    }

    /// The shard of the work list this file holds ([`Shard::ALL`] for an unsharded or merged
    /// database).
    pub fn shard(&self) -> Shard {
        self.shard
    }

    /// The full work list (all shards).
    pub fn work_list(&self) -> &WorkList {
        &self.work_list
    }

    /// The base seed of the builds of this file, once a build has run.
    pub fn base_seed(&self) -> Option<u64> {
        self.base_seed
    }

    /// Whether `item` (by identity) has a stored trial.
    pub fn is_done(&self, item: &WorkItem) -> bool {
        self.work_list
            .position(item)
            .is_some_and(|position| self.done[position])
    }

    /// How many trials the file holds.
    pub fn done_count(&self) -> usize {
        self.done.iter().filter(|d| **d).count()
    }

    /// The items of this file's shard that have no trial yet, in work-list order: what a
    /// build still has to run.
    pub fn pending_items(&self) -> Vec<WorkItem> {
        self.work_list
            .items()
            .iter()
            .enumerate()
            .filter(|(position, _)| self.shard.owns(*position) && !self.done[*position])
            .map(|(_, item)| item.clone())
            .collect()
    }

    /// All stored trials, in work-list order.
    pub fn trials(&self) -> Result<Vec<TrialRecord>, DbError> {
        self.query_trials("", "t.position", [])
    }

    /// Stored trials of the rows that satisfy `filter` (empty, or `WHERE` and a condition on
    /// `t.*` and `w.*`), sorted by `order` (an `ORDER BY` list).
    pub(crate) fn query_trials<P: rusqlite::Params>(
        &self,
        filter: &str,
        order: &str,
        params: P,
    ) -> Result<Vec<TrialRecord>, DbError> {
        let sql = format!(
            "SELECT t.position, t.success, t.object_dz, t.unstable, t.failure, t.runner_error,
                    t.sim_time_s, t.wall_time_s, t.seed, t.program_version, t.recorded_at_ms
             FROM trials AS t JOIN work_items AS w USING (position) {filter} ORDER BY {order}"
        );
        let mut statement = self.conn.prepare(&sql).map_err(|e| self.error(e))?;
        let rows = statement
            .query_map(params, |row| {
                let position: i64 = row.get(0)?;
                Ok((position, read_trial_columns(row)?))
            })
            .map_err(|e| self.error(e))?;
        let mut records = Vec::new();
        for row in rows {
            let (position, fields) = row.map_err(|e| self.error(e))?;
            let item = usize::try_from(position)
                .ok()
                .and_then(|p| self.work_list.items().get(p))
                .ok_or_else(|| DbError::Corrupt {
                    path: self.path.clone(),
                    reason: format!("trial at position {position} is outside the work list"),
                })?;
            records.push(fields.into_record(item.clone()));
        }
        Ok(records)
    }

    /// Records the base seed on the first build, and refuses another one later: trials with
    /// seeds of two base seeds would not be reproducible as one build.
    pub(crate) fn bind_base_seed(&mut self, base_seed: u64) -> Result<(), DbError> {
        if self.base_seed.is_none() {
            // Another process may have bound it since this store was opened: keep the first
            // one written, then compare with it.
            self.conn
                .execute(
                    "INSERT INTO config (key, value) VALUES (?1, ?2) ON CONFLICT (key) DO NOTHING",
                    params![keys::BASE_SEED, base_seed.to_string()],
                )
                .map_err(|e| self.error(e))?;
            let stored: String = self
                .conn
                .query_row(
                    "SELECT value FROM config WHERE key = ?1",
                    [keys::BASE_SEED],
                    |row| row.get(0),
                )
                .map_err(|e| self.error(e))?;
            let stored = stored.parse::<u64>().map_err(|_| DbError::Corrupt {
                path: self.path.clone(),
                reason: format!(
                    "config key {:?} is not a number: {stored:?}",
                    keys::BASE_SEED
                ),
            })?;
            self.base_seed = Some(stored);
        }
        match self.base_seed {
            Some(stored) if stored != base_seed => Err(DbError::ConfigMismatch {
                path: self.path.clone(),
                field: keys::BASE_SEED.to_owned(),
                stored: stored.to_string(),
                requested: base_seed.to_string(),
            }),
            _ => Ok(()),
        }
    }

    /// The position of `item` in the work list, checking that this file's shard owns it.
    pub(crate) fn owned_position(&self, item: &WorkItem) -> Result<usize, DbError> {
        let position = self
            .work_list
            .position(item)
            .ok_or_else(|| DbError::ItemNotInWorkList {
                path: self.path.clone(),
                item: item.label(),
            })?;
        if !self.work_list.items()[position].same_work(item) {
            return Err(DbError::ItemNotInWorkList {
                path: self.path.clone(),
                item: format!("{} (with another pose or box)", item.label()),
            });
        }
        if !self.shard.owns(position) {
            return Err(DbError::ItemNotInShard {
                path: self.path.clone(),
                item: item.label(),
                owner: Shard::owner_of(position, self.shard.count),
                shard: self.shard,
            });
        }
        Ok(position)
    }

    pub(crate) fn is_done_at(&self, position: usize) -> bool {
        self.done[position]
    }

    /// Inserts trials in one transaction: all of them are in the file afterwards, or none.
    pub(crate) fn insert_trials(&mut self, trials: &[NewTrial]) -> Result<(), DbError> {
        let path = self.path.clone();
        let error = |e| DbError::Sqlite {
            path: path.clone(),
            source: e,
        };
        let transaction = self.conn.transaction().map_err(error)?;
        if let Err((index, e)) = insert_trials_into(&transaction, trials) {
            // The position is the primary key: a duplicate means that another process
            // committed this item since this store was opened.
            return Err(match (index, e.sqlite_error_code()) {
                (Some(i), Some(ErrorCode::ConstraintViolation)) => DbError::AlreadyStored {
                    item: self.work_list.items()[trials[i].position].label(),
                    path,
                },
                _ => error(e),
            });
        }
        transaction.commit().map_err(error)?;
        for trial in trials {
            self.done[trial.position] = true;
        }
        Ok(())
    }

    /// Checks that the file is bound to `config`, `work_list` and `shard`.
    fn check_binding(
        &self,
        config: &DbConfig,
        work_list: &WorkList,
        shard: Shard,
    ) -> Result<(), DbError> {
        if let Some((field, stored, requested)) = self.config.first_difference(config) {
            return Err(DbError::ConfigMismatch {
                path: self.path.clone(),
                field,
                stored,
                requested,
            });
        }
        if let Some(reason) = self
            .work_list
            .first_difference(work_list, ("the file", "the request"))
        {
            return Err(DbError::WorkListMismatch {
                path: self.path.clone(),
                reason,
            });
        }
        if self.shard != shard {
            return Err(DbError::ShardMismatch {
                path: self.path.clone(),
                stored: self.shard,
                requested: shard,
            });
        }
        self.config
            .warn_soft_differences(config, &self.path.display().to_string());
        Ok(())
    }

    pub(crate) fn error(&self, source: rusqlite::Error) -> DbError {
        classify(&self.path, source)
    }
}

/// What a new database file holds.
pub(crate) struct NewFile<'a> {
    pub config: &'a DbConfig,
    pub work_list: &'a WorkList,
    pub shard: Shard,
    pub base_seed: Option<u64>,
    pub trials: &'a [NewTrial],
    /// The shard files it was merged from (file names), if any.
    pub merged_from: Option<&'a str>,
}

/// Writes a complete database file of `parts` at `path` atomically: everything goes into a
/// temporary file beside it, which is renamed to `path` once committed and closed.
pub(crate) fn create_file(path: &Path, parts: &NewFile<'_>) -> Result<(), DbError> {
    let temporary = temporary_path(path);
    remove_if_exists(&temporary)?;
    remove_if_exists(&journal_path(&temporary))?;
    let result = write_new_file(&temporary, path, parts).and_then(|()| {
        std::fs::rename(&temporary, path).map_err(|source| DbError::Io {
            path: path.to_owned(),
            source,
        })
    });
    if result.is_err() {
        // Best effort: the error that matters is the one returned.
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// Writes the database of `parts` at `path`; errors name `report` (the file the caller asked
/// for).
fn write_new_file(path: &Path, report: &Path, parts: &NewFile<'_>) -> Result<(), DbError> {
    let &NewFile {
        config,
        work_list,
        shard,
        base_seed,
        trials,
        merged_from,
    } = parts;
    let error = |e| classify(report, e);
    let mut conn = Connection::open(path).map_err(error)?;
    schema::configure(&conn).map_err(error)?;
    let transaction = conn.transaction().map_err(error)?;
    transaction
        .execute_batch(&format!(
            "PRAGMA application_id = {APPLICATION_ID}; PRAGMA user_version = {SCHEMA_VERSION};"
        ))
        .map_err(error)?;
    transaction.execute_batch(schema::CREATE).map_err(error)?;
    {
        let mut insert = transaction
            .prepare("INSERT INTO config (key, value) VALUES (?1, ?2)")
            .map_err(error)?;
        let mut values = config_values(config);
        values.push((keys::SHARD_INDEX.to_owned(), shard.index.to_string()));
        values.push((keys::SHARD_COUNT.to_owned(), shard.count.to_string()));
        values.push((keys::CREATED_AT_MS.to_owned(), now_ms().to_string()));
        if let Some(seed) = base_seed {
            values.push((keys::BASE_SEED.to_owned(), seed.to_string()));
        }
        if let Some(merged_from) = merged_from {
            values.push((keys::MERGED_FROM.to_owned(), merged_from.to_owned()));
        }
        for (key, value) in &values {
            insert.execute(params![key, value]).map_err(error)?;
        }
        let mut insert = transaction
            .prepare(
                "INSERT INTO work_items (position, object_name, object_hash, object_source,
                     candidate, box_index, variation, x, y, z, qx, qy, qz, qw, shard)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)",
            )
            .map_err(error)?;
        for (position, item) in work_list.items().iter().enumerate() {
            let p = item.pose;
            insert
                .execute(params![
                    to_i64(position),
                    item.object.name,
                    item.object.content_hash,
                    item.object.source,
                    to_i64(item.candidate),
                    item.box_index.map(to_i64),
                    item.variation.map(to_i64),
                    p[0],
                    p[1],
                    p[2],
                    p[3],
                    p[4],
                    p[5],
                    p[6],
                    to_i64(Shard::owner_of(position, shard.count).index),
                ])
                .map_err(error)?;
        }
    }
    insert_trials_into(&transaction, trials).map_err(|(_, e)| error(e))?;
    transaction.commit().map_err(error)?;
    conn.close().map_err(|(_, e)| error(e))
}

/// Inserts `trials`; on failure, also says which one failed (`None`: preparing failed).
fn insert_trials_into(
    conn: &Connection,
    trials: &[NewTrial],
) -> Result<(), (Option<usize>, rusqlite::Error)> {
    let mut insert = conn
        .prepare_cached(
            "INSERT INTO trials (position, success, object_dz, unstable, failure, runner_error,
                 sim_time_s, wall_time_s, seed, program_version, recorded_at_ms)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
        )
        .map_err(|e| (None, e))?;
    for (index, trial) in trials.iter().enumerate() {
        let o = &trial.outcome;
        insert
            .execute(params![
                to_i64(trial.position),
                o.success,
                nan_to_null(o.object_dz),
                o.unstable,
                o.failure,
                trial.runner_error,
                nan_to_null(o.sim_time_s),
                nan_to_null(o.wall_time_s),
                trial.seed as i64, // the bits of the u64, see the schema
                trial.program_version,
                trial.recorded_at_ms,
            ])
            .map_err(|e| (Some(index), e))?;
    }
    Ok(())
}

/// The columns of a trial row after its position, in the order of `Store::query_trials`.
struct TrialColumns {
    outcome: TrialOutcome,
    runner_error: bool,
    seed: u64,
    program_version: String,
    recorded_at_ms: i64,
}

impl TrialColumns {
    fn into_record(self, item: WorkItem) -> TrialRecord {
        TrialRecord {
            item,
            outcome: self.outcome,
            runner_error: self.runner_error,
            seed: self.seed,
            program_version: self.program_version,
            recorded_at_ms: self.recorded_at_ms,
        }
    }
}

fn read_trial_columns(row: &Row<'_>) -> rusqlite::Result<TrialColumns> {
    Ok(TrialColumns {
        outcome: TrialOutcome {
            success: row.get(1)?,
            object_dz: null_to_nan(row.get(2)?),
            unstable: row.get(3)?,
            failure: row.get(4)?,
            sim_time_s: null_to_nan(row.get(6)?),
            wall_time_s: null_to_nan(row.get(7)?),
        },
        runner_error: row.get(5)?,
        seed: row.get::<_, i64>(8)? as u64,
        program_version: row.get(9)?,
        recorded_at_ms: row.get(10)?,
    })
}

/// Maps SQLite's "this is not a database / it is damaged" errors to [`DbError::Corrupt`], the
/// rest to [`DbError::Sqlite`].
pub(crate) fn classify(path: &Path, source: rusqlite::Error) -> DbError {
    match source.sqlite_error_code() {
        Some(ErrorCode::NotADatabase | ErrorCode::DatabaseCorrupt) => DbError::Corrupt {
            path: path.to_owned(),
            reason: source.to_string(),
        },
        _ => DbError::Sqlite {
            path: path.to_owned(),
            source,
        },
    }
}

fn read_config_table(conn: &Connection, path: &Path) -> Result<BTreeMap<String, String>, DbError> {
    let mut statement = conn
        .prepare("SELECT key, value FROM config")
        .map_err(|e| classify(path, e))?;
    statement
        .query_map([], |row| Ok((row.get(0)?, row.get(1)?)))
        .and_then(|rows| rows.collect())
        .map_err(|e| classify(path, e))
}

/// The `config` table's rows for a [`DbConfig`].
fn config_values(config: &DbConfig) -> Vec<(String, String)> {
    let mut values: Vec<(String, String)> = config
        .bound_fields()
        .iter()
        .map(|f| (f.name.to_owned(), f.value.to_owned()))
        .collect();
    values.push((
        keys::PROGRAM_VERSION.to_owned(),
        config.program_version.clone(),
    ));
    for (key, value) in &config.extra {
        values.push((format!("{}{key}", keys::EXTRA_PREFIX), value.clone()));
    }
    values
}

fn config_from_values(values: &BTreeMap<String, String>, path: &Path) -> Result<DbConfig, DbError> {
    let get = |key: &str| -> Result<String, DbError> {
        values.get(key).cloned().ok_or_else(|| DbError::Corrupt {
            path: path.to_owned(),
            reason: format!("config key {key:?} is missing"),
        })
    };
    let identity = |prefix: &str| -> Result<Identity, DbError> {
        Ok(Identity {
            name: get(&format!("{prefix}.name"))?,
            content_hash: get(&format!("{prefix}.content_hash"))?,
            config: get(&format!("{prefix}.config"))?,
        })
    };
    Ok(DbConfig {
        hand: identity("hand")?,
        planner: identity("planner")?,
        program_version: get(keys::PROGRAM_VERSION)?,
        trial_params: get(keys::TRIAL_PARAMS)?,
        extra: values
            .iter()
            .filter_map(|(key, value)| {
                key.strip_prefix(keys::EXTRA_PREFIX)
                    .map(|k| (k.to_owned(), value.clone()))
            })
            .collect(),
    })
}

/// Reads the work list and checks that it is in canonical order with consistent owners.
fn read_work_list(conn: &Connection, path: &Path, shard: Shard) -> Result<WorkList, DbError> {
    let corrupt = |reason: String| DbError::Corrupt {
        path: path.to_owned(),
        reason,
    };
    let mut statement = conn
        .prepare(
            "SELECT position, object_name, object_hash, object_source, candidate, box_index,
                    variation, x, y, z, qx, qy, qz, qw, shard
             FROM work_items ORDER BY position",
        )
        .map_err(|e| classify(path, e))?;
    let rows = statement
        .query_map([], |row| {
            let index = |i| -> rusqlite::Result<Option<usize>> {
                Ok(row.get::<_, Option<i64>>(i)?.map(|v| v as usize))
            };
            let item = WorkItem {
                object: ObjectId {
                    name: row.get(1)?,
                    content_hash: row.get(2)?,
                    source: row.get(3)?,
                },
                candidate: row.get::<_, i64>(4)? as usize,
                box_index: index(5)?,
                variation: index(6)?,
                pose: [
                    row.get(7)?,
                    row.get(8)?,
                    row.get(9)?,
                    row.get(10)?,
                    row.get(11)?,
                    row.get(12)?,
                    row.get(13)?,
                ],
            };
            Ok((row.get::<_, i64>(0)?, item, row.get::<_, i64>(14)?))
        })
        .map_err(|e| classify(path, e))?;
    let mut items = Vec::new();
    for (expected, row) in rows.enumerate() {
        let (position, item, owner) = row.map_err(|e| classify(path, e))?;
        if position != expected as i64 {
            return Err(corrupt(format!(
                "work item positions are not contiguous: {position} where {expected} was expected"
            )));
        }
        if owner != Shard::owner_of(expected, shard.count).index as i64 {
            return Err(corrupt(format!(
                "work item {position} is marked as owned by shard {owner} of {}",
                shard.count
            )));
        }
        items.push(item);
    }
    let stored = items.clone();
    let list = WorkList::new(items).map_err(|e| corrupt(format!("invalid work list: {e}")))?;
    if let Some((position, _)) = list
        .items()
        .iter()
        .zip(&stored)
        .enumerate()
        .find(|(_, (a, b))| !a.same_work(b))
    {
        return Err(corrupt(format!(
            "work items are not in canonical order (first at position {position})"
        )));
    }
    Ok(list)
}

/// Where a database is written before it is renamed into place.
fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_owned()).unwrap_or_default();
    name.push(format!(".creating-{}", std::process::id()));
    path.with_file_name(name)
}

fn journal_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push("-journal");
    PathBuf::from(name)
}

fn remove_if_exists(path: &Path) -> Result<(), DbError> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(source) => Err(DbError::Io {
            path: path.to_owned(),
            source,
        }),
    }
}

pub(crate) fn now_ms() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_millis() as i64)
        .unwrap_or(0)
}

fn to_i64(value: usize) -> i64 {
    // Work lists and indices are far below 2^63.
    value as i64
}

/// SQLite stores NaN as NULL; the columns that may hold NaN are nullable for it.
fn nan_to_null(value: f64) -> Option<f64> {
    (!value.is_nan()).then_some(value)
}

fn null_to_nan(value: Option<f64>) -> f64 {
    value.unwrap_or(f64::NAN)
}
