//! Subcommands of the `safecell` binary that have their own file.

pub mod sweep;
