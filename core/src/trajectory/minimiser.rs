//! The coefficients of the minimum-jerk and minimum-snap splines ([`super::Spline`]): the
//! interior waypoints' derivatives that minimise the cost, from one sparse symmetric positive
//! definite system, each piece then in its Hermite form ([`super::hermite`]).

use super::hermite::{Basis, derivative_at_one, falling};
use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};
use nalgebra::DMatrix;

/// Per segment, per axis, the 2r coefficients c_j of Σ c_j τʲ (m), lowest power first.
pub(super) type Pieces = Vec<[Vec<f64>; 3]>;

/// Corrections after the first solution (see [`solve`]).
const REFINEMENTS: usize = 2;

/// The coefficients of the order-r spline through `points` at `times` (validated: at least two,
/// finite, strictly increasing), per segment, per axis.
///
/// Give each interior waypoint one value of each derivative 1..r − 1, shared by the pieces either
/// side, and zero at the ends: the spline passes through every waypoint and is continuous up to
/// order r − 1 by construction, and those r − 1 derivatives per interior waypoint and axis are the
/// unknowns. The cost, Σᵢ Tᵢ^(1−2r) hᵢᵀ Q hᵢ over the pieces' Hermite data in τ
/// ([`Basis::cost`]), is a quadratic in them, and positive definite: a piece of zero cost has
/// degree < r, and one whose value and derivatives up to r − 1 vanish at an end is zero. So the
/// minimiser is the one solution of "gradient = 0", which are the conditions of [`super::Spline`]:
/// by parts, the cost's derivative in the k-th derivative at a waypoint is 2(−1)^(r−1−k) times the
/// jump of derivative 2r − 1 − k there, so it vanishes exactly when derivatives r..2r − 2 are
/// continuous.
///
/// A segment couples only its two ends, so the matrix is block tridiagonal in blocks of r − 1: a
/// band 2r − 3 wide either side of the diagonal. A band fills in only within itself, so
/// clarabel's sparse LDLᵀ (QDLDL) in the natural order factors it in time and memory linear in the
/// waypoints, and being positive definite it needs no pivoting. It is the same matrix for x, y and
/// z, and for every correction: it is factored once.
///
/// Scaling: waypoint w's k-th derivative is the unknown uₖ = s^(k−r+½) p⁽ᵏ⁾(t_w), s = min(Tᵢ₋₁, Tᵢ)
/// the shorter segment's time. A piece's share of the cost is then ĥᵀ Q ĥ with ĥₖ = (Tᵢ/s)^(k−r+½)
/// uₖ at a free end, and (Tᵢ/s)^(k−r+½) ≤ 1: every entry of the matrix is an entry of Q times
/// factors ≤ 1, the shorter segment at each waypoint giving exactly Q, whatever the segment times
/// (tested from 0.1 s to 50 s).
///
/// Accuracy: the matrix is assembled from Q, whose entries cancel, and a piece's high
/// coefficients come from its Hermite data by cancellation too, so one solution meets the
/// conditions only to about 10⁻⁵ of their terms for r = 4. So each pass solves for a correction: the
/// conditions' residuals (values at both ends of every piece, rest at both ends, the jumps of
/// derivatives 1..2r − 2) are computed from the coefficients themselves, and the correction is the
/// spline of those residuals as data, found as above, the jumps 1..r − 1 put into its Hermite data
/// and the jumps r..2r − 2 into the gradient it must have. The first pass, from zero, is the
/// solution; [`REFINEMENTS`] more bring the residuals to the rounding of the coefficients (one
/// leaves 10⁻¹⁴ of the terms on segment times from 0.1 s to 50 s, two 10⁻¹⁶).
pub(super) fn solve(points: &[[f64; 3]], times: &[f64], r: usize) -> Result<Pieces, String> {
    let durations: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let basis = Basis::new(r)?;
    let mut factors = factorise(&band(&basis.cost()?, &durations, r), r)?;
    let mut pieces: Pieces = vec![std::array::from_fn(|_| vec![0.0; 2 * r]); durations.len()];
    for _ in 0..=REFINEMENTS {
        let residual = residual(&pieces, points, &durations, r);
        let correction = correction(&basis, factors.as_mut(), &residual, &durations, times)?;
        for (piece, correction) in pieces.iter_mut().zip(correction) {
            for (c, d) in piece.iter_mut().zip(correction) {
                c.iter_mut().zip(d).for_each(|(c, d)| *c += d);
            }
        }
    }
    // What rounding left of each value at τ = 1 goes to the piece's largest coefficient after c₀:
    // it moves the sum by exactly that, and each derivative at τ = 1 by about its own rounding.
    for (i, piece) in pieces.iter_mut().enumerate() {
        for (c, point) in piece.iter_mut().zip(points[i + 1]) {
            let largest = (1..2 * r)
                .max_by(|&a, &b| c[a].abs().total_cmp(&c[b].abs()))
                .unwrap_or(1);
            c[largest] += point - derivative_at_one(c, 0);
        }
    }
    Ok(pieces)
}

/// What the pieces miss, per axis: `values`, per segment, its value's shortfall at τ = 0 then at
/// τ = 1 (m); `rest`, the derivatives 1..r − 1 at the first then the last waypoint, negated, in
/// their pieces' τ; `jumps`, per interior waypoint, −(p⁽ᵏ⁾(t⁻) − p⁽ᵏ⁾(t⁺)) sᵏ for k = 1..2r − 2.
struct Residual {
    values: Vec<[f64; 2]>,
    rest: Vec<f64>,
    jumps: Vec<f64>,
}

fn residual(pieces: &Pieces, points: &[[f64; 3]], durations: &[f64], r: usize) -> [Residual; 3] {
    let last = durations.len() - 1;
    std::array::from_fn(|axis| Residual {
        values: (0..=last)
            .map(|i| {
                let c = &pieces[i][axis];
                [points[i][axis] - c[0], points[i + 1][axis] - derivative_at_one(c, 0)]
            })
            .collect(),
        rest: (1..r)
            .map(|k| -pieces[0][axis][k] * falling(k, k))
            .chain((1..r).map(|k| -derivative_at_one(&pieces[last][axis], k)))
            .collect(),
        jumps: (1..=last)
            .flat_map(|w| {
                let (before, after) = (durations[w - 1], durations[w]);
                let shortest = before.min(after);
                let (left, right) = (&pieces[w - 1][axis], &pieces[w][axis]);
                (1..=2 * r - 2).map(move |k| {
                    right[k] * falling(k, k) * (shortest / after).powi(k as i32)
                        - derivative_at_one(left, k) * (shortest / before).powi(k as i32)
                })
            })
            .collect(),
    })
}

/// The pieces with `residual`'s values, rest and jumps: the unknowns carry the jumps r..2r − 2,
/// as the gradient they give (the gradient is affine in them, its linear part the factored
/// matrix). `factors` is `None` when there is no interior waypoint: the data then fix the pieces.
fn correction(
    basis: &Basis,
    factors: Option<&mut QDLDLFactorisation>,
    residual: &[Residual; 3],
    durations: &[f64],
    times: &[f64],
) -> Result<Pieces, String> {
    let r = basis.order();
    let zero = vec![vec![0.0; (r - 1) * (durations.len() - 1)]; 3];
    let Some(factors) = factors else {
        return pieces(basis, residual, &zero, durations, times);
    };
    // The gradient of the pieces with zero unknowns, and the one the correction must have: the
    // jumps r..2r − 2 of the residual, in the gradient's form (see `half_gradient`).
    let mut unknowns = half_gradient(&pieces(basis, residual, &zero, durations, times)?, durations, r);
    for (axis, gradient) in unknowns.iter_mut().enumerate() {
        for (w, gradient) in gradient.chunks_mut(r - 1).enumerate() {
            let shortest = durations[w].min(durations[w + 1]);
            for (k, gradient) in (1..r).zip(gradient) {
                let jump = residual[axis].jumps[w * (2 * r - 2) + 2 * r - 2 - k];
                *gradient = sign(r, k) * jump / (shortest.powi(r as i32 - 1) * shortest.sqrt()) - *gradient;
            }
        }
        factors.solve(gradient);
    }
    pieces(basis, residual, &unknowns, durations, times)
}

/// The pieces of the data `residual` and the `unknowns` (per axis, scaled as [`solve`] says), from
/// their Hermite data ([`datum`]). An error, naming the segment, if a coefficient is not finite.
fn pieces(
    basis: &Basis,
    residual: &[Residual; 3],
    unknowns: &[Vec<f64>],
    durations: &[f64],
    times: &[f64],
) -> Result<Pieces, String> {
    let r = basis.order();
    (0..durations.len())
        .map(|i| {
            let h = DMatrix::from_fn(2 * r, 3, |a, axis| datum(&residual[axis], &unknowns[axis], durations, r, i, a));
            let c = basis.coefficients(&h)?;
            let piece: [Vec<f64>; 3] = std::array::from_fn(|axis| c.column(axis).iter().copied().collect());
            if piece.iter().flatten().all(|c| c.is_finite()) {
                return Ok(piece);
            }
            let (start, end) = (times[i], times[i + 1]);
            Err(format!(
                "the spline's coefficients overflow on segment {i} ({start} s to {end} s): try segment times closer in scale"
            ))
        })
        .collect()
}

/// Entry `a` of segment i's Hermite data in τ (derivative a at τ = 0 for a < r, a − r at τ = 1):
/// a value or a derivative at an end from `residual`; at an interior waypoint Tᵏ p⁽ᵏ⁾ of the
/// unknown, T^(r−½) (T/s)^(k−r+½) u, plus on the piece before the waypoint the residual's jump.
fn datum(residual: &Residual, unknowns: &[f64], durations: &[f64], r: usize, i: usize, a: usize) -> f64 {
    let (waypoint, k) = (i + a / r, a % r);
    if k == 0 {
        return residual.values[i][a / r];
    }
    if waypoint == 0 || waypoint == durations.len() {
        return residual.rest[(r - 1) * (waypoint / durations.len()) + k - 1];
    }
    let duration = durations[i];
    let unknown = unknowns[(waypoint - 1) * (r - 1) + k - 1];
    let shared = duration.powi(r as i32 - 1) * duration.sqrt() * factor(durations, i, waypoint, k, r) * unknown;
    if a < r {
        return shared;
    }
    let ratio = duration / durations[waypoint - 1].min(durations[waypoint]);
    shared + ratio.powi(k as i32) * residual.jumps[(waypoint - 1) * (2 * r - 2) + k - 1]
}

/// (Tᵢ/s)^(k−r+½), s the shorter segment's time at the interior `waypoint`, an end of segment i:
/// what takes its k-th unknown to ĥₖ of the segment.
fn factor(durations: &[f64], i: usize, waypoint: usize, k: usize, r: usize) -> f64 {
    let ratio = durations[i] / durations[waypoint - 1].min(durations[waypoint]);
    ratio.powi(k as i32 - r as i32) * ratio.sqrt()
}

/// Half the cost's gradient in the unknowns, per axis, from the pieces' jumps: at an interior
/// waypoint, (−1)^(r−1−k) s^(r−½−k) (p⁽ʲ⁾(t⁻) − p⁽ʲ⁾(t⁺)) with j = 2r − 1 − k.
fn half_gradient(pieces: &Pieces, durations: &[f64], r: usize) -> Vec<Vec<f64>> {
    (0..3)
        .map(|axis| {
            (1..durations.len())
                .flat_map(|w| {
                    let (before, after) = (durations[w - 1], durations[w]);
                    let shortest = before.min(after);
                    let (left, right) = (&pieces[w - 1][axis], &pieces[w][axis]);
                    (1..r).map(move |k| {
                        let j = 2 * r - 1 - k;
                        // Each side's τ-derivative times (s/T)ʲ: the jump times sʲ.
                        let jump = derivative_at_one(left, j) * (shortest / before).powi(j as i32)
                            - right[j] * falling(j, j) * (shortest / after).powi(j as i32);
                        sign(r, k) * jump / (shortest.powi(r as i32 - 1) * shortest.sqrt())
                    })
                })
                .collect()
        })
        .collect()
}

/// (−1)^(r−1−k).
fn sign(r: usize, k: usize) -> f64 {
    if (r - 1 - k).is_multiple_of(2) { 1.0 } else { -1.0 }
}

/// The matrix of the cost in the unknowns, Σ over the pieces of their share of Q (see [`solve`]):
/// its upper band, 2r − 3 above the diagonal, per column c the rows c − 2r + 3..=c at
/// band[c·(2r − 2) + c − row].
fn band(q: &DMatrix<f64>, durations: &[f64], r: usize) -> Vec<f64> {
    let mut band = vec![0.0; (r - 1) * (durations.len() - 1) * (2 * r - 2)];
    for i in 0..durations.len() {
        // The entries of the piece's Hermite data that are unknowns: entry, unknown, factor.
        let free: Vec<(usize, usize, f64)> = (0..2 * r)
            .filter_map(|a| {
                let (waypoint, k) = (i + a / r, a % r);
                (k > 0 && waypoint > 0 && waypoint < durations.len()).then(|| {
                    (
                        a,
                        (waypoint - 1) * (r - 1) + k - 1,
                        factor(durations, i, waypoint, k, r),
                    )
                })
            })
            .collect();
        for &(a, row, factor_a) in &free {
            for &(b, column, factor_b) in &free {
                if column >= row {
                    band[column * (2 * r - 2) + column - row] += factor_a * q[(a, b)] * factor_b;
                }
            }
        }
    }
    band
}

/// The band ([`band`]) factored by LDLᵀ, or `None` if it is empty (no interior waypoint). An
/// error if it is not numerically positive definite, naming the waypoint where that shows.
fn factorise(band: &[f64], r: usize) -> Result<Option<QDLDLFactorisation>, String> {
    let (width, n) = (2 * r - 2, band.len() / (2 * r - 2));
    if n == 0 {
        return Ok(None);
    }
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for column in 0..n {
        for row in (column + 1).saturating_sub(width)..=column {
            rowval.push(row);
            nzval.push(band[column * width + column - row]);
        }
        colptr.push(rowval.len());
    }
    let settings = QDLDLSettings {
        perm: Some((0..n).collect()),
        regularize_enable: false,
        ..QDLDLSettings::default()
    };
    let factors =
        QDLDLFactorisation::new(&CscMatrix::new(n, n, colptr, rowval, nzval), Some(settings)).map_err(|e| {
            format!("the spline's linear system could not be factored ({e}): try segment times closer in scale")
        })?;
    match factors.D.iter().position(|d| !(*d > 0.0 && d.is_finite())) {
        Some(index) => Err(format!(
            "the spline's linear system is not positive definite at waypoint {} (numerical breakdown): try segment times closer in scale",
            index / (r - 1) + 1
        )),
        None => Ok(Some(factors)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Σ_j j⋯(j − k + 1)|c_j|: the size of the terms of the k-th derivative at τ = 1.
    fn terms(c: &[f64], k: usize) -> f64 {
        c.iter().enumerate().map(|(j, c)| falling(j, k) * c.abs()).sum()
    }

    #[test]
    fn four_thousand_waypoints_give_pieces_through_them_continuous_up_to_order_two_r_minus_two() {
        // Several metres between waypoints, segment times cycling through 0.1 s to 50 s.
        let count = 4000;
        let points: Vec<[f64; 3]> = (0..count)
            .map(|k| {
                let k = k as f64;
                [
                    5.0 * (0.7 * k).sin(),
                    3.0 * (1.3 * k).cos(),
                    1.0 + 0.5 * (0.37 * k).sin(),
                ]
            })
            .collect();
        let cycle = [1.0, 0.1, 2.5, 50.0, 0.4, 1.7, 0.1, 8.0];
        let mut times = vec![0.0];
        for k in 1..count {
            times.push(times[k - 1] + cycle[k % cycle.len()]);
        }
        for r in [3, 4] {
            let pieces = solve(&points, &times, r).expect("valid");
            assert_eq!(pieces.len(), count - 1);
            for axis in 0..3 {
                for (i, piece) in pieces.iter().enumerate() {
                    let c = &piece[axis];
                    assert_eq!(c[0], points[i][axis], "r = {r}, segment {i}");
                    let end = derivative_at_one(c, 0) - points[i + 1][axis];
                    assert!(end.abs() <= 1e-15 * terms(c, 0), "r = {r}, segment {i}: {end}");
                }
                // At rest at both ends.
                assert!(pieces[0][axis][1..r].iter().all(|c| *c == 0.0), "r = {r}, axis {axis}");
                let last = &pieces[count - 2][axis];
                for k in 1..r {
                    let at_end = derivative_at_one(last, k);
                    assert!(at_end.abs() < 1e-14 * terms(last, k), "r = {r}, axis {axis}: {at_end}");
                }
                // Derivative k in t from each side, times sᵏ, against the size of its terms.
                for i in 1..count - 1 {
                    let (before, after) = (times[i] - times[i - 1], times[i + 1] - times[i]);
                    let shortest = before.min(after);
                    let (left, right) = (&pieces[i - 1][axis], &pieces[i][axis]);
                    for k in 1..=2 * r - 2 {
                        let (scale_left, scale_right) =
                            ((shortest / before).powi(k as i32), (shortest / after).powi(k as i32));
                        let l = derivative_at_one(left, k) * scale_left;
                        let r_ = right[k] * falling(k, k) * scale_right;
                        let size = terms(left, k) * scale_left + terms(right, k) * scale_right;
                        assert!(
                            (l - r_).abs() < 1e-14 * size,
                            "r = {r}, waypoint {i}, axis {axis}, derivative {k}: {l} vs {r_}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn two_waypoints_give_the_rest_to_rest_polynomial() {
        let pieces = solve(&[[0.0; 3], [1.0, 2.0, -1.0]], &[1.0, 3.0], 4).expect("valid");
        // 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷, the rest-to-rest septic, times 2 along y.
        let expected = [0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0];
        for (c, e) in pieces[0][1].iter().zip(expected) {
            assert!((c - 2.0 * e).abs() < 1e-10, "{:?}", pieces[0][1]);
        }
    }
}
