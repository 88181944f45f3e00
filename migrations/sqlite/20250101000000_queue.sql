-- The characterization queue: materials, their jobs (plan, probe, finish), probe results and
-- finished artifacts (boundary meshes, limits, plots).
--
-- Written to run on SQLite and on Postgres alike. Where Postgres differs:
--   * `jobs.id INTEGER PRIMARY KEY` is SQLite's rowid alias; on Postgres use
--     `BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY`.
--   * `artifacts.body BLOB` is `BYTEA` on Postgres.
-- Times are milliseconds since the Unix epoch (BIGINT), computed by the caller, so that no
-- database-specific clock function is needed.

CREATE TABLE materials (
    -- 32 hex digits of SHA-256 over the canonical spec and sampling JSON: identical
    -- submissions get the same id.
    id          TEXT    PRIMARY KEY,
    spec        TEXT    NOT NULL,
    sampling    TEXT    NOT NULL,
    status      TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    -- The stage being worked on (0, 1, ...).
    stage       BIGINT  NOT NULL DEFAULT 0,
    error       TEXT,
    created_at  BIGINT  NOT NULL,
    updated_at  BIGINT  NOT NULL
);

CREATE INDEX materials_by_creation ON materials (created_at);

CREATE TABLE jobs (
    id                INTEGER PRIMARY KEY,
    material_id       TEXT    NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    -- 'plan' asks the pipeline for the probes of `stage`; 'probe' runs one probe;
    -- 'finish' builds the artifacts.
    kind              TEXT    NOT NULL CHECK (kind IN ('plan', 'probe', 'finish')),
    stage             BIGINT  NOT NULL,
    seq               BIGINT  NOT NULL,
    payload           TEXT    NOT NULL,
    state             TEXT    NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed')),
    -- Number of claims so far (a released lease gives its claim back).
    attempts          BIGINT  NOT NULL DEFAULT 0,
    max_attempts      BIGINT  NOT NULL,
    -- A queued job is not claimed before this time (retry backoff).
    available_at      BIGINT  NOT NULL,
    lease_owner       TEXT,
    lease_token       TEXT,
    lease_expires_at  BIGINT,
    last_error        TEXT,
    -- Makes every stage transition happen at most once: a second insert of the same
    -- plan/finish job or probe is ignored (`ON CONFLICT DO NOTHING`).
    UNIQUE (material_id, kind, stage, seq)
);

-- Claiming: the oldest ready queued job, and the oldest expired lease.
CREATE INDEX jobs_queued ON jobs (state, id);
CREATE INDEX jobs_leases ON jobs (state, lease_expires_at);

CREATE TABLE results (
    -- One result per probe job: writes are idempotent (`ON CONFLICT (job_id) DO NOTHING`).
    job_id      BIGINT  PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    material_id TEXT    NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    outcome     TEXT    NOT NULL CHECK (outcome IN ('ok', 'error')),
    -- The result JSON when 'ok', the error message when 'error'.
    body        TEXT    NOT NULL,
    created_at  BIGINT  NOT NULL
);

CREATE INDEX results_by_material ON results (material_id);

CREATE TABLE artifacts (
    material_id  TEXT   NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    -- stretch.obj, stretch.ply, stretch.json, bend.obj, bend.ply, bend.json, limits.json, limits.svg
    name         TEXT   NOT NULL,
    content_type TEXT   NOT NULL,
    body         BLOB   NOT NULL,
    PRIMARY KEY (material_id, name)
);
