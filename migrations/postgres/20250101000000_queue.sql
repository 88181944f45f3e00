-- The characterization queue on PostgreSQL: the same tables, columns and keys as
-- `../sqlite/20250101000000_queue.sql` (see there for what each one means), in Postgres types.
-- Times are milliseconds since the Unix epoch (BIGINT), computed by the caller.

CREATE TABLE materials (
    id          TEXT    PRIMARY KEY,
    spec        TEXT    NOT NULL,
    sampling    TEXT    NOT NULL,
    status      TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    stage       BIGINT  NOT NULL DEFAULT 0,
    error       TEXT,
    created_at  BIGINT  NOT NULL,
    updated_at  BIGINT  NOT NULL
);

CREATE INDEX materials_by_creation ON materials (created_at);

CREATE TABLE jobs (
    id                BIGINT  GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
    material_id       TEXT    NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    kind              TEXT    NOT NULL CHECK (kind IN ('plan', 'probe', 'finish')),
    stage             BIGINT  NOT NULL,
    seq               BIGINT  NOT NULL,
    payload           TEXT    NOT NULL,
    state             TEXT    NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed')),
    attempts          BIGINT  NOT NULL DEFAULT 0,
    max_attempts      BIGINT  NOT NULL,
    available_at      BIGINT  NOT NULL,
    lease_owner       TEXT,
    lease_token       TEXT,
    lease_expires_at  BIGINT,
    last_error        TEXT,
    UNIQUE (material_id, kind, stage, seq)
);

CREATE INDEX jobs_queued ON jobs (state, id);
CREATE INDEX jobs_leases ON jobs (state, lease_expires_at);

CREATE TABLE results (
    job_id      BIGINT  PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    material_id TEXT    NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    outcome     TEXT    NOT NULL CHECK (outcome IN ('ok', 'error')),
    body        TEXT    NOT NULL,
    created_at  BIGINT  NOT NULL
);

CREATE INDEX results_by_material ON results (material_id);

CREATE TABLE artifacts (
    material_id  TEXT   NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    name         TEXT   NOT NULL,
    content_type TEXT   NOT NULL,
    body         BYTEA  NOT NULL,
    PRIMARY KEY (material_id, name)
);
