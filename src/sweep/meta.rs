//! `sweep.json`: the description of a sweep that a results folder (or a
//! sweep's journal) carries, so that shards merge and interrupted sweeps
//! resume only with their own kind.

use serde::{Deserialize, Serialize};

use super::Vary;

/// `sweep.json`: what a results folder holds, to merge shards safely.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepMeta {
    /// Version of safecell that ran it.
    pub safecell_version: String,
    /// Scenario file as given.
    pub scenario_file: String,
    /// Scenario name.
    pub scenario_name: String,
    /// FNV-1a 64 of the scenario file's text.
    pub scenario_fingerprint: String,
    /// `--set` overrides.
    pub set: Vec<String>,
    /// Runs per combination.
    pub runs: u64,
    /// Seed.
    pub seed: u64,
    /// Varied keys.
    pub vary: Vec<Vary>,
    /// Simulated time of each combination's runs (s).
    pub durations_s: Vec<f64>,
    /// Per combination: whether the co-worker's motion is random (then
    /// seeded per run; otherwise every run of it is the same).
    pub random_motion: Vec<bool>,
    /// A digest of the robot's kinematics, limits and collision geometry
    /// (proxies and exact shapes, meshes vertex by vertex; rounded to 1e-9), so shards run against different robot files do
    /// not merge.
    pub robot_fingerprint: String,
    /// N of `--shard I/N`.
    pub shard_count: u32,
    /// The shard indices whose runs this folder holds.
    pub shards: Vec<u32>,
    /// Episodes of the whole sweep.
    pub episodes_total: u64,
    /// Episodes in this folder.
    pub episodes: u64,
}

impl SweepMeta {
    /// The first difference that makes `other` a different sweep (a shard
    /// index is no difference), if any.
    pub fn same_sweep(&self, other: &SweepMeta) -> Option<&'static str> {
        if self.scenario_fingerprint != other.scenario_fingerprint {
            Some("scenario file content")
        } else if self.set != other.set {
            Some("overridden keys")
        } else if self.runs != other.runs {
            Some("runs per combination")
        } else if self.seed != other.seed {
            Some("seed")
        } else if self.vary != other.vary {
            Some("varied keys")
        } else if self.shard_count != other.shard_count {
            Some("shard count N")
        } else if self.safecell_version != other.safecell_version {
            Some("safecell version")
        } else if self.robot_fingerprint != other.robot_fingerprint {
            Some("robot (kinematics, limits or collision geometry)")
        } else {
            None
        }
    }
}
