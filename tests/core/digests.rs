//! The traces of the paper's tests, of `test3_crowded` and of a 20-run
//! sweep, byte for byte: their SHA-256 digests, stored when the core was
//! reshaped (issue 18, commit 9729195), must not change. A change of
//! behaviour that is meant changes them on purpose: re-measure with
//! `sha256sum`, and say in the commit why the traces moved.

use crate::common::root;
use safecell::runner::run_to_dir;
use safecell::scenario::Scenario;
use safecell::sweep::{Shard, SweepConfig, SweepPlan};
use sha2::{Digest, Sha256};

fn sha256(path: &std::path::Path) -> String {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect()
}

fn trace_digest(name: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let scenario = Scenario::load(&root().join("scenarios").join(format!("{name}.toml")), &[]).unwrap();
    run_to_dir(&scenario, dir.path(), Default::default(), &mut |_| {}, &mut |_| {}).unwrap();
    sha256(&dir.path().join("trace.csv"))
}

#[test]
fn the_paper_traces_are_unchanged() {
    for (name, digest) in [
        ("test1", "24ed5c3aee3f4d2f530f37c195679815e1845748ff4119146c5f7e6b66f387e5"),
        ("test2", "bf83834e96ac22b880202a085f0cadb609fb2950891e0e68e30c710908ea5c63"),
        ("test3", "fbc15625ca083db5db9b9f7c222e1f6eb7b21d8acdab82ac79f2cef6d46e7765"),
        ("test3_crowded", "0ba31b3f6cfb9d91b930952caa6719a537117bfcd4c97579ea59e52b5390f8ff"),
    ] {
        assert_eq!(trace_digest(name), digest, "{name}: trace.csv changed");
    }
}

#[test]
fn a_sweeps_results_are_unchanged() {
    // `safecell sweep scenarios/test3.toml --runs 20 --seed 7 --set sim.duration=5`
    let config = SweepConfig {
        scenario: root().join("scenarios/test3.toml"),
        overrides: vec!["sim.duration=5".into()],
        packages: vec![],
        runs: 20,
        seed: 7,
        vary: vec![],
        jobs: 0,
        shard: Shard::ALL,
    };
    let plan = SweepPlan::new(config).unwrap();
    let rows = plan.run(&|| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let written = plan.write(dir.path(), &rows).unwrap();
    assert_eq!(
        sha256(&written.results),
        "2e26cafe8877b193d81f105d11fd398e58036489c1b3031586a1f71278b76c9c",
        "results.csv changed"
    );
}
