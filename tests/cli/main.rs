//! The `safecell` command line as a user drives it: usage, exit statuses
//! by kind for every subcommand, sweeps and their merge, plots, the report
//! and the paper's figures, the remote API on the wire.

#[path = "../common/mod.rs"]
mod common;

mod cli;
mod exit_status;
mod falsify;
mod paper;
mod parquet;
mod plots;
mod report;
mod sensed;
mod serve;
mod sweep;
