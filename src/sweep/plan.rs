//! What a sweep runs: the varied keys, their combinations, the episodes
//! and each run's seed.
//!
//! Episode `e` of a sweep with R runs per combination is run `e mod R` of
//! combination `e div R`; combinations are the Cartesian product of the
//! `--vary` lists, the first key varying slowest. Run `r`'s co-worker seed
//! is [`run_seed`]`(seed, r)`: the same for every combination (each
//! combination meets the same co-worker behaviours) and independent of
//! threads and shards. Shard `I/N` (0-based) takes the episodes with
//! `e mod N = I`.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::SweepError;

/// Most values one `--vary` may expand to.
pub const MAX_VALUES: usize = 10_000;

/// One varied key and its values, as TOML literals (`0.8`, `"paper"`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Vary {
    /// Dotted scenario key, e.g. `controller.d0`.
    pub key: String,
    /// Its values, in sweep order.
    pub values: Vec<String>,
}

impl FromStr for Vary {
    type Err = SweepError;

    /// `KEY=START:STOP:STEP` (numbers; STOP included when the steps reach
    /// it) or `KEY=A,B,C` (any TOML scalars; bare words are strings).
    fn from_str(arg: &str) -> Result<Self, SweepError> {
        let bad = |reason: String| SweepError::Vary { arg: arg.to_string(), reason };
        let (key, spec) = arg
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=START:STOP:STEP or KEY=A,B,C, e.g. controller.d0=0.6:1.2:0.2".into()))?;
        let key = key.trim();
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(bad("the key is empty or has an empty component".into()));
        }
        if key == "human.seed" {
            return Err(bad("the sweep sets human.seed for every run from its seed and the run index".into()));
        }
        let spec = spec.trim();
        let values = if spec.contains(':') {
            let parts: Vec<&str> = spec.split(':').collect();
            let [start, stop, step] = parts[..] else {
                return Err(bad("a range is START:STOP:STEP".into()));
            };
            let num = |s: &str, what: &str| {
                s.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| bad(format!("{what} \"{}\" is not a number", s.trim())))
            };
            let (start, stop, step) = (num(start, "START")?, num(stop, "STOP")?, num(step, "STEP")?);
            if step == 0.0 || (stop - start) * step < 0.0 {
                return Err(bad(format!("STEP {step} does not lead from {start} to {stop}")));
            }
            let count = ((stop - start) / step + 1e-9).floor() + 1.0;
            if count > MAX_VALUES as f64 {
                return Err(bad(format!("expands to {count} values, more than {MAX_VALUES}")));
            }
            // As many decimals as START and STEP are written with, so that
            // -0.3:0.3:0.1 gives 0 and not 5.55e-17.
            let decimals = |s: &str| {
                let s = s.trim().to_ascii_lowercase();
                if s.contains('e') { 12 } else { s.split_once('.').map_or(0, |(_, d)| d.len()) }
            };
            let digits = decimals(parts[0]).max(decimals(parts[2])).min(12);
            (0..count as usize).map(|i| number(start + step * i as f64, digits)).collect()
        } else {
            let mut values = Vec::new();
            for v in spec.split(',').map(str::trim) {
                // A quoted string is the same as a bare word for a scenario key.
                let v = v.strip_prefix('"').and_then(|v| v.strip_suffix('"')).unwrap_or(v);
                if v.is_empty() {
                    return Err(bad("a list value is empty".into()));
                }
                if v.contains('"') || v.contains('[') || v.contains('{') {
                    return Err(bad(format!("\"{v}\": list values are numbers or plain words")));
                }
                values.push(v.to_string());
            }
            values
        };
        Ok(Vary { key: key.to_string(), values })
    }
}

/// A range value without float noise (0.1 + 2·0.1 → 0.3), rounded to
/// `digits` decimals, in its shortest form ("1", "0.3"; TOML float keys
/// accept integers too).
fn number(v: f64, digits: usize) -> String {
    let rounded: f64 = format!("{v:.digits$}").parse().unwrap_or(v);
    // No "-0".
    format!("{}", if rounded == 0.0 { 0.0 } else { rounded })
}

impl fmt::Display for Vary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.key, self.values.join(","))
    }
}

/// `--shard I/N`: this process runs the episodes with `e mod N = I`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// I, 0-based.
    pub index: u32,
    /// N.
    pub count: u32,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether episode `e` belongs to this shard.
    pub fn holds(&self, e: u64) -> bool {
        e % u64::from(self.count) == u64::from(self.index)
    }
}

impl FromStr for Shard {
    type Err = SweepError;

    fn from_str(arg: &str) -> Result<Self, SweepError> {
        let bad = |reason: &str| SweepError::Shard { arg: arg.to_string(), reason: reason.to_string() };
        let (i, n) = arg.split_once('/').ok_or_else(|| bad("expected I/N, e.g. 0/4 (I counts from 0)"))?;
        let index: u32 = i.trim().parse().map_err(|_| bad("I is not a whole number"))?;
        let count: u32 = n.trim().parse().map_err(|_| bad("N is not a whole number"))?;
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index >= count {
            let last = count - 1;
            return Err(bad(&format!("I must be below N (shards count from 0: 0/{count} .. {last}/{count})")));
        }
        Ok(Shard { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// SplitMix64: a well-mixed 64-bit hash of a counter.
fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The co-worker seed of run `run` of a sweep seeded with `seed` (63 bits,
/// so it fits a TOML integer).
pub fn run_seed(seed: u64, run: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ run) >> 1
}

/// The combinations of `vary`: each a list of (key, value), first key
/// slowest. No `--vary`: one empty combination.
pub fn combinations(vary: &[Vary]) -> Vec<Vec<(String, String)>> {
    let mut out: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for v in vary {
        out = out
            .into_iter()
            .flat_map(|c| {
                v.values.iter().map(move |value| {
                    let mut c = c.clone();
                    c.push((v.key.clone(), value.clone()));
                    c
                })
            })
            .collect();
    }
    out
}

/// FNV-1a 64 of a text, hex: identifies the scenario a shard ran.
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_lists_expand() {
        let v: Vary = "controller.d0=0.6:1.2:0.2".parse().unwrap();
        assert_eq!(v.values, ["0.6", "0.8", "1", "1.2"]);
        let v: Vary = "controller.k_rep=0.1:0.3:0.1".parse().unwrap();
        assert_eq!(v.values, ["0.1", "0.2", "0.3"]);
        let v: Vary = "x.y=3:1:-1".parse().unwrap();
        assert_eq!(v.values, ["3", "2", "1"]);
        let v: Vary = "x.y=-0.3:0.3:0.1".parse().unwrap();
        assert_eq!(v.values, ["-0.3", "-0.2", "-0.1", "0", "0.1", "0.2", "0.3"]);
        let v: Vary = "x.y=0:1e-3:2.5e-4".parse().unwrap();
        assert_eq!(v.values, ["0", "0.00025", "0.0005", "0.00075", "0.001"]);
        let v: Vary = "controller.strategy=paper, multi_point".parse().unwrap();
        assert_eq!(v.values, ["paper", "multi_point"]);
    }

    #[test]
    fn bad_vary_and_shard_arguments_say_why() {
        let err = |s: &str| s.parse::<Vary>().unwrap_err().to_string();
        assert_eq!(
            err("controller.d0"),
            "controller.d0: expected KEY=START:STOP:STEP or KEY=A,B,C, e.g. controller.d0=0.6:1.2:0.2"
        );
        assert_eq!(err("controller.d0=1:0:0.1"), "controller.d0=1:0:0.1: STEP 0.1 does not lead from 1 to 0");
        assert_eq!(err("controller.d0=a:1:0.1"), "controller.d0=a:1:0.1: START \"a\" is not a number");
        assert_eq!(err("controller.d0=0:1"), "controller.d0=0:1: a range is START:STOP:STEP");
        assert_eq!(err("x=1,,2"), "x=1,,2: a list value is empty");
        assert!(err("human.seed=1,2").contains("sets human.seed for every run"));
        let shard = |s: &str| s.parse::<Shard>().unwrap_err().to_string();
        assert_eq!(shard("4/4"), "shard 4/4: I must be below N (shards count from 0: 0/4 .. 3/4)");
        assert_eq!(shard("2/2"), "shard 2/2: I must be below N (shards count from 0: 0/2 .. 1/2)");
        assert_eq!(shard("1"), "shard 1: expected I/N, e.g. 0/4 (I counts from 0)");
        assert_eq!(shard("0/0"), "shard 0/0: N must be at least 1");
    }

    #[test]
    fn combinations_run_the_first_key_slowest() {
        let a: Vary = "a=1,2".parse().unwrap();
        let b: Vary = "b=x,y,z".parse().unwrap();
        let c = combinations(&[a, b]);
        assert_eq!(c.len(), 6);
        assert_eq!(c[1], [("a".into(), "1".into()), ("b".into(), "y".into())]);
        assert_eq!(c[3][0].1, "2");
        assert_eq!(combinations(&[]), vec![Vec::<(String, String)>::new()]);
    }

    #[test]
    fn seeds_differ_per_run_and_fit_toml_integers() {
        let s: Vec<u64> = (0..100).map(|r| run_seed(7, r)).collect();
        let mut u = s.clone();
        u.sort();
        u.dedup();
        assert_eq!(u.len(), 100);
        assert!(s.iter().all(|v| *v <= i64::MAX as u64));
        assert_ne!(run_seed(7, 0), run_seed(8, 0));
    }
}
