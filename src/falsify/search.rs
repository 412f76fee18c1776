//! The optimisers, over the unit cube [0, 1]^d, minimising a robustness
//! value:
//!
//! * `cmaes`: CMA-ES (the `cmaes` crate, Hansen's algorithm). Two thirds
//!   of the budget go to global runs: the first from the cube's centre
//!   with step size σ0 = 0.3, each later one from a uniform random mean
//!   with twice the population (IPOP), started whenever the crate's own
//!   termination criteria end the last. The last third goes to local runs
//!   from the best point found, with σ = 0.05 and the default population.
//!   The last evaluations, fewer than a generation, sample N(best, 0.05² I)
//!   around the best point.
//! * `cem`: the cross-entropy method with a diagonal Gaussian: 20 samples a
//!   generation, the best 5 refit mean and standard deviation (smoothed,
//!   α = 0.7 for the mean, β = 0.3 for the deviations), restarted from a uniform random mean when every deviation is
//!   below 0.02 or 6 generations bring no improvement.
//! * `random`: uniform samples, the Monte Carlo baseline over the same
//!   space and budget; sample i is drawn from its own seed (SEED, i).
//!
//! Points outside the cube are reflected into it (v ↦ v mod 2, folded), so
//! every point evaluated lies inside. A generation's points are evaluated
//! in parallel on the given pool and reported in an order that depends on
//! nothing but the seed (sampling order; CMA-ES: by value, then by the
//! points' bits), so the search is the same with any number of threads.

use std::sync::Mutex;

use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;
use rayon::prelude::*;

use super::{FalsifyError, Method};
use crate::sweep::run_seed;

/// One evaluated point of the cube.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Coordinates, each in [0, 1].
    pub u: Vec<f64>,
    /// Robustness (lower is worse for the cell).
    pub value: f64,
    /// Generation (a batch of `random`), from 0 over the whole search.
    pub generation: u32,
    /// Restart of the optimiser, from 0.
    pub restart: u32,
}

/// CMA-ES's initial step size, in cube units.
const SIGMA0: f64 = 0.3;
/// CMA-ES's step size in the local runs from the best point.
const LOCAL_SIGMA: f64 = 0.05;
/// Step size of the last, partial generation around the best point.
const POLISH_SIGMA: f64 = 0.05;
/// CEM: samples per generation, elite, smoothing.
const CEM_SAMPLES: usize = 20;
const CEM_ELITE: usize = 5;
const CEM_ALPHA: f64 = 0.7;
/// CEM: smoothing of the deviations, slower than the mean's so that the
/// distribution does not collapse before the mean has arrived.
const CEM_BETA: f64 = 0.3;
/// `random`: points per batch (reporting only; the samples do not depend on it).
const RANDOM_BATCH: u64 = 32;

/// Fold `v` into [0, 1] by reflection at the faces.
pub fn reflect(v: f64) -> f64 {
    if !v.is_finite() {
        return 0.5;
    }
    let m = v.rem_euclid(2.0);
    if m > 1.0 { 2.0 - m } else { m }
}

/// What a search calls: `evaluate` on each point (from the pool's
/// threads), `generation` after each generation with its points.
pub struct Hooks<'a> {
    /// The robustness of a point of the cube.
    pub evaluate: &'a (dyn Fn(&[f64]) -> f64 + Sync),
    /// A generation is done (on the calling thread, in order).
    pub generation: &'a mut dyn FnMut(&[Point]) -> Result<(), FalsifyError>,
}

impl std::fmt::Debug for Hooks<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Hooks").finish_non_exhaustive()
    }
}

/// Run `method` over `dim` dimensions for exactly `budget` evaluations.
pub fn run(
    method: Method,
    dim: usize,
    budget: u64,
    seed: u64,
    pool: &rayon::ThreadPool,
    hooks: Hooks<'_>,
) -> Result<(), FalsifyError> {
    let mut s = Searcher { dim, seed, pool, hooks, left: budget, generation: 0, best: None };
    match method {
        Method::Cmaes => s.cmaes(),
        Method::Cem => s.cem(),
        Method::Random => s.random(),
    }
}

struct Searcher<'p, 'a> {
    dim: usize,
    seed: u64,
    pool: &'p rayon::ThreadPool,
    hooks: Hooks<'a>,
    left: u64,
    generation: u32,
    best: Option<Point>,
}

impl Searcher<'_, '_> {
    /// Hand a generation on and keep the best point.
    fn report(&mut self, points: &[Point]) -> Result<(), FalsifyError> {
        self.left = self.left.saturating_sub(points.len() as u64);
        self.generation += 1;
        for p in points {
            if self.best.as_ref().is_none_or(|b| p.value < b.value) {
                self.best = Some(p.clone());
            }
        }
        (self.hooks.generation)(points)
    }

    /// Evaluate `us` in parallel, in their order.
    fn evaluate(&self, us: Vec<Vec<f64>>, restart: u32) -> Vec<Point> {
        let evaluate = self.hooks.evaluate;
        let generation = self.generation;
        self.pool.install(|| {
            us.into_par_iter()
                .map(|u| {
                    let value = evaluate(&u);
                    Point { u, value, generation, restart }
                })
                .collect()
        })
    }

    fn gaussian(rng: &mut Pcg64, mean: &[f64], sd: &[f64]) -> Vec<f64> {
        mean.iter().zip(sd).map(|(m, s)| reflect(m + s * rng.sample::<f64, _>(StandardNormal))).collect()
    }

    fn cmaes(&mut self) -> Result<(), FalsifyError> {
        let lambda0 = 4 + (3.0 * (self.dim as f64).ln()).floor() as usize;
        let mut rng = Pcg64::seed_from_u64(self.seed);
        // Global runs (IPOP) until a third of the budget is left, then
        // local runs from the best point found.
        let local_from = self.left / 3;
        let mut restart = 0u32;
        let mut doubling = 0u32;
        loop {
            let local = self.left <= local_from;
            let lambda = if local { lambda0 } else { lambda0 << doubling.min(8) };
            if self.left < lambda as u64 {
                break;
            }
            let (mean, sigma) = match (&self.best, local, restart) {
                (Some(best), true, _) => (best.u.clone(), LOCAL_SIGMA),
                (_, _, 0) => (vec![0.5; self.dim], SIGMA0),
                _ => ((0..self.dim).map(|_| rng.random::<f64>()).collect(), SIGMA0),
            };
            let stop_at = if local { 0 } else { local_from };
            self.cmaes_run(mean, sigma, lambda, restart, stop_at)?;
            restart += 1;
            if !local {
                doubling += 1;
            }
        }
        // Fewer evaluations left than a generation: look around the best.
        if self.left > 0 {
            let centre = self.best.as_ref().map_or_else(|| vec![0.5; self.dim], |b| b.u.clone());
            let sd = vec![POLISH_SIGMA; self.dim];
            let mut rng = Pcg64::seed_from_u64(run_seed(self.seed, u64::MAX >> 1));
            let us = (0..self.left).map(|_| Self::gaussian(&mut rng, &centre, &sd)).collect();
            let points = self.evaluate(us, restart);
            self.report(&points)?;
        }
        Ok(())
    }

    /// One CMA-ES run from `mean` with step `sigma` and population
    /// `lambda`, until the crate's criteria end it, a generation no longer
    /// fits the budget, or only `stop_at` evaluations are left.
    fn cmaes_run(
        &mut self,
        mean: Vec<f64>,
        sigma: f64,
        lambda: usize,
        restart: u32,
        stop_at: u64,
    ) -> Result<(), FalsifyError> {
        let recorded: Mutex<Vec<(Vec<f64>, f64)>> = Mutex::new(Vec::with_capacity(lambda));
        let evaluate = self.hooks.evaluate;
        let objective = |x: &cmaes::DVector<f64>| {
            let u: Vec<f64> = x.iter().map(|v| reflect(*v)).collect();
            let value = evaluate(&u);
            recorded.lock().unwrap_or_else(|p| p.into_inner()).push((u, value));
            value
        };
        let mut state = cmaes::CMAESOptions::new(mean, sigma)
            .population_size(lambda)
            .seed(run_seed(self.seed, u64::from(restart)))
            .build(objective)
            .map_err(|e| FalsifyError::Optimiser(format!("{e:?}")))?;
        while self.left >= lambda as u64 && self.left > stop_at {
            let done = self.pool.install(|| state.next_parallel());
            let mut batch: Vec<(Vec<f64>, f64)> =
                std::mem::take(&mut *recorded.lock().unwrap_or_else(|p| p.into_inner()));
            // The crate ranks by value; ties (and the threads' order of
            // arrival) by the points' bits.
            batch.sort_by(|a, b| {
                a.1.total_cmp(&b.1).then_with(|| a.0.iter().map(|v| v.to_bits()).cmp(b.0.iter().map(|v| v.to_bits())))
            });
            let generation = self.generation;
            let points: Vec<Point> =
                batch.into_iter().map(|(u, value)| Point { u, value, generation, restart }).collect();
            self.report(&points)?;
            if done.is_some() {
                break;
            }
        }
        Ok(())
    }

    fn cem(&mut self) -> Result<(), FalsifyError> {
        let mut rng = Pcg64::seed_from_u64(self.seed);
        let fresh = |rng: &mut Pcg64, first: bool, dim: usize| -> (Vec<f64>, Vec<f64>) {
            let mean = if first { vec![0.5; dim] } else { (0..dim).map(|_| rng.random::<f64>()).collect() };
            (mean, vec![SIGMA0; dim])
        };
        let (mut mean, mut sd) = fresh(&mut rng, true, self.dim);
        let (mut restart, mut stall, mut restart_best) = (0u32, 0u32, f64::INFINITY);
        while self.left > 0 {
            let n = (CEM_SAMPLES as u64).min(self.left) as usize;
            let us = (0..n).map(|_| Self::gaussian(&mut rng, &mean, &sd)).collect();
            let points = self.evaluate(us, restart);
            self.report(&points)?;
            let mut order: Vec<usize> = (0..points.len()).collect();
            order.sort_by(|&a, &b| points[a].value.total_cmp(&points[b].value).then(a.cmp(&b)));
            let elite = &order[..CEM_ELITE.min(order.len())];
            let k = elite.len() as f64;
            for j in 0..self.dim {
                let m = elite.iter().map(|&i| points[i].u[j]).sum::<f64>() / k;
                let v = elite.iter().map(|&i| (points[i].u[j] - m).powi(2)).sum::<f64>() / k;
                mean[j] = CEM_ALPHA * m + (1.0 - CEM_ALPHA) * mean[j];
                sd[j] = CEM_BETA * v.sqrt() + (1.0 - CEM_BETA) * sd[j];
            }
            let gen_best = points[order[0]].value;
            if gen_best < restart_best {
                restart_best = gen_best;
                stall = 0;
            } else {
                stall += 1;
            }
            if sd.iter().all(|s| *s < 0.02) || stall >= 6 {
                (mean, sd) = fresh(&mut rng, false, self.dim);
                (restart, stall, restart_best) = (restart + 1, 0, f64::INFINITY);
            }
        }
        Ok(())
    }

    fn random(&mut self) -> Result<(), FalsifyError> {
        let mut next = 0u64;
        while self.left > 0 {
            let n = RANDOM_BATCH.min(self.left);
            let us = (next..next + n)
                .map(|i| {
                    let mut rng = Pcg64::seed_from_u64(run_seed(self.seed, i));
                    (0..self.dim).map(|_| rng.random::<f64>()).collect()
                })
                .collect();
            next += n;
            let points = self.evaluate(us, 0);
            self.report(&points)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn search(method: Method, threads: usize, budget: u64) -> Vec<Point> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        // A shifted sphere with its minimum at 0.8 in every coordinate.
        let f = |u: &[f64]| u.iter().map(|v| (v - 0.8).powi(2)).sum::<f64>();
        let mut all = Vec::new();
        let mut report = |p: &[Point]| {
            all.extend_from_slice(p);
            Ok(())
        };
        run(method, 5, budget, 7, &pool, Hooks { evaluate: &f, generation: &mut report }).unwrap();
        all
    }

    #[test]
    fn every_method_spends_the_budget_exactly_inside_the_cube() {
        for method in Method::ALL {
            for budget in [1, 13, 150] {
                let points = search(method, 2, budget);
                assert_eq!(points.len() as u64, budget, "{method:?} with {budget}");
                assert!(points.iter().all(|p| p.u.iter().all(|v| (0.0..=1.0).contains(v))));
            }
        }
    }

    #[test]
    fn the_search_does_not_depend_on_the_threads() {
        for method in Method::ALL {
            assert_eq!(search(method, 1, 120), search(method, 3, 120), "{method:?}");
        }
    }

    #[test]
    fn the_optimisers_beat_random_sampling_on_a_sphere() {
        let best = |m| search(m, 2, 400).iter().map(|p| p.value).fold(f64::INFINITY, f64::min);
        let random = best(Method::Random);
        assert!(best(Method::Cmaes) < random * 0.1, "cmaes {} random {random}", best(Method::Cmaes));
        assert!(best(Method::Cem) < random * 0.5, "cem {} random {random}", best(Method::Cem));
    }

    #[test]
    fn reflection_folds_into_the_cube() {
        assert_eq!(reflect(0.25), 0.25);
        assert_eq!(reflect(1.25), 0.75);
        assert_eq!(reflect(-0.25), 0.25);
        assert_eq!(reflect(2.5), 0.5);
        assert_eq!(reflect(f64::NAN), 0.5);
    }
}
