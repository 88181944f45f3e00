-- Macro-scale shell simulations run through the queue (`POST /v1/simulations`).
--
-- A simulation is one job without stages, so it carries its own lease columns instead of rows
-- in `jobs` (whose stage machinery belongs to materials). Same conventions as the first
-- migration: times in ms since the Unix epoch, `BLOB` is `BYTEA` on Postgres.

CREATE TABLE simulations (
    -- 32 hex digits of SHA-256 over the canonical scenario JSON: identical submissions get
    -- the same id.
    id                TEXT    PRIMARY KEY,
    scenario          TEXT    NOT NULL,
    -- The characterized material whose boundaries the scenario uses; deleting the material
    -- deletes its simulations.
    material_id       TEXT    NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    state             TEXT    NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed')),
    attempts          BIGINT  NOT NULL DEFAULT 0,
    max_attempts      BIGINT  NOT NULL,
    available_at      BIGINT  NOT NULL,
    lease_owner       TEXT,
    lease_token       TEXT,
    lease_expires_at  BIGINT,
    -- The last attempt's error; kept when the simulation failed for good.
    last_error        TEXT,
    -- The run's figures (JSON) once done.
    report            TEXT,
    created_at        BIGINT  NOT NULL,
    updated_at        BIGINT  NOT NULL
);

CREATE INDEX simulations_queued ON simulations (state, created_at);
CREATE INDEX simulations_leases ON simulations (state, lease_expires_at);

CREATE TABLE simulation_files (
    simulation_id  TEXT  NOT NULL REFERENCES simulations (id) ON DELETE CASCADE,
    -- final.obj, and frame_NNNN.obj per time step of a dynamic run.
    name           TEXT  NOT NULL,
    content_type   TEXT  NOT NULL,
    body           BLOB  NOT NULL,
    PRIMARY KEY (simulation_id, name)
);
