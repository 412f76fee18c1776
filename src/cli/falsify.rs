//! `safecell falsify`: argument parsing, the progress bar and printing; the
//! work is in `safecell::falsify`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use safecell::falsify::{self, Bound, Falsified, FalsifyConfig, FalsifyPlan, FalsifyReport, Method, Objective};

use super::{Failure, Outcome, Progress, count, default_out};

/// `safecell falsify`.
#[derive(Args, Debug)]
pub struct FalsifyArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Episodes to run (each a whole run of the scenario).
    #[arg(long, value_name = "N", default_value_t = 300, value_parser = super::parse_count)]
    budget: u64,
    /// The robustness minimised: ssm_margin (d_min - S_p), d_min (floored at 0: any contact), or
    /// collision_depth (signed: on past contact to the deepest penetration).
    #[arg(long, value_name = "NAME", default_value = "ssm_margin", value_parser = parse_objective)]
    objective: Objective,
    /// The optimiser: cmaes (CMA-ES with restarts), cem (cross-entropy with restarts) or random
    /// (Monte Carlo over the same space).
    #[arg(long, value_name = "NAME", default_value = "cmaes", value_parser = parse_method, conflicts_with = "compare")]
    method: Method,
    /// Run all three methods with the same budget and seed, into DIR/cmaes, DIR/cem and DIR/random,
    /// and draw their convergence side by side in DIR/convergence.png.
    #[arg(long)]
    compare: bool,
    /// Seed of the search: the same seed gives the same search, with any --jobs.
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..=1024))]
    jobs: Option<u16>,
    /// Waypoints of a behaviour, walked in a loop from human.from for the whole run.
    #[arg(long, value_name = "K", default_value_t = 8, value_parser = clap::value_parser!(u16).range(1..=64))]
    waypoints: u16,
    /// Narrow or widen a dimension: KEY=LO:HI (or KEY=VALUE to fix it), KEY one of x, y (m), speed
    /// (m/s), pause, start_delay (s), or waypoint.I.FIELD for one waypoint (repeatable).
    #[arg(long = "bound", value_name = "KEY=LO:HI", value_parser = parse_bound)]
    bounds: Vec<Bound>,
    /// Override a scenario key, e.g. --set controller.strategy=ssm_scaling (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = super::parse_set)]
    set: Vec<String>,
    /// Resolve package://NAME/ in the robot's URDF to DIR (repeatable).
    #[arg(long = "package-path", value_name = "NAME=DIR", value_parser = super::parse_package_path)]
    package_path: Vec<(String, PathBuf)>,
    /// Output directory [default: out/falsify/<scenario file stem>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Continue an interrupted search in the output folder: the evaluations its journal
    /// (falsify.partial.jsonl) holds are not run again. Needs the same arguments.
    #[arg(long)]
    resume: bool,
    /// Print nothing but errors and the final lines.
    #[arg(long, short)]
    quiet: bool,
}

fn parse_objective(s: &str) -> Result<Objective, String> {
    Objective::from_name(s.trim()).ok_or_else(|| {
        let names: Vec<&str> = Objective::ALL.iter().map(|o| o.name()).collect();
        format!("unknown objective \"{s}\": expected one of {}", names.join(", "))
    })
}

fn parse_method(s: &str) -> Result<Method, String> {
    Method::from_name(s.trim()).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        format!("unknown method \"{s}\": expected one of {}", names.join(", "))
    })
}

fn parse_bound(s: &str) -> Result<Bound, String> {
    s.parse::<Bound>().map_err(|e| match e {
        // clap names the option and the value: the reason only.
        falsify::FalsifyError::Bound { reason, .. } => reason,
        other => other.to_string(),
    })
}

/// `safecell falsify`.
pub fn cmd_falsify(args: FalsifyArgs) -> Outcome {
    for (i, b) in args.bounds.iter().enumerate() {
        if args.bounds[..i].iter().any(|c| c.key == b.key) {
            return Err(Failure::usage(format!("--bound {b}: {} is already bounded by another --bound", b.key)));
        }
    }
    let out = args.out.clone().unwrap_or_else(|| default_out(Some("falsify"), &args.scenario));
    let methods: Vec<Method> = if args.compare { Method::ALL.to_vec() } else { vec![args.method] };
    // Every plan is checked before the first runs.
    let plans = methods
        .iter()
        .map(|&method| {
            FalsifyPlan::new(FalsifyConfig {
                scenario: args.scenario.clone(),
                overrides: args.set.clone(),
                packages: args.package_path.clone(),
                budget: args.budget,
                objective: args.objective,
                method,
                seed: args.seed,
                jobs: args.jobs.map_or(0, usize::from),
                waypoints: usize::from(args.waypoints),
                bounds: args.bounds.clone(),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(plan) = plans.first() {
        for note in plan.model().robot().notes() {
            eprintln!("note: {note}");
        }
    }
    let mut done: Vec<Falsified> = Vec::new();
    for plan in &plans {
        let dir = if args.compare { out.join(plan.meta().method.name()) } else { out.clone() };
        done.push(execute(plan, &dir, &args)?);
    }
    if args.compare {
        let runs: Vec<(&str, &FalsifyReport)> = done.iter().map(|d| (d.report.meta.method.name(), &d.report)).collect();
        let plots = falsify::write_convergence(&runs, &out)?;
        let table = compare_table(&runs);
        safecell::output::atomic::write_atomic(&out.join("compare.md"), table.as_bytes())?;
        println!("{table}");
        if !args.quiet {
            eprintln!("wrote {} and {}", out.join("compare.md").display(), plots[0].display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Run one search with a progress bar showing the best so far; print the
/// worst case and where the files went.
fn execute(plan: &FalsifyPlan, out: &Path, args: &FalsifyArgs) -> Result<Falsified, Failure> {
    let m = plan.meta();
    let quiet = args.quiet;
    if !quiet {
        eprintln!(
            "{}: {} with {} of {} s, {} ({} of {} dimensions searched)",
            m.scenario_name,
            m.method.name(),
            count(m.budget, "episode"),
            m.duration_s,
            m.objective.name(),
            plan.space().dim(),
            m.dimensions.len()
        );
    }
    let mut progress =
        Progress::new(m.budget, !quiet, "[{bar:30}] {pos}/{len} episodes  best {msg}  {per_sec}  ETA {eta}");
    progress.show_now();
    let bar = progress.bar().clone();
    let best = std::sync::Mutex::new(f64::INFINITY);
    let budget = m.budget;
    let result = plan.execute(
        out,
        args.resume,
        &mut |resumed| {
            if resumed > 0 && !quiet {
                progress.note(&format!("resuming: {resumed} of {budget} evaluations were finished before"));
            }
        },
        &|r| {
            let mut b = best.lock().unwrap_or_else(|p| p.into_inner());
            if r < *b {
                *b = r;
                bar.set_message(format!("{r:.4} m"));
            }
            bar.inc(1);
        },
    );
    progress.finish();
    let done = result?;
    let b = &done.report.best;
    let f = &b.figures;
    let verdict = match (b.collided, b.ssm_violated) {
        (true, _) => format!("contact for {} steps", f.collision_steps),
        (false, true) => format!("S_p violated for {:.2} s, no contact", f.time_below_sp_s),
        (false, false) => "S_p never violated".to_string(),
    };
    println!(
        "{}: worst {} = {:.4} m at evaluation {} of {} (d_min {:.4} m, margin {:.4} m; {verdict})",
        m.method.name(),
        m.objective.name(),
        f.robustness,
        b.eval + 1,
        m.budget,
        f.min_distance_m,
        f.worst_ssm_margin_m
    );
    if !quiet {
        let secs = |s: f64| if s < 10.0 { format!("{s:.3} s") } else { format!("{s:.1} s") };
        let resumed = if done.resumed > 0 { format!(" ({} from the journal)", done.resumed) } else { String::new() };
        eprintln!(
            "{} run in {}{resumed} ({:.2} episodes/s; {} of it simulating); wrote {}, {} (replayed: {}) and {}",
            count(done.ran, "episode"),
            secs(done.seconds),
            done.ran as f64 / done.seconds.max(1e-9),
            secs(done.simulation_s),
            done.json.display(),
            done.worst_toml.display(),
            done.worst_dir.display(),
            done.plots.first().map_or_else(String::new, |p| p.display().to_string())
        );
    }
    Ok(done)
}

/// The methods side by side, as Markdown.
fn compare_table(runs: &[(&str, &FalsifyReport)]) -> String {
    let Some((_, first)) = runs.first() else { return String::new() };
    let m = &first.meta;
    let mut out = format!(
        "# {}: worst {} found, {} each (seed {}, {} waypoints)\n\n\
         | method | worst {} (m) | at evaluation | d_min (m) | S_p violated | contact |\n|---|---|---|---|---|---|\n",
        m.scenario_name,
        m.objective.name(),
        count(m.budget, "episode"),
        m.seed,
        m.waypoints,
        m.objective.name()
    );
    for (name, r) in runs {
        let b = &r.best;
        out.push_str(&format!(
            "| {name} | {:.4} | {} | {:.4} | {} | {} |\n",
            b.figures.robustness,
            b.eval + 1,
            b.figures.min_distance_m,
            if b.ssm_violated { format!("yes, {:.2} s", b.figures.time_below_sp_s) } else { "no".into() },
            if b.collided { format!("yes, {} steps", b.figures.collision_steps) } else { "no".into() }
        ));
    }
    out.push_str("\n![convergence](convergence.png)\n");
    out
}
