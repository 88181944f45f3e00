//! What differs between the two queue backends, SQLite and PostgreSQL, in one place: how a
//! write transaction begins and which commits wait for the disk, how a claim keeps
//! concurrent claimers off its candidate row, how a material's name is read from its JSON
//! spec, how idle workers are told of new work, and which migrations build the tables. Every
//! other statement of the queue is the same text on both (`$n` parameters, `ON CONFLICT`,
//! `RETURNING`, times as BIGINT milliseconds).

/// The database behind a queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// An embedded file (the default).
    Sqlite,
    /// A shared server that workers on many machines use.
    Postgres,
}

/// The statements whose text depends on the backend.
#[derive(Debug)]
pub(crate) struct Dialect {
    /// Opens a write transaction. SQLite: take the write lock up front (waiting for it with
    /// the busy timeout) instead of failing a lock upgrade half way. Postgres: rows are locked
    /// as they are written.
    pub begin_write: &'static str,
    /// Opens a write transaction whose commit is on disk before it returns: for what a client
    /// is told is stored (a submission, a cancellation, a deletion). SQLite: as
    /// [`Dialect::begin_write`] (every commit is as durable as `synchronous = NORMAL` makes
    /// it). Postgres: overrides, for this transaction, the asynchronous commit every
    /// connection is opened with (`db::POSTGRES_SETTINGS`).
    pub begin_durable: &'static str,
    /// Locks material `$1` for the rest of the transaction, so that the transactions ending
    /// its jobs take turns: each must see the others' finished jobs to make a stage transition
    /// exactly once. SQLite: nothing to do, its write lock is taken at `BEGIN`. Postgres: a row
    /// lock (under READ COMMITTED, two completions of a stage's last probes would otherwise each
    /// see the other's probe still running, and neither would plan the next stage).
    pub lock_material: Option<&'static str>,
    /// See [`reclaim_expired!`].
    pub reclaim_expired: &'static str,
    /// See [`claim_queued!`]: every kind of job.
    pub claim_queued: &'static str,
    /// See [`claim_queued!`]: simulate jobs only.
    pub claim_queued_simulation: &'static str,
    /// The columns `queue::materials` reads of material `$1`.
    pub material_by_id: &'static str,
    /// The same of the newest `$1` materials, newest first.
    pub newest_materials: &'static str,
    /// Tells idle workers that work may have become claimable, sent inside the transaction
    /// that queued it so that it is delivered only if that commits. Postgres: `NOTIFY` on
    /// [`WORK_CHANNEL`], which every worker pool listens on. SQLite: nothing; idle workers poll.
    pub announce_work: Option<&'static str>,
}

/// The channel name, as a literal for [`WORK_CHANNEL`] and the `NOTIFY` statement.
macro_rules! work_channel {
    () => {
        "dim_work"
    };
}

/// The Postgres channel that announces claimable work (see [`Dialect::announce_work`]).
pub(crate) const WORK_CHANNEL: &str = work_channel!();

/// The claimed job's material status, returned with the claim so that a claim is one statement.
macro_rules! material_status {
    () => {
        "(SELECT status FROM materials WHERE materials.id = jobs.material_id) AS material_status"
    };
}

/// Reclaims the job whose lease expired first, of material `$5` only when `$5` is not NULL,
/// counting a lost lease (not an attempt). `$lock` keeps concurrent claimers off the
/// candidate row (Postgres); the outer conditions re-check the row either way.
macro_rules! reclaim_expired {
    ($lock:literal) => {
        concat!(
            "UPDATE jobs SET lease_owner = $1, lease_token = $2, lease_expires_at = $3, \
             lost_leases = lost_leases + 1 \
             WHERE id = (SELECT id FROM jobs WHERE state = 'running' AND lease_expires_at <= $4 \
                         AND lost_leases < max_lost_leases AND ($5 IS NULL OR material_id = $5) \
                         ORDER BY lease_expires_at LIMIT 1 ",
            $lock,
            ") AND state = 'running' AND lease_expires_at <= $4 \
             RETURNING id, material_id, kind, stage, payload, attempts, lost_leases, ",
            material_status!()
        )
    };
}

/// Claims the oldest ready queued job (of material `$5` only, when `$5` is not NULL), of the
/// kinds `$kinds` allows (a condition on `kind`, or nothing for every kind).
macro_rules! claim_queued {
    ($lock:literal, $kinds:literal) => {
        concat!(
            "UPDATE jobs SET state = 'running', lease_owner = $1, lease_token = $2, \
             lease_expires_at = $3, attempts = attempts + 1 \
             WHERE id = (SELECT id FROM jobs WHERE state = 'queued' AND available_at <= $4 \
                         AND ($5 IS NULL OR material_id = $5) ",
            $kinds,
            " ORDER BY id LIMIT 1 ",
            $lock,
            ") AND state = 'queued' \
             RETURNING id, material_id, kind, stage, payload, attempts, lost_leases, ",
            material_status!()
        )
    };
}

/// A material's columns with `name`, the spec's `name` when it is a string (specs of other
/// pipelines may have none), given as `$name` in the backend's JSON functions.
macro_rules! select_materials {
    ($name:literal, $rest:literal) => {
        concat!(
            "SELECT id, status, stage, error, sampling, created_at, updated_at, ",
            $name,
            " AS name FROM materials ",
            $rest
        )
    };
}

pub(crate) const SQLITE: Dialect = Dialect {
    begin_write: "BEGIN IMMEDIATE",
    begin_durable: "BEGIN IMMEDIATE",
    lock_material: None,
    // SQLite has one writer at a time: nothing to skip.
    reclaim_expired: reclaim_expired!(""),
    claim_queued: claim_queued!("", ""),
    claim_queued_simulation: claim_queued!("", "AND kind = 'simulate'"),
    material_by_id: select_materials!(
        "CASE json_type(spec, '$.name') WHEN 'text' THEN json_extract(spec, '$.name') END",
        "WHERE id = $1"
    ),
    newest_materials: select_materials!(
        "CASE json_type(spec, '$.name') WHEN 'text' THEN json_extract(spec, '$.name') END",
        "ORDER BY created_at DESC, id LIMIT $1"
    ),
    announce_work: None,
};

pub(crate) const POSTGRES: Dialect = Dialect {
    begin_write: "BEGIN",
    begin_durable: "BEGIN; SET LOCAL synchronous_commit = on",
    lock_material: Some("SELECT id FROM materials WHERE id = $1 FOR UPDATE"),
    // Concurrent claimers skip the rows another claim has locked instead of queueing behind it.
    reclaim_expired: reclaim_expired!("FOR UPDATE SKIP LOCKED"),
    claim_queued: claim_queued!("FOR UPDATE SKIP LOCKED", ""),
    claim_queued_simulation: claim_queued!("FOR UPDATE SKIP LOCKED", "AND kind = 'simulate'"),
    material_by_id: select_materials!(
        "CASE jsonb_typeof(spec::jsonb -> 'name') WHEN 'string' THEN spec::jsonb ->> 'name' END",
        "WHERE id = $1"
    ),
    newest_materials: select_materials!(
        "CASE jsonb_typeof(spec::jsonb -> 'name') WHEN 'string' THEN spec::jsonb ->> 'name' END",
        "ORDER BY created_at DESC, id LIMIT $1"
    ),
    announce_work: Some(concat!("NOTIFY ", work_channel!())),
};

impl Backend {
    pub(crate) fn dialect(self) -> &'static Dialect {
        match self {
            Self::Sqlite => &SQLITE,
            Self::Postgres => &POSTGRES,
        }
    }

    /// The backend's name in log lines and benchmark figures.
    pub fn name(self) -> &'static str {
        match self {
            Self::Sqlite => "SQLite",
            Self::Postgres => "PostgreSQL",
        }
    }
}
