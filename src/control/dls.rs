//! Damped least squares: `q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ v` (Buss 2004; the paper's
//! eq. 3 and 7, with the damping written λ² so that λ is in the task's units).
//!
//! J is held column by column (`m × n` with `m` = 3 or 6), so `J Jᵀ` is a
//! small fixed-size matrix whatever the robot: no allocation, and one 3×3 or
//! 6×6 Cholesky solve per call.

use nalgebra::{Matrix3, Vector3};

use crate::math::DVec3;

/// `q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ v` for a 3×n Jacobian given by its columns.
/// Writes `q̇` into `qd` (same length as `columns`). With λ > 0 the system is
/// positive definite and always solvable.
pub fn solve3(columns: &[DVec3], lambda: f64, v: DVec3, qd: &mut [f64]) {
    let mut a = Matrix3::<f64>::identity() * (lambda * lambda);
    for c in columns {
        let c = Vector3::new(c.x, c.y, c.z);
        a += c * c.transpose();
    }
    let y = match a.cholesky() {
        Some(ch) => ch.solve(&Vector3::new(v.x, v.y, v.z)),
        None => Vector3::zeros(),
    };
    let y = DVec3::new(y.x, y.y, y.z);
    for (out, c) in qd.iter_mut().zip(columns) {
        *out = c.dot(y);
    }
}

/// The part of J Jᵀ, for a 6×n Jacobian, that solves with the same J and
/// different dampings share: its lower triangle (`[r][k]`, k < r) without
/// the diagonal, which [`solve6_with`] sums after its damping term. Each
/// entry sums its products from +0 in column order.
#[derive(Debug, Clone, Copy)]
pub struct Gram6([[f64; 6]; 6]);

impl Gram6 {
    /// For the Jacobian with these linear and angular columns.
    pub fn of(linear: &[DVec3], angular: &[DVec3]) -> Self {
        let mut lower = [[0.0f64; 6]; 6];
        for (l, g) in linear.iter().zip(angular) {
            let c = [l.x, l.y, l.z, g.x, g.y, g.z];
            for (r, row) in lower.iter_mut().enumerate().skip(1) {
                for (k, entry) in row.iter_mut().enumerate().take(r) {
                    *entry += c[r] * c[k];
                }
            }
        }
        Self(lower)
    }
}

/// `q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ [v; w]` for a 6×n Jacobian given by its linear
/// and angular columns.
pub fn solve6(linear: &[DVec3], angular: &[DVec3], lambda: f64, v: DVec3, w: DVec3, qd: &mut [f64]) {
    // J Jᵀ + λ² I, its lower triangle only: the Cholesky factorisation
    // reads no other entry. Each entry sums its products in column order,
    // from λ² on the diagonal and +0 off it, as in [`solve6_with`]: one
    // loop over the columns builds it in fewer instructions than two.
    let mut lower = [[0.0f64; 6]; 6];
    for (r, row) in lower.iter_mut().enumerate() {
        row[r] = lambda * lambda;
    }
    for (l, g) in linear.iter().zip(angular) {
        let c = [l.x, l.y, l.z, g.x, g.y, g.z];
        for (r, row) in lower.iter_mut().enumerate() {
            for (k, entry) in row.iter_mut().enumerate().take(r + 1) {
                *entry += c[r] * c[k];
            }
        }
    }
    solve_normal6(lower, linear, angular, v, w, qd);
}

/// [`solve6`] with the off-diagonal part of J Jᵀ given (`gram`, made by
/// [`Gram6::of`] from the same columns): the same result, to the bit.
pub fn solve6_with(gram: &Gram6, linear: &[DVec3], angular: &[DVec3], lambda: f64, v: DVec3, w: DVec3, qd: &mut [f64]) {
    // J Jᵀ + λ² I, its lower triangle only: the Cholesky factorisation
    // reads no other entry. The diagonal sums from λ² in column order.
    let mut lower = gram.0;
    for (r, row) in lower.iter_mut().enumerate() {
        row[r] = lambda * lambda;
    }
    for (l, g) in linear.iter().zip(angular) {
        let c = [l.x, l.y, l.z, g.x, g.y, g.z];
        for (r, row) in lower.iter_mut().enumerate() {
            row[r] += c[r] * c[r];
        }
    }
    solve_normal6(lower, linear, angular, v, w, qd);
}

/// `q̇ = Jᵀ A⁻¹ [v; w]` for the normal matrix A given by its lower triangle.
fn solve_normal6(mut lower: [[f64; 6]; 6], linear: &[DVec3], angular: &[DVec3], v: DVec3, w: DVec3, qd: &mut [f64]) {
    let mut y = [v.x, v.y, v.z, w.x, w.y, w.z];
    if !cholesky_solve6(&mut lower, &mut y) {
        y = [0.0; 6];
    }
    let (yl, yw) = (DVec3::new(y[0], y[1], y[2]), DVec3::new(y[3], y[4], y[5]));
    for ((out, l), g) in qd.iter_mut().zip(linear).zip(angular) {
        *out = l.dot(yl) + g.dot(yw);
    }
}

/// Solve `A y = b` for the symmetric 6×6 `A` given by its lower triangle
/// (`a[r][k]`, k ≤ r; the rest is not read), in place: `a` becomes its
/// Cholesky factor L (A = L Lᵀ) and `b` the solution. `false`, with `a`
/// and `b` left part-way, when `A` is not positive definite (a pivot zero,
/// negative or NaN).
///
/// Each operation is nalgebra's (`Matrix::cholesky`, then
/// `Cholesky::solve`), in its order, so the solution is the same to the bit
/// (tested below): its column updates `y ← (−l)·x + y`, its divisions by
/// each pivot, its back substitution's dot products summed from +0 in row
/// order. Written out, the 6×6 case takes no copies of the matrix and
/// none of nalgebra's views.
#[allow(clippy::needless_range_loop)] // (the indices are the algorithm's)
fn cholesky_solve6(a: &mut [[f64; 6]; 6], b: &mut [f64; 6]) -> bool {
    for j in 0..6 {
        for k in 0..j {
            // (IEEE addition commutes: `y += f·x` is nalgebra's `f·x + y`.)
            let factor = -a[j][k];
            for i in j..6 {
                a[i][j] += factor * a[i][k];
            }
        }
        // nalgebra refuses a zero pivot and one without a square root
        // (negative or NaN).
        let pivot = a[j][j];
        let root = if pivot > 0.0 { pivot.sqrt() } else { return false };
        a[j][j] = root;
        for row in a.iter_mut().skip(j + 1) {
            row[j] /= root;
        }
    }
    // L y = b, column by column.
    for i in 0..6 {
        let coeff = b[i] / a[i][i];
        b[i] = coeff;
        for k in i + 1..6 {
            b[k] += -coeff * a[k][i];
        }
    }
    // Lᵀ x = y, from the last row up.
    for i in (0..6).rev() {
        let mut dot = 0.0;
        for k in i + 1..6 {
            dot += a[k][i] * b[k];
        }
        b[i] = (b[i] - dot) / a[i][i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, Vector6};

    #[test]
    fn undamped_limit_is_the_pseudoinverse() {
        // J = [e_x, e_y, e_z, e_x]: minimum-norm solution splits X evenly.
        let cols = [DVec3::X, DVec3::Y, DVec3::Z, DVec3::X];
        let mut qd = [0.0; 4];
        solve3(&cols, 1e-8, DVec3::new(1.0, 2.0, 3.0), &mut qd);
        let expect = [0.5, 2.0, 3.0, 0.5];
        for (a, b) in qd.iter().zip(expect) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    #[test]
    fn damping_shrinks_the_step() {
        let cols = [DVec3::X * 0.01];
        let mut qd = [0.0];
        solve3(&cols, 0.1, DVec3::X, &mut qd);
        // 0.01 / (1e-4 + 1e-2) ≈ 0.99, far below the undamped 100.
        assert!((qd[0] - 0.01 / (1e-4 + 1e-2)).abs() < 1e-12);
    }

    /// The normal matrix from its lower triangle, factorised and solved by
    /// [`cholesky_solve6`], gives the same solution, to the bit, as the
    /// full J Jᵀ summed by nalgebra's outer products and solved by its
    /// Cholesky: damped, and undamped, where fewer than six joints leave
    /// J Jᵀ singular, so that nalgebra refuses it (both then give zero) or,
    /// by rounding, takes it.
    #[test]
    fn the_lower_triangle_solves_as_the_full_normal_matrix() {
        let reference = |linear: &[DVec3], angular: &[DVec3], lambda: f64, v: DVec3, w: DVec3| {
            let mut a = Matrix6::<f64>::identity() * (lambda * lambda);
            for (l, g) in linear.iter().zip(angular) {
                let c = Vector6::new(l.x, l.y, l.z, g.x, g.y, g.z);
                a += c * c.transpose();
            }
            let y = a.cholesky().map_or(Vector6::zeros(), |ch| ch.solve(&Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)));
            let (yl, yw) = (DVec3::new(y[0], y[1], y[2]), DVec3::new(y[3], y[4], y[5]));
            linear.iter().zip(angular).map(|(l, g)| l.dot(yl) + g.dot(yw)).collect::<Vec<f64>>()
        };
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        let mut next = || rng.random_range(-1.0..1.0);
        let (mut solved, mut refused) = (0, 0);
        for (n, lambda) in [1, 3, 6, 7, 9].into_iter().flat_map(|n| [(n, 0.05), (n, 0.0)]) {
            for _ in 0..200 {
                let mut v3 = || DVec3::new(next(), next(), next());
                let linear: Vec<DVec3> = (0..n).map(|_| v3()).collect();
                let angular: Vec<DVec3> = (0..n).map(|_| v3()).collect();
                let (v, w) = (v3(), v3());
                let mut qd = vec![0.0; n];
                solve6(&linear, &angular, lambda, v, w, &mut qd);
                let expect = reference(&linear, &angular, lambda, v, w);
                let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                assert_eq!(bits(&qd), bits(&expect), "{n} joints, λ = {lambda}");
                // And with J Jᵀ's off-diagonal part made beforehand.
                let mut shared = vec![0.0; n];
                solve6_with(&Gram6::of(&linear, &angular), &linear, &angular, lambda, v, w, &mut shared);
                assert_eq!(bits(&shared), bits(&expect), "{n} joints, λ = {lambda}, shared");
                if qd.iter().all(|&q| q == 0.0) {
                    refused += 1;
                } else {
                    solved += 1;
                }
            }
        }
        // Both of nalgebra's outcomes were met: a solution, and a refusal.
        assert!(solved > 1000 && refused > 100, "{solved} solved, {refused} refused");
    }

    #[test]
    fn six_dof_solve_reproduces_the_twist() {
        let lin = [DVec3::X, DVec3::Y, DVec3::Z, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO];
        let ang = [DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let mut qd = [0.0; 6];
        solve6(&lin, &ang, 1e-9, DVec3::new(1.0, 2.0, 3.0), DVec3::new(4.0, 5.0, 6.0), &mut qd);
        for (i, v) in qd.iter().enumerate() {
            assert!((v - (i + 1) as f64).abs() < 1e-9);
        }
    }
}
