//! The `dim` service and command line: the HTTP API (`api`), and the `serve`, `worker`,
//! `probe`, `validate`, `characterize`, `simulate`, `compare` and `bench` commands.
//! `main.rs` only parses the command line and dispatches here.

pub mod api;
pub mod bench;
mod bench_native;
mod bench_shell;
pub mod characterize;
pub mod compare;
pub mod material_file;
pub mod pipeline_choice;
pub mod probe;
pub mod runtime;
pub mod serve;
pub mod shutdown;
pub mod simulate;
pub mod validate;
pub mod worker_command;
