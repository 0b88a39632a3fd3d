//! One polynomial piece of degree 2r − 1 in τ ∈ [0, 1] in its Hermite form: fixed by its value
//! and derivatives 1..r − 1 at both ends (its Hermite data h, 2r numbers: those at τ = 0, then
//! those at τ = 1), its coefficients from them, and its cost ∫₀¹ (dʳp/dτʳ)² dτ as a quadratic
//! form in them.

use nalgebra::{DMatrix, Dyn, LU};

/// The Hermite basis of the pieces of one order r.
pub(super) struct Basis {
    r: usize,
    /// A: derivatives 0..r − 1 of 1, τ, …, τ^(r−1) at τ = 1.
    low_at_one: DMatrix<f64>,
    /// B: those of τ^r, …, τ^(2r−1), factored.
    high_at_one: LU<f64, Dyn, Dyn>,
}

impl Basis {
    /// Derivatives 0..r − 1 of 1, τ, …, τ^(2r−1) at τ = 0 read off c_k = h_k/k! for k < r; at
    /// τ = 1 they are A c_low + B c_high, so c_high solves B c_high = h₁ − A c_low (B is regular:
    /// the Hermite interpolation problem has one solution).
    pub(super) fn new(r: usize) -> Result<Basis, String> {
        let high_at_one = DMatrix::from_fn(r, r, |k, j| falling(r + j, k)).lu();
        if !high_at_one.is_invertible() {
            return Err(format!("the Hermite basis of degree {} is singular", 2 * r - 1));
        }
        Ok(Basis {
            r,
            low_at_one: DMatrix::from_fn(r, r, |k, j| falling(j, k)),
            high_at_one,
        })
    }

    /// r.
    pub(super) fn order(&self) -> usize {
        self.r
    }

    /// The coefficients (2r rows, lowest power first) of the pieces whose Hermite data are the
    /// columns of `h`: M h.
    pub(super) fn coefficients(&self, h: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
        let r = self.r;
        let mut c = DMatrix::zeros(2 * r, h.ncols());
        for k in 0..r {
            c.set_row(k, &(h.row(k) / falling(k, k)));
        }
        let rest = h.rows(r, r) - &self.low_at_one * c.rows(0, r);
        let high = self
            .high_at_one
            .solve(&rest)
            .ok_or_else(|| format!("the Hermite basis of degree {} is singular", 2 * r - 1))?;
        c.rows_mut(r, r).copy_from(&high);
        Ok(c)
    }

    /// Q, with ∫₀¹ (dʳp/dτʳ)² dτ = hᵀ Q h: Mᵀ H M, M the matrix taking h to the coefficients and
    /// H their Gram matrix, Hⱼₗ = ∫₀¹ (dʳτʲ/dτʳ)(dʳτˡ/dτʳ) dτ.
    pub(super) fn cost(&self) -> Result<DMatrix<f64>, String> {
        let (r, width) = (self.r, 2 * self.r);
        let m = self.coefficients(&DMatrix::identity(width, width))?;
        let h = DMatrix::from_fn(width, width, |j, l| {
            if j < r || l < r {
                0.0
            } else {
                falling(j, r) * falling(l, r) / (j + l - 2 * r + 1) as f64
            }
        });
        Ok(m.transpose() * h * m)
    }
}

/// The k-th derivative in τ at τ = 1 of Σ c_j τʲ: Σ j⋯(j − k + 1) c_j, summed compensated, as
/// the terms cancel on long segments (the value, k = 0, is then right to its own rounding).
pub(super) fn derivative_at_one(coefficients: &[f64], k: usize) -> f64 {
    compensated_sum(coefficients.iter().enumerate().map(|(j, c)| falling(j, k) * c))
}

/// Σ values, compensated (Neumaier): exact but for the rounding of the result, for a few terms
/// that cancel.
fn compensated_sum(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut lost) = (0.0_f64, 0.0);
    for value in values {
        let next = sum + value;
        lost += if sum.abs() >= value.abs() {
            (sum - next) + value
        } else {
            (value - next) + sum
        };
        sum = next;
    }
    sum + lost
}

/// j (j − 1) … (j − k + 1): the factor of τ^(j−k) in the k-th derivative of τʲ (0 if k > j).
pub(super) fn falling(j: usize, k: usize) -> f64 {
    if k > j {
        0.0
    } else {
        (j - k + 1..=j).map(|m| m as f64).product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn falling_factorials() {
        assert_eq!(falling(5, 0), 1.0);
        assert_eq!(falling(5, 2), 20.0);
        assert_eq!(falling(3, 3), 6.0);
        assert_eq!(falling(2, 3), 0.0);
    }

    /// The k-th τ-derivative of Σ c_j τʲ at τ.
    fn derivative(coefficients: &[f64], k: usize, tau: f64) -> f64 {
        (k..coefficients.len())
            .map(|j| coefficients[j] * falling(j, k) * tau.powi((j - k) as i32))
            .sum()
    }

    #[test]
    fn the_coefficients_reproduce_the_hermite_data_and_the_cost() {
        for r in [3, 4] {
            let basis = Basis::new(r).expect("regular");
            let h = DMatrix::from_fn(2 * r, 1, |a, _| [0.3, -1.2, 2.0, 0.7, -0.4, 1.1, 0.9, -2.5][a]);
            let c: Vec<f64> = basis.coefficients(&h).expect("regular").iter().copied().collect();
            for k in 0..r {
                assert!(
                    (derivative(&c, k, 0.0) - h[k]).abs() < 1e-12,
                    "r = {r}, derivative {k} at 0"
                );
                assert!(
                    (derivative(&c, k, 1.0) - h[r + k]).abs() < 1e-12,
                    "r = {r}, derivative {k} at 1"
                );
                assert!(
                    (derivative_at_one(&c, k) - h[r + k]).abs() < 1e-12,
                    "r = {r}, derivative {k} at 1"
                );
            }
            // ∫₀¹ (dʳp/dτʳ)² dτ by Simpson's rule on 2000 cells (exact to 1e-12 for these degrees).
            let cells = 2000;
            let integral: f64 = (0..=cells)
                .map(|i| {
                    let weight = if i == 0 || i == cells { 1.0 } else { [2.0, 4.0][i % 2] };
                    weight * derivative(&c, r, i as f64 / cells as f64).powi(2)
                })
                .sum::<f64>()
                / (3.0 * cells as f64);
            let quadratic = (h.transpose() * basis.cost().expect("regular") * &h)[(0, 0)];
            assert!(
                (integral - quadratic).abs() < 1e-9 * integral,
                "r = {r}: {integral} vs {quadratic}"
            );
        }
    }
}
