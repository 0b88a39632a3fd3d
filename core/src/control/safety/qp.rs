//! The filter's QP, solved by one Clarabel solver kept for the filter's life: the QP has the same
//! shape at every sample, so the solver's set-up (the KKT matrix, its ordering and symbolic
//! factorisation, every buffer) is made once and only the numbers change.
//!
//! Clarabel's own data updates keep the equilibration (Ruiz scaling) computed for the first
//! problem, so an updated solver would answer each sample differently from a fresh one, and
//! depending on the samples before. Each sample's data is instead scaled afresh, as a new solver
//! scales it, and swapped in: every answer is bit for bit a fresh solver's.

use std::fmt;

use clarabel::algebra::CscMatrix;
use clarabel::solver::traits::ProblemData;
use clarabel::solver::{
    DefaultEquilibrationData, DefaultProblemData, DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver,
    NonnegativeConeT, SolverStatus,
};

use super::{Problem, SLACK_COST};

/// a (4), then s_hi (4), s_lo (4).
const N: usize = 12;
/// The barrier conditions (2 a channel) and the slacks' s ≥ 0; the rotors' rows follow.
const ROTOR_ROWS_START: usize = 16;

/// The QP's data, built in place each sample, and the solver kept for it.
pub(super) struct Qp {
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    kept: Option<Kept>,
}

/// A solver made for one sparsity pattern of A (the rotors' structural zeros and whether Ω has a
/// maximum fix it, so in practice one per filter).
struct Kept {
    solver: DefaultSolver,
    settings: DefaultSettings<f64>,
    /// P, the same for every problem.
    p: CscMatrix<f64>,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    /// Clarabel kept the problem's shape (presolve dropped no row with an infinite bound), so
    /// that another problem of that shape can be swapped in.
    reusable: bool,
    /// Scaled values of P or A on their way into the solver.
    values: Vec<f64>,
}

impl Default for Qp {
    fn default() -> Self {
        Self {
            q: Vec::new(),
            a: CscMatrix::zeros((0, N)),
            b: Vec::new(),
            kept: None,
        }
    }
}

/// A clone makes its own solver when it first needs one (Clarabel's is not `Clone`); the answers
/// do not depend on it.
impl Clone for Qp {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl fmt::Debug for Qp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Qp").field("solver", &self.kept.is_some()).finish()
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
        if !self.reload() {
            self.kept = Some(Kept::new(&self.q, &self.a, &self.b)?);
        }
        let solver = &mut self.kept.as_mut()?.solver;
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

    /// Load the assembled problem into the kept solver; false if there is none for its shape.
    fn reload(&mut self) -> bool {
        match &mut self.kept {
            Some(kept) if kept.reusable && kept.colptr == self.a.colptr && kept.rowval == self.a.rowval => {
                kept.load(&self.q, &self.a, &self.b)
            }
            _ => false,
        }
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

impl Kept {
    /// A new solver for (q, A, b), set up by Clarabel from scratch.
    fn new(q: &[f64], a: &CscMatrix<f64>, b: &[f64]) -> Option<Self> {
        // Without iterative refinement: as accurate against a tightly solved reference, and a
        // third of a solve's time saved (core/benches/filter.rs).
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .iterative_refinement_enable(false)
            .build()
            .ok()?;
        let cones = [NonnegativeConeT(b.len())];
        let p = objective_matrix();
        let solver = DefaultSolver::new(&p, q, a, b, &cones, settings.clone()).ok()?;
        Some(Self {
            p,
            reusable: solver.is_data_update_allowed() && solver.data.m == b.len(),
            solver,
            settings,
            colptr: a.colptr.clone(),
            rowval: a.rowval.clone(),
            values: Vec::new(),
        })
    }

    /// Swap in the problem (q, A, b), of the solver's shape, scaled as a fresh solver would scale
    /// it. False if Clarabel would change its shape (presolve drops rows with infinite bounds):
    /// a new solver is then needed.
    fn load(&mut self, q: &[f64], a: &CscMatrix<f64>, b: &[f64]) -> bool {
        let cones = [NonnegativeConeT(b.len())];
        let mut data = DefaultProblemData::new(&self.p, q, a, b, &cones, &self.settings);
        if data.m != b.len() {
            return false;
        }
        data.equilibrate(&self.solver.cones, &self.settings);
        let solver = &mut self.solver;
        solver.data = data;
        // update_P and update_A copy values into the KKT system scaled by the solver's
        // equilibration: with the identity there for the moment they go in as they are.
        let scaling = std::mem::replace(
            &mut solver.data.equilibration,
            DefaultEquilibrationData::new(N, b.len()),
        );
        self.values.clone_from(&solver.data.P.nzval);
        let loaded = solver.update_P(&self.values).is_ok() && {
            self.values.clone_from(&solver.data.A.nzval);
            solver.update_A(&self.values).is_ok()
        };
        solver.data.equilibration = scaling;
        loaded
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::Channel;
    use crate::plant::{Attitude, State, Vehicle};

    /// A problem for the default vehicle in level flight, Ω ≤ `max_speed` (rad/s).
    fn problem(nominal: [f64; 4], upper: [f64; 4], lower: [f64; 4], max_speed: Option<f64>) -> Problem {
        let model = Vehicle::default();
        let attitude = Attitude::of(&State::zeros());
        let input_gains = Channel::ALL.map(|c| model.coefficients().input_gain(c, &attitude));
        Problem {
            input_gains,
            nominal,
            upper,
            lower,
            rotors: super::super::rotor_rows(&model, &input_gains),
            rotor_range: (0.0, max_speed.map(|w| w * w)),
        }
    }

    fn bits(answer: Option<([f64; 4], f64)>) -> ([u64; 4], u64) {
        let (a, violation) = answer.expect("solved");
        (a.map(f64::to_bits), violation.to_bits())
    }

    #[test]
    fn a_kept_solver_answers_every_problem_of_a_sequence_as_a_fresh_one_bit_for_bit() {
        // Accelerations: roll, pitch, yaw, altitude (z down: hover is about −9.8).
        let pushing = problem(
            [3.0, -2.0, 0.5, -9.0],
            [1.0, 10.0, 10.0, 0.0],
            [-10.0, -1.0, -10.0, -20.0],
            Some(400.0),
        );
        // Other magnitudes (so another equilibration), and no roll acceleration meets both of its
        // conditions: the slacks are used.
        let conflicting = problem(
            [40.0, -35.0, 1.5, -25.0],
            [-5.0, 50.0, 2.0, -1.0],
            [5.0, -50.0, -2.0, -30.0],
            Some(400.0),
        );
        let unlimited = problem(
            [3.0, -2.0, 0.5, -9.0],
            [1.0, 10.0, 10.0, 0.0],
            [-10.0, -1.0, -10.0, -20.0],
            None,
        );
        // Clarabel's presolve drops the row of an infinite bound: another shape.
        let open = problem(
            [3.0, -2.0, 0.5, -9.0],
            [1.0, 10.0, f64::INFINITY, 0.0],
            [-10.0, -1.0, -10.0, -20.0],
            Some(400.0),
        );
        let sequence = [
            &pushing,
            &conflicting,
            &pushing,
            &open,
            &pushing,
            &unlimited,
            &conflicting,
            &conflicting,
        ];
        let is_open = |p: &Problem| p.upper.iter().any(|v| v.is_infinite());
        let mut kept = Qp::default();
        for (k, p) in sequence.into_iter().enumerate() {
            let fresh = bits(Qp::default().solve(p));
            let same_shape =
                k > 0 && p.rotor_range == sequence[k - 1].rotor_range && !is_open(p) && !is_open(sequence[k - 1]);
            kept.assemble(p);
            assert_eq!(
                kept.reload(),
                same_shape,
                "problem {k} reuses the solver iff its shape is the last one's"
            );
            assert_eq!(bits(kept.solve(p)), fresh, "problem {k}");
        }
        let (_, violation) = kept.solve(&conflicting).unwrap();
        assert!(violation > 1.0, "the conflicting problem uses its slacks: {violation}");
    }

    #[test]
    fn a_filter_stays_send_clone_and_debug_with_its_solver() {
        fn campaign_worker_ready<T: Send + Clone + fmt::Debug>() {}
        campaign_worker_ready::<super::super::SafetyFilter>();
    }

    #[test]
    fn a_clone_solves_as_the_original() {
        let p = problem(
            [3.0, -2.0, 0.5, -9.0],
            [1.0, 10.0, 10.0, 0.0],
            [-10.0, -1.0, -10.0, -20.0],
            Some(400.0),
        );
        let mut original = Qp::default();
        let first = bits(original.solve(&p));
        let mut clone = original.clone();
        assert!(clone.kept.is_none(), "a clone makes its own solver");
        assert_eq!((bits(clone.solve(&p)), bits(original.solve(&p))), (first, first));
    }
}
