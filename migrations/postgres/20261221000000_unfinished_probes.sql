-- Every completion of a probe asks whether its stage still has unfinished probes (the stage
-- transition); without this index that question scans all of the stage's probe jobs, which
-- makes a stage of n probes cost O(n²).
CREATE INDEX jobs_by_stage_state ON jobs (material_id, kind, stage, state);
