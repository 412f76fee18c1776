//! `safecell view`: the interactive window (cargo feature `viewer`).

use std::path::PathBuf;
#[cfg(feature = "viewer")]
use std::process::ExitCode;

use clap::Args;

use super::{Outcome, Overrides};

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Close the window after this many displayed frames (for scripts and tests).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    exit_after_frames: Option<u64>,
    /// After --exit-after-frames, write the window to FILE.png and the 3-D view alone to FILE_3d.png.
    #[arg(long, value_name = "FILE.png", requires = "exit_after_frames", value_parser = crate::cli::parse_png_path)]
    screenshot: Option<PathBuf>,
    /// Where the screenshot key writes.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Window size in logical pixels.
    #[arg(long, value_name = "WxH", default_value = "1280x800", value_parser = parse_size)]
    size: (u32, u32),
    /// Graphics backend [default: render.backend, then WGPU_BACKEND, then auto].
    #[arg(long, value_enum)]
    backend: Option<super::BackendArg>,
    #[command(flatten)]
    overrides: Overrides,
}

fn parse_size(s: &str) -> std::result::Result<(u32, u32), String> {
    let err = || format!("\"{s}\" is not a size like 1280x800");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(err)?;
    let (w, h): (u32, u32) = (w.trim().parse().map_err(|_| err())?, h.trim().parse().map_err(|_| err())?);
    if !(320..=8192).contains(&w) || !(240..=8192).contains(&h) {
        return Err(format!("{w}x{h}: the window must be 320x240 to 8192x8192"));
    }
    Ok((w, h))
}

/// `safecell view`.
#[cfg(feature = "viewer")]
pub fn cmd_view(args: ViewArgs) -> Outcome {
    use safecell::viewer::{self, ViewOptions};
    let scenario = super::load(&args.scenario, &args.overrides, "error: ")?;
    let options = ViewOptions {
        backend: safecell::recording::spec::backend(args.backend.map(Into::into), scenario.render.backend),
        exit_after_frames: args.exit_after_frames,
        screenshot: args.screenshot,
        out_dir: args.out,
        size: args.size,
    };
    let outcome = viewer::run(scenario, options)?;
    eprintln!("renderer: {}", outcome.adapter);
    for p in &outcome.screenshots {
        println!("wrote {}", p.display());
    }
    eprintln!("{} frames, t = {:.2} s", outcome.frames, outcome.time);
    Ok(ExitCode::SUCCESS)
}

/// `safecell view` in a build without the viewer.
#[cfg(not(feature = "viewer"))]
pub fn cmd_view(_args: ViewArgs) -> Outcome {
    Err(super::Failure::Error {
        kind: safecell::error::ErrorKind::Environment,
        remedy: None,
        error: anyhow::anyhow!(
            "this safecell was built without the viewer (cargo feature `viewer`); rebuild with \
             `cargo build --release` (the feature is on by default), or use `safecell run` for frames and video"
        ),
    })
}
