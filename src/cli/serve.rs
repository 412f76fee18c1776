//! `safecell serve`: the scenario's cell behind CoppeliaSim's ZeroMQ remote
//! API; the work is in `safecell::remote`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Args, ValueEnum};
use safecell::error::ErrorKind;
use safecell::remote::{self, ControllerMode, ServeOptions};

use super::{Failure, Outcome, Overrides, count, default_out, load};

/// `--controller`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllerArg {
    /// Joints the client sets targets for follow them; safecell's controller commands the others.
    Client,
    /// safecell's own controller commands every joint; the client observes (joint commands are refused).
    Builtin,
}

/// `safecell serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// TCP port (CoppeliaSim's default; 0 picks a free port and prints it).
    #[arg(long, default_value_t = 23000)]
    port: u16,
    /// Address to listen on. The default serves this machine only; another address
    /// (e.g. 0.0.0.0) lets other machines drive the cell, and is said so.
    #[arg(long, default_value = "127.0.0.1")]
    host: String,
    /// Where each run's trace.csv and summary.json are written when the client
    /// stops the simulation [default: out/serve/<scenario file stem>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Who commands the joints.
    #[arg(long, value_enum, default_value = "client")]
    controller: ControllerArg,
    #[command(flatten)]
    overrides: Overrides,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

/// `safecell serve`.
pub fn cmd_serve(args: ServeArgs) -> Outcome {
    let scenario = load(&args.scenario, &args.overrides, "error: ")?;
    let out = args.out.clone().unwrap_or_else(|| default_out(Some("serve"), &args.scenario));
    let options = ServeOptions {
        host: args.host.clone(),
        port: args.port,
        out: out.clone(),
        controller: match args.controller {
            ControllerArg::Client => ControllerMode::Client,
            ControllerArg::Builtin => ControllerMode::Builtin,
        },
    };
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed)).map_err(|e| Failure::Error {
        kind: ErrorKind::Environment,
        remedy: None,
        error: anyhow::anyhow!("cannot catch Ctrl-C: {e}"),
    })?;
    let loopback = matches!(args.host.as_str(), "127.0.0.1" | "localhost" | "::1");
    let quiet = args.quiet;
    let served = remote::serve(&scenario, &options, &stop, &mut |endpoint| {
        // The endpoint always, on stdout: scripts read the port from it.
        println!("listening on {endpoint}");
        if !loopback {
            eprintln!(
                "note: listening on {}, not only on this machine: anyone who reaches this port drives the cell",
                args.host
            );
        }
        if !quiet {
            eprintln!(
                "{}: CoppeliaSim ZeroMQ remote API (protocol 2); runs go to {}/; Ctrl-C stops",
                scenario.name,
                out.display()
            );
        }
    })?;
    if !quiet {
        eprintln!(
            "served {} on {}; {} written to {}/",
            count(served.requests, "request"),
            served.endpoint,
            count(served.runs.len() as u64, "run"),
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
