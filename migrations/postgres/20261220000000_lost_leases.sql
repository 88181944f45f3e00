-- A lost lease (its worker died or stopped renewing it) is not a failed attempt of the job: it
-- is counted apart, against its own budget, so that crashing workers do not turn healthy probes
-- into failures. A job whose leases are lost `max_lost_leases` times fails its material, which a
-- resubmission resumes.
ALTER TABLE jobs ADD COLUMN lost_leases BIGINT NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN max_lost_leases BIGINT NOT NULL DEFAULT 10;
