//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use safecell::math::{DAffine3, DVec3};
use safecell::robot::{self, RobotModel, RobotSource};
use safecell::scenario::Scenario;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fixture path.
pub fn fixture(rel: &str) -> PathBuf {
    root().join("tests/fixtures").join(rel)
}

/// Load a scenario from the repository's scenarios/ folder with overrides.
pub fn scenario(name: &str, overrides: &[&str]) -> Scenario {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load(&root().join("scenarios").join(name), &overrides).expect("scenario loads")
}

/// Write `text` as a scenario file in a fresh temporary directory.
pub fn scenario_file(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("x.toml");
    std::fs::write(&path, text).expect("write scenario");
    (dir, path)
}

/// The message `text` (a scenario file) is rejected with on load, the
/// temporary file's path written as `x.toml`.
pub fn load_err(text: &str) -> String {
    let (_dir, path) = scenario_file(text);
    let err = Scenario::load(&path, &[]).expect_err("scenario must be rejected");
    err.to_string().replace(&path.display().to_string(), "x.toml")
}

/// The message a valid scenario file `text` is rejected with when its
/// world is built, its path written as `x.toml`.
pub fn world_err(text: &str) -> String {
    let (_dir, path) = scenario_file(text);
    let scenario = Scenario::load(&path, &[]).expect("scenario file itself is valid");
    let err = safecell::sim::World::from_scenario(&scenario).expect_err("world must be rejected");
    err.to_string().replace(&path.display().to_string(), "x.toml")
}

/// The built-in FANUC.
pub fn fanuc() -> RobotModel {
    robot::load(&RobotSource { model: "builtin:fanuc_m710ic50".into(), ..Default::default() }, Path::new(""))
        .expect("builtin loads")
}

/// A deterministic pseudo-random generator for test inputs (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn unit_vector(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0));
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// Assert two vectors agree within `tol`, naming what is compared.
pub fn assert_vec_close(actual: DVec3, expected: DVec3, tol: f64, what: &str) {
    assert!(
        (actual - expected).length() <= tol,
        "{what}: got {actual:?}, expected {expected:?} (|diff| = {:.3e} > {tol:.1e})",
        (actual - expected).length()
    );
}

/// Assert two poses agree (translation within `tol` m, rotation within `tol` rad).
pub fn assert_pose_close(actual: &DAffine3, expected: &DAffine3, tol: f64, what: &str) {
    assert_vec_close(actual.translation, expected.translation, tol, &format!("{what} translation"));
    for (a, e, axis) in [
        (actual.matrix3.x_axis, expected.matrix3.x_axis, "x"),
        (actual.matrix3.y_axis, expected.matrix3.y_axis, "y"),
        (actual.matrix3.z_axis, expected.matrix3.z_axis, "z"),
    ] {
        assert_vec_close(a, e, tol, &format!("{what} {axis} axis"));
    }
}
