//! Job queue and worker pool.
