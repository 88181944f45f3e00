//! The `dim` service and command line: the HTTP API and the web pages beside it, with their
//! start-up and shutdown ([`http`]), and the `serve`, `view`, `worker`, `probe`, `validate`,
//! `characterize`, `simulate`, `compare` and `bench` commands ([`cli`]). `main.rs` only parses the command line and dispatches to `cli`.

pub mod cli;
pub mod http;
pub mod pipeline_choice;
