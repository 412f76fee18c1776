//! Monte Carlo sweeps: independence from threads and shards, merging, and
//! every bad-input path of `sweep`, `merge` and `compare`.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::root;
use safecell::sweep::{self, Shard, SweepConfig, SweepPlan, Vary};

/// Short Test-3 runs (random co-worker) so a sweep takes seconds.
fn config(runs: u64, jobs: usize, shard: Shard) -> SweepConfig {
    SweepConfig {
        scenario: root().join("scenarios/test3.toml"),
        overrides: vec!["sim.duration=2.5".into()],
        packages: vec![],
        runs,
        seed: 42,
        vary: vec!["controller.d0=0.8,1.2".parse::<Vary>().unwrap()],
        jobs,
        shard,
    }
}

fn run_to(dir: &Path, cfg: SweepConfig) {
    let plan = SweepPlan::new(cfg).expect("plan");
    let rows = plan.run(&|| {}).expect("runs");
    plan.write(dir, &rows).expect("write");
}

fn read(path: PathBuf) -> String {
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn results_do_not_depend_on_threads_and_shards_merge_back_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let one = tmp.path().join("one");
    let two = tmp.path().join("two");
    run_to(&one, config(5, 1, Shard::ALL));
    run_to(&two, config(5, 2, Shard::ALL));
    let csv = read(one.join("results.csv"));
    assert_eq!(csv, read(two.join("results.csv")), "1 job and 2 jobs");
    assert_eq!(read(one.join("summary.json")), read(two.join("summary.json")));
    // 2 combinations x 5 runs, in episode order, each run its own co-worker,
    // the same co-workers for both combinations.
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 10);
    assert!(rows.iter().enumerate().all(|(i, r)| r[0] == i.to_string()));
    let seeds: Vec<&str> = rows.iter().map(|r| r[4]).collect();
    assert_eq!(seeds[..5], seeds[5..], "every combination meets the same co-workers");
    let mut distinct = seeds[..5].to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), 5, "every run its own co-worker: {seeds:?}");
    let min_d: Vec<&str> = rows.iter().map(|r| r[5]).collect();
    assert!(min_d[..5].iter().any(|d| *d != min_d[0]), "different co-workers give different runs: {min_d:?}");

    // Three shards, merged in any order, equal the unsharded sweep.
    let shards: Vec<PathBuf> = (0..3).map(|i| tmp.path().join(format!("shard{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        run_to(dir, config(5, 1, Shard { index: i as u32, count: 3 }));
    }
    let merged = tmp.path().join("merged");
    let order = [shards[2].clone(), shards[0].clone(), shards[1].clone()];
    sweep::merge(&order, &merged).expect("merge");
    assert_eq!(read(merged.join("results.csv")), csv);
    assert_eq!(read(merged.join("summary.json")), read(one.join("summary.json")));
    for plot in ["min_distance_hist.png", "vs_controller_d0.png", "safety_vs_productivity.svg"] {
        assert!(merged.join("plots").join(plot).is_file(), "{plot}");
    }

    // Merging needs every shard once, all of the same sweep.
    let err = sweep::merge(&shards[..2], &tmp.path().join("m2")).unwrap_err().to_string();
    assert_eq!(err, "missing shards: 2/3");
    let err = sweep::merge(&[shards[0].clone(), shards[0].clone()], &tmp.path().join("m3")).unwrap_err().to_string();
    assert!(err.starts_with("shard 0/3 is given twice"), "{err}");
    let other = tmp.path().join("other");
    run_to(&other, SweepConfig { seed: 7, ..config(5, 1, Shard { index: 2, count: 3 }) });
    let err = sweep::merge(&[shards[0].clone(), shards[1].clone(), other.clone()], &tmp.path().join("m4"))
        .unwrap_err()
        .to_string();
    let expected = format!("is from a different sweep than {}: its seed differs", shards[0].display());
    assert!(err.ends_with(&expected), "{err}");
    // A row moved to the wrong shard is caught, with its line.
    let bad = tmp.path().join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::copy(shards[1].join("sweep.json"), bad.join("sweep.json")).unwrap();
    let text = read(shards[1].join("results.csv"));
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let rest = lines[1].split_once(',').unwrap().1.to_string();
    lines[1] = format!("0,{rest}");
    std::fs::write(bad.join("results.csv"), lines.join("\n") + "\n").unwrap();
    let err = sweep::merge(&[shards[0].clone(), bad.clone(), shards[2].clone()], &tmp.path().join("m6"))
        .unwrap_err()
        .to_string();
    assert!(err.ends_with("results.csv:2: episode 0 (combination 0, run 1) does not match this shard's sweep: its index, values or seed were changed"), "{err}");
    let err = sweep::merge(&[tmp.path().join("nowhere")], &tmp.path().join("m5")).unwrap_err().to_string();
    assert!(err.ends_with("nowhere: no such folder"), "{err}");
    // A folder that is not a sweep's, and an --out that is one of the shards.
    let plain = tmp.path().join("plain");
    std::fs::create_dir_all(&plain).unwrap();
    let err = sweep::merge(&[plain], &tmp.path().join("m7")).unwrap_err().to_string();
    assert!(
        err.ends_with("plain/sweep.json: missing: this folder was not written by `safecell sweep` or `compare`"),
        "{err}"
    );
    let before = read(shards[0].join("sweep.json"));
    let err = sweep::merge(&shards, &shards[0]).unwrap_err().to_string();
    assert!(err.contains("is one of the shard folders") && err.ends_with("merge into a new folder"), "{err}");
    assert_eq!(read(shards[0].join("sweep.json")), before, "the shard is left as it was");
}

#[test]
fn a_bad_combination_is_named_before_anything_runs() {
    let cfg = SweepConfig { vary: vec!["controller.d0=0.5,-1".parse().unwrap()], ..config(2, 1, Shard::ALL) };
    let err = SweepPlan::new(cfg).unwrap_err().to_string();
    assert!(err.starts_with("combination controller.d0=-1:\n"), "{err}");
    assert!(err.ends_with("controller.d0 = -1: must be > 0 (set by --vary)"), "{err}");
    let err = SweepPlan::new(SweepConfig { runs: 0, ..config(2, 1, Shard::ALL) }).unwrap_err().to_string();
    assert_eq!(err, "a sweep needs at least 1 run per combination");
    let twice = vec!["controller.d0=0.5,1".parse().unwrap(), "controller.d0=0.7".parse().unwrap()];
    let err = SweepPlan::new(SweepConfig { vary: twice, ..config(2, 1, Shard::ALL) }).unwrap_err().to_string();
    assert_eq!(err, "controller.d0=0.7: controller.d0 is varied twice");
    let err = SweepPlan::new(SweepConfig { runs: u64::MAX / 2, ..config(2, 1, Shard::ALL) }).unwrap_err().to_string();
    assert!(err.starts_with("the sweep is too large: 2 combinations x 9223372036854775807 runs"), "{err}");
}

#[test]
fn a_fixed_co_worker_gets_no_seed_and_identical_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = SweepConfig {
        scenario: root().join("scenarios/test1.toml"),
        overrides: vec!["sim.duration=1".into()],
        vary: vec![],
        ..config(3, 2, Shard::ALL)
    };
    run_to(tmp.path(), cfg);
    let csv = read(tmp.path().join("results.csv"));
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|r| r[3].is_empty() && r[4..] == rows[0][4..]), "{csv}");
}

fn safecell(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_safecell")).current_dir(root()).args(args).output().expect("spawn");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn cli_usage_errors_explain_themselves() {
    let (ok, _, err) = safecell(&["sweep", "scenarios/test3.toml", "--vary", "controller.d0"]);
    assert!(!ok);
    assert!(
        err.contains(
            "invalid value 'controller.d0' for '--vary <KEY=SPEC>': expected KEY=START:STOP:STEP or KEY=A,B,C"
        ),
        "{err}"
    );
    let (ok, _, err) = safecell(&["sweep", "scenarios/test3.toml", "--shard", "3/3"]);
    assert!(!ok && err.contains("I must be below N (shards count from 0: 0/3 .. 2/3)"), "{err}");
    let (ok, _, err) = safecell(&["compare", "scenarios/test3.toml", "--strategies", "paper,brave"]);
    assert!(
        !ok && err.contains("unknown strategy \"brave\": expected one of paper, multi_point, ssm_scaling, predictive"),
        "{err}"
    );
    let (ok, _, err) = safecell(&["compare", "scenarios/test3.toml", "--strategies", "paper,paper"]);
    assert!(!ok && err.contains("\"paper\" is listed twice"), "{err}");
    let (ok, _, err) = safecell(&["sweep", "scenarios/missing.toml"]);
    assert!(!ok && err.contains("scenarios/missing.toml: cannot read scenario"), "{err}");
    assert_eq!(err.matches("No such file").count(), 1, "the cause is given once: {err}");
    let (ok, _, err) = safecell(&["sweep", "scenarios/test3.toml", "--jobs", "0"]);
    assert!(!ok && err.contains("invalid value '0' for '--jobs <J>': 0 is not in 1..=1024"), "{err}");
    let (ok, _, err) = safecell(&["merge", "--out", "/tmp/x"]);
    assert!(!ok && err.contains("required"), "{err}");
    let (ok, _, err) = safecell(&["merge", "no/such/sweep", "--out", "/tmp/x"]);
    assert!(!ok && err.contains("error: no/such/sweep: no such folder"), "{err}");
    let (ok, _, err) = safecell(&["merge", "scenarios/test3.toml", "--out", "/tmp/x"]);
    assert!(!ok && err.contains("error: scenarios/test3.toml: is a file, not a sweep's output folder"), "{err}");
}

/// An interrupted sweep leaves its journal; `--resume` runs only what is
/// missing and gives the results of an uninterrupted sweep, bit for bit.
#[test]
fn an_interrupted_sweep_resumes_to_the_same_results() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, cut) = (tmp.path().join("full"), tmp.path().join("cut"));
    let args = |dir: &Path, seed: &str, extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = ["sweep", "scenarios/test3.toml", "--runs", "4", "--seed", seed, "--jobs", "2"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.extend(["--set", "sim.duration=2.5", "--vary", "controller.d0=0.8,1.2", "-q", "--out"].map(String::from));
        a.push(dir.display().to_string());
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let run = |a: Vec<String>| safecell(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let (ok, _, err) = run(args(&full, "42", &[]));
    assert!(ok, "{err}");
    assert!(!full.join(sweep::journal::ROWS).exists(), "a finished sweep removes its journal");
    // What an interruption after three runs (finished out of order, the
    // last row cut short) leaves behind.
    let csv = read(full.join("results.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    std::fs::create_dir_all(&cut).unwrap();
    let journal = format!("{}\n{}\n{}\n{}\n{}", lines[0], lines[6], lines[1], lines[3], &lines[8][..10]);
    std::fs::write(cut.join(sweep::journal::ROWS), journal).unwrap();
    std::fs::copy(full.join("sweep.json"), cut.join(sweep::journal::META)).unwrap();

    let (ok, _, err) = run(args(&cut, "42", &[]));
    assert!(!ok, "without --resume the journal is not overwritten");
    assert!(err.contains("holds an interrupted sweep (3 of 8 runs finished): resume it, or remove"), "{err}");
    assert!(err.contains("hint: add --resume to continue it"), "{err}");
    let (ok, _, err) = run(args(&cut, "7", &["--resume"]));
    assert!(!ok && err.contains("cannot resume: the interrupted sweep there differs in seed"), "{err}");
    let (ok, _, err) = run(args(&cut, "42", &["--resume"]));
    assert!(ok, "{err}");
    assert_eq!(read(cut.join("results.csv")), csv);
    assert_eq!(read(cut.join("summary.json")), read(full.join("summary.json")));
    assert!(!cut.join(sweep::journal::ROWS).exists() && !cut.join(sweep::journal::META).exists());
    // Resuming a finished sweep runs nothing and changes nothing.
    let mut again = args(&cut, "42", &["--resume"]);
    again.retain(|a| a != "-q");
    let (ok, _, err) = run(again);
    assert!(
        ok && err.contains("resuming: 8 of 8 runs were finished before") && err.contains("nothing left to run"),
        "{err}"
    );
    assert_eq!(read(cut.join("results.csv")), csv);
}

/// Two sweeps never write into one folder at once: the second is refused
/// while the first holds the folder's lock, and a finished sweep leaves no
/// lock file behind.
#[test]
fn a_folder_in_use_by_another_sweep_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("busy");
    std::fs::create_dir_all(&dir).unwrap();
    let held = std::fs::File::create(dir.join(sweep::journal::LOCK)).unwrap();
    held.lock().unwrap();
    let out = dir.display().to_string();
    let args = ["sweep", "scenarios/test3.toml", "--runs", "1", "--set", "sim.duration=0.5", "-q", "--out", &out];
    let (ok, _, err) = safecell(&args);
    assert!(!ok, "a sweep ran into a folder another one holds");
    assert!(
        err.contains(&format!(
            "{out} is in use by another safecell sweep, merge or falsify (it holds {out}/sweep.lock locked): wait for \
             that one to finish, or give this one another output folder"
        )),
        "{err}"
    );
    assert!(!dir.join(sweep::journal::ROWS).exists() && !dir.join("results.csv").exists(), "nothing was written");
    // A merge into it waits its turn the same way.
    let shard = tmp.path().join("shard");
    let shard_out = shard.display().to_string();
    let mut one = args.to_vec();
    let last = one.len() - 1;
    one[last] = &shard_out;
    let (ok, _, err) = safecell(&one);
    assert!(ok, "{err}");
    let (ok, _, err) = safecell(&["merge", &shard_out, "--out", &out]);
    assert!(!ok && err.contains("is in use by another safecell sweep, merge or falsify"), "{err}");
    drop(held);
    let (ok, _, err) = safecell(&args);
    assert!(ok, "{err}");
    assert!(dir.join("results.csv").exists() && !dir.join(sweep::journal::LOCK).exists());
}

#[test]
fn compare_runs_every_strategy_on_the_same_co_workers() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    let (ok, stdout, err) = safecell(&[
        "compare",
        "scenarios/test3.toml",
        "--runs",
        "2",
        "--set",
        "sim.duration=2",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(ok, "{err}");
    for s in ["| paper |", "| multi_point |", "| ssm_scaling |", "| predictive |"] {
        assert!(stdout.contains(s), "{stdout}");
    }
    let md = read(out.join("compare.md"));
    assert!(md.contains("The same 2 co-worker behaviours (seed 1) for every strategy."), "{md}");
    let csv = read(out.join("results.csv"));
    assert!(csv.starts_with("episode,combination,run,controller.strategy,seed,min_distance_m,"), "{csv}");
    assert_eq!(csv.lines().count(), 1 + 8);
}

#[test]
fn a_sharded_compare_merges_into_the_same_comparison() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |out: &Path, shard: Option<&str>| {
        let mut args = vec![
            "compare",
            "scenarios/test3.toml",
            "--strategies",
            "paper,ssm_scaling",
            "--runs",
            "2",
            "--set",
            "sim.duration=1",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ];
        if let Some(s) = shard {
            args.extend(["--shard", s]);
        }
        let (ok, _, err) = safecell(&args);
        assert!(ok, "{err}");
    };
    let whole = tmp.path().join("whole");
    run(&whole, None);
    let shards: Vec<PathBuf> = (0..2).map(|i| tmp.path().join(format!("shard{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        run(dir, Some(&format!("{i}/2")));
        // A shard holds part of the runs: no comparison of its own.
        assert!(!dir.join("compare.md").exists(), "{}", dir.display());
    }
    let merged = tmp.path().join("merged");
    let (ok, _, err) = safecell(&[
        "merge",
        shards[1].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("compare.md"), "{err}");
    assert_eq!(read(merged.join("compare.md")), read(whole.join("compare.md")));
    assert_eq!(read(merged.join("summary.json")), read(whole.join("summary.json")));

    // A plain sweep into the comparison's folder: the comparison's table and
    // its per-key plot go, the sweep's own plots come; other files stay.
    std::fs::write(whole.join("plots").join("notes.png"), b"mine").unwrap();
    let out = whole.to_str().unwrap();
    let base = ["scenarios/test3.toml", "--runs", "2", "--set", "sim.duration=1", "--out", out, "--quiet"];
    let (ok, _, err) = safecell(&[&["sweep"][..], &base, &["--vary", "controller.d0=0.8,1.0"]].concat());
    assert!(ok, "{err}");
    assert!(!whole.join("compare.md").exists(), "a sweep is not a comparison");
    let plots = whole.join("plots");
    assert!(!plots.join("vs_controller_strategy.png").exists() && !plots.join("vs_controller_strategy.svg").exists());
    assert!(plots.join("vs_controller_d0.png").is_file() && plots.join("notes.png").is_file());
    let (ok, _, err) = safecell(&[&["sweep"][..], &base].concat());
    assert!(ok, "{err}");
    assert!(!plots.join("vs_controller_d0.png").exists() && plots.join("min_distance_hist.png").is_file());
}

/// The `--flags` of `text` (deploy scripts), for checking against `--help`.
fn flags(text: &str) -> Vec<String> {
    let mut out: Vec<String> = text
        .split(|c: char| c.is_whitespace() || c == '"' || c == '\'')
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .map(|w| w.split('=').next().unwrap_or(w).trim_end_matches([',', ')']).to_string())
        .collect();
    out.sort();
    out.dedup();
    out
}

#[test]
fn the_deploy_files_use_options_that_exist() {
    let (_, sweep_help, _) = safecell(&["sweep", "--help"]);
    let (_, merge_help, _) = safecell(&["merge", "--help"]);
    for (file, help) in [
        ("deploy/slurm/sweep.sbatch", &sweep_help),
        ("deploy/kubernetes/sweep-job.yaml", &sweep_help),
        ("deploy/kubernetes/merge-job.yaml", &merge_help),
        ("deploy/slurm/merge.sbatch", &merge_help),
    ] {
        let text = read(root().join(file));
        // Only the safecell command lines (with their continuation lines:
        // shell `\` or YAML folded text), not sbatch's or the usage text's.
        let lines: Vec<&str> = text.lines().filter(|l| !l.trim_start().starts_with('#')).collect();
        let mut commands = String::new();
        let mut inside = false;
        for (i, line) in lines.iter().enumerate() {
            let continues = i > 0
                && (lines[i - 1].ends_with('\\')
                    || (!line.trim().is_empty() && !line.contains(": ") && !line.trim_end().ends_with(':')));
            let invocation =
                ["\"$safecell\" sweep", "\"$safecell\" merge", "exec safecell sweep", "exec safecell merge"];
            inside = invocation.iter().any(|p| line.contains(p)) || (inside && continues);
            if inside {
                commands.push_str(line);
                commands.push('\n');
            }
        }
        let used = flags(&commands);
        assert!(used.iter().any(|f| f == "--out"), "{file}: {used:?}");
        for f in used {
            assert!(
                help.contains(&format!("{f} ")) || help.contains(&format!("{f}\n")),
                "{file}: {f} is not an option"
            );
        }
    }
}

#[test]
fn a_shard_without_runs_of_a_combination_shows_no_figures_for_it() {
    let tmp = tempfile::tempdir().unwrap();
    // 2 combinations x 1 run: shard 1/2 holds episode 1 only, so none of
    // combination 0 (controller.d0 = 0.8).
    let plan = SweepPlan::new(config(1, 1, "1/2".parse().unwrap())).expect("plan");
    let rows = plan.run(&|| {}).expect("runs");
    let written = plan.write(tmp.path(), &rows).expect("write");
    let table = sweep::table_markdown(&written.summary_data);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines[2], "| 0.8 | 0 | — | — | — | — | — | — | — |", "{table}");
    assert!(lines[3].starts_with("| 1.2 | 1 | 0.00 % ("), "{table}");
    // summary.json gives the empty combination its runs and nothing else:
    // no statistics of zero runs that read as measured zeros.
    let json: serde_json::Value = serde_json::from_str(&read(tmp.path().join("summary.json"))).unwrap();
    let combos = json["combinations"].as_array().unwrap();
    let keys = |c: &serde_json::Value| c.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&combos[0]), ["combination", "values", "runs", "duration_s"], "{}", combos[0]);
    assert_eq!(combos[0]["runs"], 0);
    assert_eq!(combos[1]["runs"], 1);
    assert_eq!(combos[1]["collision"]["count"], 0, "{}", combos[1]);
    assert!(combos[1]["min_distance_m"]["p50"].as_f64().is_some_and(|d| d > 0.0), "{}", combos[1]);
    // The figures leave it out too, and still draw.
    assert!(written.plots.iter().any(|p| p.ends_with("safety_vs_productivity.png")));
}
