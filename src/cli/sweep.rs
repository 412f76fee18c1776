//! `safecell sweep`, `merge` and `compare`: argument parsing, the progress
//! bar and printing; the work is in `safecell::sweep`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use safecell::control::StrategyKind;
use safecell::sweep::{self, ExecuteOptions, Shard, SweepConfig, SweepPlan, Vary, Written};

use super::{Failure, Outcome, Progress, count, default_out};

/// Arguments shared by `sweep` and `compare`.
#[derive(Args, Debug)]
pub struct RunsArgs {
    /// Runs per combination (each with its own co-worker behaviour).
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = super::parse_count)]
    runs: u64,
    /// Seed of the co-worker behaviours: run r uses a seed derived from (SEED, r).
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..=1024))]
    jobs: Option<u16>,
    /// Run only shard I of N (0-based: 0/4 .. 3/4); combine the shards with `safecell merge`.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    shard: Option<Shard>,
    /// Override a scenario key for every run, e.g. --set sim.duration=60 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = super::parse_set)]
    set: Vec<String>,
    /// Resolve package://NAME/ in the robot's URDF to DIR (repeatable).
    #[arg(long = "package-path", value_name = "NAME=DIR", value_parser = super::parse_package_path)]
    package_path: Vec<(String, PathBuf)>,
    /// Print nothing but errors and the final table.
    #[arg(long, short)]
    quiet: bool,
    /// Continue an interrupted sweep in the output folder: run only the runs its journal
    /// (results.partial.csv) lacks. Needs the same scenario and arguments.
    #[arg(long)]
    resume: bool,
}

/// `safecell sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Vary a key: KEY=START:STOP:STEP or KEY=A,B,C (repeatable: every combination runs).
    #[arg(long, value_name = "KEY=SPEC", value_parser = parse_vary)]
    vary: Vec<Vary>,
    #[command(flatten)]
    runs: RunsArgs,
    /// Output directory [default: out/sweep/<scenario file stem>]. One sweep writes to a folder at
    /// a time: another one started on it stops at once (it holds DIR/sweep.lock).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// `safecell compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Strategies to compare, comma-separated.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        value_parser = parse_strategy,
        default_value = "paper,multi_point,ssm_scaling,predictive"
    )]
    strategies: Vec<StrategyKind>,
    #[command(flatten)]
    runs: RunsArgs,
    /// Output directory [default: out/compare/<scenario file stem>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// `safecell merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Shard folders written by `safecell sweep --shard I/N` (or `compare --shard I/N`).
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Output directory for the merged results.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// clap names the option and the value itself: pass on the reason only.
fn reason(e: sweep::SweepError) -> String {
    match e {
        sweep::SweepError::Vary { reason, .. } | sweep::SweepError::Shard { reason, .. } => reason,
        other => other.to_string(),
    }
}

fn parse_vary(s: &str) -> std::result::Result<Vary, String> {
    s.parse::<Vary>().map_err(reason)
}

fn parse_shard(s: &str) -> std::result::Result<Shard, String> {
    s.parse::<Shard>().map_err(reason)
}

fn parse_strategy(s: &str) -> std::result::Result<StrategyKind, String> {
    StrategyKind::from_name(s.trim()).ok_or_else(|| {
        let names: Vec<&str> = StrategyKind::ALL.iter().map(|k| k.name()).collect();
        format!("unknown strategy \"{s}\": expected one of {}", names.join(", "))
    })
}

fn config(scenario: PathBuf, vary: Vec<Vary>, a: &RunsArgs) -> SweepConfig {
    SweepConfig {
        scenario,
        overrides: a.set.clone(),
        packages: a.package_path.clone(),
        runs: a.runs,
        seed: a.seed,
        vary,
        jobs: a.jobs.map_or(0, usize::from),
        shard: a.shard.unwrap_or(Shard::ALL),
    }
}

/// Run a plan into `out` with a progress bar over runs; print where the
/// files went.
fn execute(plan: &SweepPlan, out: &std::path::Path, args: &RunsArgs, comparison: bool) -> Result<Written, Failure> {
    let quiet = args.quiet;
    for note in plan.robot_notes() {
        eprintln!("note: {note}");
    }
    let meta = plan.meta();
    let episodes = meta.episodes;
    if !quiet {
        let shard = if meta.shard_count > 1 {
            format!(" (shard {}/{} of {})", meta.shards[0], meta.shard_count, meta.episodes_total)
        } else {
            String::new()
        };
        let combos = meta.durations_s.len();
        eprintln!(
            "{}: {}{shard}: {} x {} of {} s",
            meta.scenario_name,
            count(episodes, "run"),
            count(combos as u64, "combination"),
            count(meta.runs, "run"),
            meta.durations_s.first().copied().unwrap_or(0.0)
        );
        let fixed = meta.random_motion.iter().filter(|r| !**r).count();
        if fixed > 0 && meta.runs > 1 {
            let (which, each) = if combos == 1 {
                (String::new(), "")
            } else {
                (format!(" in {fixed} of {combos} combinations"), " of each")
            };
            eprintln!("note: the co-worker's motion is not random{which}: the {} runs{each} are identical", meta.runs);
        }
    }
    let mut progress = Progress::new(episodes, !quiet, "[{bar:30}] {pos}/{len} runs  {per_sec}  ETA {eta}");
    progress.show_now();
    let bar = progress.bar().clone();
    let options = ExecuteOptions { resume: args.resume, comparison };
    let done = plan.execute(
        out,
        options,
        &mut |resumed| {
            if resumed > 0 && !quiet {
                progress.note(&format!("resuming: {resumed} of {episodes} runs were finished before"));
            }
            bar.set_position(resumed);
            bar.reset_eta();
        },
        &|| bar.inc(1),
    );
    progress.finish();
    let done = done?;
    if !quiet {
        let timing = if done.ran == 0 {
            "nothing left to run".to_string()
        } else {
            // Short sweeps in ms, so the setup's share is seen.
            let secs = |s: f64| if s < 10.0 { format!("{s:.3} s") } else { format!("{s:.1} s") };
            format!(
                "{} runs in {} ({:.2} runs/s; {} of it simulating)",
                done.ran,
                secs(done.seconds),
                done.ran as f64 / done.seconds.max(1e-9),
                secs(done.simulation_s)
            )
        };
        let w = &done.written;
        eprintln!("{timing}; wrote {}, {} and {} plots", w.results.display(), w.summary.display(), w.plots.len() / 2);
    }
    Ok(done.written)
}

/// `safecell sweep`.
pub fn cmd_sweep(args: SweepArgs) -> Outcome {
    for (i, v) in args.vary.iter().enumerate() {
        if args.vary[..i].iter().any(|w| w.key == v.key) {
            return Err(Failure::usage(format!("--vary {v}: {} is already varied by another --vary", v.key)));
        }
    }
    let out = args.out.clone().unwrap_or_else(|| default_out(Some("sweep"), &args.scenario));
    let plan = SweepPlan::new(config(args.scenario, args.vary, &args.runs))?;
    let written = execute(&plan, &out, &args.runs, false)?;
    println!("{}", sweep::table_markdown(&written.summary_data));
    Ok(ExitCode::SUCCESS)
}

/// `safecell compare`.
pub fn cmd_compare(args: CompareArgs) -> Outcome {
    let out = args.out.clone().unwrap_or_else(|| default_out(Some("compare"), &args.scenario));
    let mut names: Vec<&str> = Vec::new();
    for s in &args.strategies {
        if names.contains(&s.name()) {
            return Err(Failure::usage(format!("--strategies: \"{}\" is listed twice", s.name())));
        }
        names.push(s.name());
    }
    let vary = Vary { key: "controller.strategy".into(), values: names.iter().map(|s| s.to_string()).collect() };
    if args.runs.set.iter().any(|s| s.trim_start().starts_with("controller.strategy")) {
        return Err(Failure::usage("--set controller.strategy: compare sets the strategy itself; use --strategies"));
    }
    let plan = SweepPlan::new(config(args.scenario, vec![vary], &args.runs))?;
    let written = execute(&plan, &out, &args.runs, true)?;
    println!("{}", sweep::table_markdown(&written.summary_data));
    match (&written.compare, args.runs.shard.filter(|s| *s != Shard::ALL)) {
        (Some(md), _) if !args.runs.quiet => eprintln!("wrote {}", md.display()),
        // A shard's rows are not the comparison: `merge` writes it once
        // all shards are in.
        (None, Some(s)) if !args.runs.quiet => eprintln!(
            "shard {}/{}: no compare.md here; `safecell merge` writes it once all {} shards are in",
            s.index, s.count, s.count
        ),
        _ => {}
    }
    Ok(ExitCode::SUCCESS)
}

/// `safecell merge`.
pub fn cmd_merge(args: MergeArgs) -> Outcome {
    let written = sweep::merge(&args.dirs, &args.out)?;
    eprintln!(
        "merged {} ({}) into {}",
        count(args.dirs.len() as u64, "shard folder"),
        count(written.summary_data.episodes, "run"),
        args.out.display()
    );
    println!("{}", sweep::table_markdown(&written.summary_data));
    if let Some(md) = &written.compare {
        eprintln!("wrote {}", md.display());
    }
    Ok(ExitCode::SUCCESS)
}
