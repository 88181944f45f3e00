-- Shell simulations become jobs of kind 'simulate': as
-- `../sqlite/20261222000000_simulation_jobs.sql`, where Postgres changes the tables in place.

ALTER TABLE jobs DROP CONSTRAINT jobs_kind_check;
ALTER TABLE jobs ADD CONSTRAINT jobs_kind_check CHECK (kind IN ('plan', 'probe', 'finish', 'simulate'));

ALTER TABLE simulations ADD COLUMN job_id BIGINT UNIQUE REFERENCES jobs (id) ON DELETE CASCADE;

CREATE TEMP TABLE numbered_simulations AS
SELECT id, ROW_NUMBER() OVER (PARTITION BY material_id ORDER BY created_at, id) - 1 AS seq FROM simulations;

INSERT INTO jobs (material_id, kind, stage, seq, payload, state, attempts, max_attempts, available_at,
                  lease_owner, lease_token, lease_expires_at, last_error)
SELECT s.material_id, 'simulate', 0, n.seq, s.scenario, s.state, s.attempts, s.max_attempts, s.available_at,
       s.lease_owner, s.lease_token, s.lease_expires_at, s.last_error
FROM simulations s JOIN numbered_simulations n ON n.id = s.id;

UPDATE simulations s SET job_id = j.id
FROM numbered_simulations n, jobs j
WHERE n.id = s.id AND j.material_id = s.material_id AND j.kind = 'simulate' AND j.stage = 0 AND j.seq = n.seq;

DROP TABLE numbered_simulations;

ALTER TABLE simulations ALTER COLUMN job_id SET NOT NULL;
DROP INDEX simulations_queued;
DROP INDEX simulations_leases;
ALTER TABLE simulations
    DROP COLUMN state,
    DROP COLUMN attempts,
    DROP COLUMN max_attempts,
    DROP COLUMN available_at,
    DROP COLUMN lease_owner,
    DROP COLUMN lease_token,
    DROP COLUMN lease_expires_at,
    DROP COLUMN last_error;
CREATE INDEX simulations_by_creation ON simulations (created_at);
