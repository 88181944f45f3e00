-- Shell simulations on PostgreSQL: as `../sqlite/20261213000000_simulations.sql`, in Postgres
-- types.

CREATE TABLE simulations (
    id                TEXT    PRIMARY KEY,
    scenario          TEXT    NOT NULL,
    material_id       TEXT    NOT NULL REFERENCES materials (id) ON DELETE CASCADE,
    state             TEXT    NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed')),
    attempts          BIGINT  NOT NULL DEFAULT 0,
    max_attempts      BIGINT  NOT NULL,
    available_at      BIGINT  NOT NULL,
    lease_owner       TEXT,
    lease_token       TEXT,
    lease_expires_at  BIGINT,
    last_error        TEXT,
    report            TEXT,
    created_at        BIGINT  NOT NULL,
    updated_at        BIGINT  NOT NULL
);

CREATE INDEX simulations_queued ON simulations (state, created_at);
CREATE INDEX simulations_leases ON simulations (state, lease_expires_at);

CREATE TABLE simulation_files (
    simulation_id  TEXT   NOT NULL REFERENCES simulations (id) ON DELETE CASCADE,
    name           TEXT   NOT NULL,
    content_type   TEXT   NOT NULL,
    body           BYTEA  NOT NULL,
    PRIMARY KEY (simulation_id, name)
);
