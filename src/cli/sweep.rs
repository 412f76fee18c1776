//! `safecell sweep`, `merge` and `compare`: argument parsing, the progress
//! bar and printing; the work is in `safecell::sweep`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use safecell::scenario::schema::StrategyKind;
use safecell::sweep::{self, Shard, SweepConfig, SweepPlan, Vary, Written};

use crate::cli::{UsageError, count};

/// Arguments shared by `sweep` and `compare`.
#[derive(Args, Debug)]
pub struct RunsArgs {
    /// Runs per combination (each with its own co-worker behaviour).
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = crate::cli::parse_count)]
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
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::cli::parse_set)]
    set: Vec<String>,
    /// Resolve package://NAME/ in the robot's URDF to DIR (repeatable).
    #[arg(long = "package-path", value_name = "NAME=DIR", value_parser = crate::cli::parse_package_path)]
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
    StrategyKind::ALL.into_iter().find(|k| k.name() == s.trim()).ok_or_else(|| {
        let names: Vec<&str> = StrategyKind::ALL.iter().map(|k| k.name()).collect();
        format!("unknown strategy \"{s}\": expected one of {}", names.join(", "))
    })
}

fn default_out(kind: &str, scenario: &Path) -> PathBuf {
    let stem = scenario.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
    PathBuf::from("out").join(kind).join(stem)
}

fn config(scenario: PathBuf, vary: Vec<Vary>, a: &RunsArgs) -> Result<SweepConfig> {
    Ok(SweepConfig {
        scenario,
        overrides: a.set.clone(),
        packages: a.package_path.clone(),
        runs: a.runs,
        seed: a.seed,
        vary,
        jobs: a.jobs.map_or(0, usize::from),
        shard: a.shard.unwrap_or(Shard::ALL),
    })
}

/// Run a plan with a progress bar over runs; print where the files went.
fn execute(plan: &SweepPlan, out: &Path, args: &RunsArgs) -> Result<Written> {
    let quiet = args.quiet;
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
    let bar = ProgressBar::with_draw_target(Some(episodes), ProgressDrawTarget::hidden());
    if !quiet && std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    bar.set_style(
        ProgressStyle::with_template("[{bar:30}] {pos}/{len} runs  {per_sec}  ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    // Every finished run goes to the journal first: an interrupted sweep
    // resumes from there (--resume).
    let (journal, done) = sweep::journal::Journal::open(out, meta, args.resume)?;
    let resumed = done.len() as u64;
    if resumed > 0 && !quiet {
        eprintln!("resuming: {resumed} of {episodes} runs were finished before");
    }
    bar.set_position(resumed);
    bar.reset_eta();
    let start = Instant::now();
    let rows = plan.run_remaining(done, &|r| {
        journal.append(r)?;
        bar.inc(1);
        Ok(())
    })?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let written = plan.write(out, &rows)?;
    journal.finish()?;
    // An earlier comparison's table no longer goes with these results
    // (`compare` writes its own afresh).
    remove_compare(out)?;
    let ran = episodes - resumed;
    if !quiet {
        let timing = if ran == 0 {
            "nothing left to run".to_string()
        } else {
            format!("{ran} runs in {secs:.1} s ({:.2} runs/s)", ran as f64 / secs.max(1e-9))
        };
        eprintln!(
            "{timing}; wrote {}, {} and {} plots",
            written.results.display(),
            written.summary.display(),
            written.plots.len() / 2
        );
    }
    Ok(written)
}

/// `safecell sweep`.
pub fn cmd_sweep(args: SweepArgs) -> Result<ExitCode> {
    let out = args.out.clone().unwrap_or_else(|| default_out("sweep", &args.scenario));
    let plan = SweepPlan::new(config(args.scenario, args.vary, &args.runs)?)?;
    let written = execute(&plan, &out, &args.runs)?;
    println!("{}", sweep::table_markdown(&written.summary_data));
    Ok(ExitCode::SUCCESS)
}

/// `safecell compare`.
pub fn cmd_compare(args: CompareArgs) -> Result<ExitCode> {
    let out = args.out.clone().unwrap_or_else(|| default_out("compare", &args.scenario));
    let mut names: Vec<&str> = Vec::new();
    for s in &args.strategies {
        if names.contains(&s.name()) {
            return Err(UsageError(format!("--strategies: \"{}\" is listed twice", s.name())).into());
        }
        names.push(s.name());
    }
    let vary = Vary { key: "controller.strategy".into(), values: names.iter().map(|s| s.to_string()).collect() };
    if args.runs.set.iter().any(|s| s.trim_start().starts_with("controller.strategy")) {
        return Err(
            UsageError("--set controller.strategy: compare sets the strategy itself; use --strategies".into()).into()
        );
    }
    let plan = SweepPlan::new(config(args.scenario, vec![vary], &args.runs)?)?;
    let written = execute(&plan, &out, &args.runs)?;
    println!("{}", sweep::table_markdown(&written.summary_data));
    // A shard's rows are not the comparison: `merge` writes it once all
    // shards are in.
    match args.runs.shard.filter(|s| *s != Shard::ALL) {
        None => {
            let md = write_compare(&out, &written.summary_data)?;
            if !args.runs.quiet {
                eprintln!("wrote {}", md.display());
            }
        }
        Some(s) if !args.runs.quiet => eprintln!(
            "shard {}/{}: no compare.md here; `safecell merge` writes it once all {} shards are in",
            s.index, s.count, s.count
        ),
        Some(_) => {}
    }
    Ok(ExitCode::SUCCESS)
}

/// Whether a sweep is a comparison of strategies: it varies
/// `controller.strategy` alone (what `compare` runs).
fn is_comparison(summary: &sweep::SweepSummary) -> bool {
    matches!(summary.vary.as_slice(), [v] if v.key == "controller.strategy")
}

/// Write `DIR/compare.md`: the table of a comparison of strategies and its
/// two figures.
fn write_compare(out: &std::path::Path, summary: &sweep::SweepSummary) -> Result<std::path::PathBuf> {
    let doc = format!(
        "# {}: strategies compared\n\nThe same {} co-worker behaviours (seed {}) for every strategy.\n\n{}\n\
         ![safety against productivity](plots/safety_vs_productivity.png)\n\n\
         ![minimum distances](plots/min_distance_hist.png)\n",
        summary.scenario,
        summary.runs,
        summary.seed,
        sweep::table_markdown(summary)
    );
    Ok(safecell::output::atomic::write_atomic(&out.join("compare.md"), doc.as_bytes())?)
}

/// `safecell merge`.
pub fn cmd_merge(args: MergeArgs) -> Result<ExitCode> {
    let written = sweep::merge(&args.dirs, &args.out)?;
    eprintln!(
        "merged {} ({}) into {}",
        count(args.dirs.len() as u64, "shard folder"),
        count(written.summary_data.episodes, "run"),
        args.out.display()
    );
    println!("{}", sweep::table_markdown(&written.summary_data));
    // The shards of a `compare` make a comparison again.
    if is_comparison(&written.summary_data) {
        let md = write_compare(&args.out, &written.summary_data)?;
        eprintln!("wrote {}", md.display());
    } else {
        remove_compare(&args.out)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Remove a `compare.md` an earlier comparison left in `out`.
fn remove_compare(out: &Path) -> Result<()> {
    let md = out.join("compare.md");
    match std::fs::remove_file(&md) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(anyhow::anyhow!("{}: {e}", md.display())),
        _ => Ok(()),
    }
}
