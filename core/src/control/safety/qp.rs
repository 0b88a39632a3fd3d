//! The filter's QP in Clarabel's form, built straight into compressed columns: its sparsity is
//! the same at every sample, only the numbers change.

use std::fmt;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

use super::{Problem, SLACK_COST};

/// a (4), then s_hi (4), s_lo (4).
const N: usize = 12;
/// The barrier conditions (2 a channel) and the slacks' s ≥ 0; the rotors' rows follow.
const ROTOR_ROWS_START: usize = 16;

/// The QP's data, built in place each sample.
#[derive(Clone)]
pub(super) struct Qp {
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
}

impl Default for Qp {
    fn default() -> Self {
        Self {
            q: Vec::new(),
            a: CscMatrix::zeros((0, N)),
            b: Vec::new(),
        }
    }
}

impl fmt::Debug for Qp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Qp").field("rows", &self.b.len()).finish()
    }
}

/// P = diag(1, 1, 1, 1, 1e-6, …): a small quadratic cost on the slacks keeps the problem
/// strictly convex. Upper triangular, as Clarabel takes it.
fn objective_matrix() -> CscMatrix<f64> {
    let diagonal = (0..N).map(|j| if j < 4 { 1.0 } else { 1e-6 }).collect();
    CscMatrix::new(N, N, (0..=N).collect(), (0..N).collect(), diagonal)
}

impl Qp {
    /// Solve min ½‖a − a_nom‖² + SLACK_COST Σ s subject to a − s_hi ≤ upper, −a − s_lo ≤ −lower,
    /// s ≥ 0, and the rotors' limits (hard: they are physics). Returns a and the largest slack,
    /// or None if the solver fails.
    pub(super) fn solve(&mut self, problem: &Problem) -> Option<([f64; 4], f64)> {
        self.assemble(problem);
        let settings = DefaultSettingsBuilder::default().verbose(false).build().ok()?;
        let cones = [NonnegativeConeT(self.b.len())];
        let mut solver = DefaultSolver::new(&objective_matrix(), &self.q, &self.a, &self.b, &cones, settings).ok()?;
        solver.solve();
        let x = &solver.solution.x;
        let solved = matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        );
        if !solved || !x.iter().all(|v| v.is_finite()) {
            return None;
        }
        let accelerations = std::array::from_fn(|j| x[j]);
        let violation = x[4..].iter().fold(0.0_f64, |worst, s| worst.max(*s));
        Some((accelerations, violation))
    }

    /// q, A and b of `problem`, in Clarabel's form: A in compressed columns without its zeros,
    /// rows in the order barrier conditions (upper and lower per channel), s ≥ 0, then per rotor
    /// Ω² ≥ Ω_min² and (if there is a maximum) Ω² ≤ Ω_max².
    fn assemble(&mut self, problem: &Problem) {
        let (min, max) = problem.rotor_range;
        let per_rotor = 1 + usize::from(max.is_some());
        // Ω² is thousands of rad²/s² per unit of acceleration: each row is scaled to unit norm,
        // so that the solver sees every condition alike.
        let scales = problem.rotors.map(|row| row.iter().map(|v| v * v).sum::<f64>().sqrt());
        self.q.clear();
        self.q.extend(problem.nominal.map(|v| -v));
        self.q.extend([SLACK_COST; N - 4]);
        self.b.clear();
        for j in 0..4 {
            self.b.extend([problem.upper[j], -problem.lower[j]]);
        }
        self.b.extend([0.0; N - 4]);
        for scale in scales {
            self.b.push(-min / scale);
            self.b.extend(max.map(|max| max / scale));
        }
        let a = &mut self.a;
        (a.m, a.n) = (self.b.len(), N);
        a.colptr.clear();
        a.rowval.clear();
        a.nzval.clear();
        a.colptr.push(0);
        for j in 0..4 {
            entry(a, 2 * j, 1.0);
            entry(a, 2 * j + 1, -1.0);
            for (k, (row, scale)) in problem.rotors.iter().zip(scales).enumerate() {
                let at = ROTOR_ROWS_START + per_rotor * k;
                entry(a, at, -row[j] / scale);
                if max.is_some() {
                    entry(a, at + 1, row[j] / scale);
                }
            }
            a.colptr.push(a.nzval.len());
        }
        // s_hi of channel j relaxes its upper condition (row 2j), s_lo its lower (row 2j + 1).
        for (first, slack_rows) in [(0, 8), (1, 12)] {
            for j in 0..4 {
                entry(a, 2 * j + first, -1.0);
                entry(a, slack_rows + j, -1.0);
                a.colptr.push(a.nzval.len());
            }
        }
    }
}

/// Append A's entry at `row` of the column being built, unless it is zero.
fn entry(a: &mut CscMatrix<f64>, row: usize, value: f64) {
    if value != 0.0 {
        a.rowval.push(row);
        a.nzval.push(value);
    }
}
