//! Parquet traces (`output.trace_format = "parquet"`): the same columns
//! and values as trace.csv, read back by `plot` and the report's reader to
//! the same table, the same plots; a bad format named; a stale trace of
//! the other format removed. (pandas and polars reading it:
//! tests/python/test_parquet.py.)

use std::path::Path;
use std::process::Command;

use crate::common::root;
use safecell::plots::TraceTable;

fn safecell() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_safecell"));
    c.current_dir(root());
    c
}

fn run(scenario: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    safecell()
        .args(["run", scenario, "--no-render", "--out", out.to_str().unwrap(), "--set", "sim.duration=4"])
        .args(extra)
        .output()
        .unwrap()
}

/// Every column of `a` and `b` equal: numbers bit for bit (NaN as NaN),
/// text as text.
fn assert_same_table(a: &TraceTable, b: &TraceTable, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: rows");
    assert_eq!(a.names(), b.names(), "{what}: columns");
    for name in a.names() {
        match (a.column(name), b.column(name)) {
            (Some(x), Some(y)) => {
                let bits =
                    |v: &[f64]| v.iter().map(|f| if f.is_nan() { u64::MAX } else { f.to_bits() }).collect::<Vec<_>>();
                assert_eq!(bits(x), bits(y), "{what}: column {name}");
            }
            (None, None) => assert_eq!(a.text(name), b.text(name), "{what}: column {name}"),
            _ => panic!("{what}: column {name} is numeric in one table only"),
        }
    }
}

#[test]
fn a_parquet_trace_holds_the_csv_trace_and_plots_the_same() {
    let dir = tempfile::tempdir().unwrap();
    // Perception columns and an object (test3_sensed), two co-workers
    // (cobot_bench: nearest, d_min_I, human2_*).
    for scenario in ["scenarios/test3_sensed.toml", "scenarios/cobot_bench.toml"] {
        let csv = dir.path().join("csv");
        let pq = dir.path().join("parquet");
        let a = run(scenario, &csv, &[]);
        assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
        let b = run(scenario, &pq, &["--set", "output.trace_format=parquet"]);
        assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
        assert!(String::from_utf8_lossy(&b.stdout).contains("trace.parquet"), "run names the file it wrote");
        assert!(!pq.join("trace.csv").exists());
        let bytes = std::fs::read(pq.join("trace.parquet")).unwrap();
        assert_eq!((&bytes[..4], &bytes[bytes.len() - 4..]), (&b"PAR1"[..], &b"PAR1"[..]), "a Parquet file");
        let from_csv = TraceTable::read(&csv.join("trace.csv")).unwrap();
        let from_parquet = TraceTable::read(&pq.join("trace.parquet")).unwrap();
        assert_same_table(&from_csv, &from_parquet, scenario);
        // Blanks read back as blanks: obs_age before the first observation.
        if let Some(age) = from_parquet.column("obs_age") {
            assert!(age[0].is_nan(), "{scenario}: obs_age starts blank");
        }
        // The thinned read the plots use chooses the same rows.
        let thin = |p: &Path| TraceTable::read_at_most(p, 333).unwrap();
        assert_same_table(&thin(&csv.join("trace.csv")), &thin(&pq.join("trace.parquet")), scenario);
        // The run's plots, drawn from each trace, are the same images.
        for png in std::fs::read_dir(csv.join("plots")).unwrap() {
            let png = png.unwrap().path();
            if png.extension().is_some_and(|e| e == "png") {
                let name = png.file_name().unwrap();
                assert!(
                    std::fs::read(&png).unwrap() == std::fs::read(pq.join("plots").join(name)).unwrap(),
                    "{name:?}"
                );
            }
        }
        std::fs::remove_dir_all(&csv).unwrap();
        std::fs::remove_dir_all(&pq).unwrap();
    }
}

#[test]
fn the_trace_format_is_checked_and_a_stale_trace_of_the_other_format_goes() {
    let dir = tempfile::tempdir().unwrap();
    let bad = run("scenarios/test1.toml", dir.path(), &["--set", "output.trace_format=arrow"]);
    assert_eq!(bad.status.code(), Some(1), "a wrong scenario value");
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("output.trace_format = \"arrow\": unknown variant `arrow`, expected `csv` or `parquet`"),
        "{err}"
    );
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "nothing written");
    let csv = run("scenarios/test1.toml", dir.path(), &["--no-plots"]);
    assert!(csv.status.success());
    assert!(dir.path().join("trace.csv").exists());
    let pq = run("scenarios/test1.toml", dir.path(), &["--no-plots", "--set", "output.trace_format=parquet"]);
    assert!(pq.status.success());
    assert!(dir.path().join("trace.parquet").exists() && !dir.path().join("trace.csv").exists());
    // `plot` reads it; a file that is not Parquet is refused by name.
    let plot = safecell()
        .args(["plot", dir.path().join("trace.parquet").to_str().unwrap(), "--out"])
        .arg(dir.path().join("figs"))
        .output()
        .unwrap();
    assert!(plot.status.success(), "{}", String::from_utf8_lossy(&plot.stderr));
    assert!(dir.path().join("figs/min_distance.png").exists());
    let fake = dir.path().join("fake.parquet");
    std::fs::write(&fake, "t,d_min\n0,1\n").unwrap();
    let refused =
        safecell().args(["plot", fake.to_str().unwrap(), "--out"]).arg(dir.path().join("f2")).output().unwrap();
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("fake.parquet") && err.contains("not a Parquet file"), "{err}");
}
