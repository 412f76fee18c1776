//! Subcommands of the `safecell` binary that have their own file.

pub mod kin;
pub mod sweep;
pub mod view;
