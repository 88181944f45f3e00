-- no-transaction
-- Shell simulations become jobs of kind 'simulate', so that every kind of work has one lease
-- lifecycle (claims, heartbeats, lost leases, retries, final failure with the error kept). A
-- simulation keeps its record (scenario, report, files) and points at its job, whose state,
-- attempts and last error are the simulation's.
--
-- SQLite cannot widen a CHECK constraint or drop constrained columns in place, so `jobs` and
-- `simulations` are rebuilt (the procedure of SQLite's "ALTER TABLE" documentation, §7):
-- foreign keys off, so that dropping the old tables cascades into nothing, and all of it in
-- one transaction that takes the write lock first.

PRAGMA foreign_keys = OFF;

BEGIN IMMEDIATE;

CREATE TABLE jobs_rebuilt (
    id                INTEGER PRIMARY KEY,
    material_id       TEXT    NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    -- 'plan' asks the pipeline for the probes of `stage`; 'probe' runs one probe; 'finish'
    -- builds the artifacts; 'simulate' runs a shell simulation over the (done) material's
    -- boundaries (stage 0, `seq` numbering the material's simulations, the scenario as payload).
    kind              TEXT    NOT NULL CHECK (kind IN ('plan', 'probe', 'finish', 'simulate')),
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
    lost_leases       BIGINT  NOT NULL DEFAULT 0,
    max_lost_leases   BIGINT  NOT NULL DEFAULT 10,
    UNIQUE (material_id, kind, stage, seq)
);

INSERT INTO jobs_rebuilt (id, material_id, kind, stage, seq, payload, state, attempts, max_attempts, available_at,
                          lease_owner, lease_token, lease_expires_at, last_error, lost_leases, max_lost_leases)
SELECT id, material_id, kind, stage, seq, payload, state, attempts, max_attempts, available_at,
       lease_owner, lease_token, lease_expires_at, last_error, lost_leases, max_lost_leases
FROM jobs;

-- Each existing simulation's job, numbered per material in submission order.
CREATE TEMP TABLE numbered_simulations AS
SELECT id, ROW_NUMBER() OVER (PARTITION BY material_id ORDER BY created_at, id) - 1 AS seq FROM simulations;

INSERT INTO jobs_rebuilt (material_id, kind, stage, seq, payload, state, attempts, max_attempts, available_at,
                          lease_owner, lease_token, lease_expires_at, last_error)
SELECT s.material_id, 'simulate', 0, n.seq, s.scenario, s.state, s.attempts, s.max_attempts, s.available_at,
       s.lease_owner, s.lease_token, s.lease_expires_at, s.last_error
FROM simulations s JOIN numbered_simulations n ON n.id = s.id;

CREATE TABLE simulations_rebuilt (
    -- 32 hex digits of SHA-256 over the canonical scenario JSON: identical submissions get
    -- the same id.
    id          TEXT    PRIMARY KEY,
    scenario    TEXT    NOT NULL,
    -- The characterized material whose boundaries the scenario uses; deleting the material
    -- deletes its simulations.
    material_id TEXT    NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    -- The job that runs it: its state, attempts and last error are the simulation's.
    job_id      BIGINT  NOT NULL UNIQUE REFERENCES jobs (id) ON DELETE CASCADE,
    -- The run's figures (JSON) once done.
    report      TEXT,
    created_at  BIGINT  NOT NULL,
    -- When the simulation last ended an attempt (created_at until then).
    updated_at  BIGINT  NOT NULL
);

INSERT INTO simulations_rebuilt (id, scenario, material_id, job_id, report, created_at, updated_at)
SELECT s.id, s.scenario, s.material_id, j.id, s.report, s.created_at, s.updated_at
FROM simulations s
JOIN numbered_simulations n ON n.id = s.id
JOIN jobs_rebuilt j ON j.material_id = s.material_id AND j.kind = 'simulate' AND j.stage = 0 AND j.seq = n.seq;

DROP TABLE numbered_simulations;
DROP TABLE simulations;
DROP TABLE jobs;
ALTER TABLE jobs_rebuilt RENAME TO jobs;
ALTER TABLE simulations_rebuilt RENAME TO simulations;

CREATE INDEX jobs_queued ON jobs (state, id);
CREATE INDEX jobs_leases ON jobs (state, lease_expires_at);
CREATE INDEX jobs_by_stage_state ON jobs (material_id, kind, stage, state);
CREATE INDEX simulations_by_creation ON simulations (created_at);

COMMIT;

PRAGMA foreign_keys = ON;
