//! Rendering: frames against goldens on the software drivers, the render
//! commands' inputs and outputs, and the viewer (headless, and in a window
//! under Xvfb where it exists).

#[path = "../common/mod.rs"]
mod common;

mod render_cli;
mod snapshots;
mod viewer;
