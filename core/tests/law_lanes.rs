//! The sliding law over lanes: W runs' inputs at once, each lane its own gains, errors and
//! barrier, have the same bits as each run's alone, and the lanes outside their barrier are the
//! runs whose law fails, at every lane width the CPU has and for every law.

use pulp::{Simd, WithSimd};
use quadviz_core::control::{Barrier, DisturbanceTerm, Errors, Gains, Law, OutsideBarrier, SlidingLaw, Slope};
use quadviz_core::lanes::Gather;
use quadviz_core::reference::ReferenceSample;

#[path = "support/widths.rs"]
mod widths;
use widths::at_every_width;

/// One run's channel at one sample.
#[derive(Clone, Copy)]
struct Case {
    gains: Gains,
    twisting: f64,
    y: [f64; 2],
    reference: ReferenceSample,
    slope: Slope,
    terms: [f64; 3],
    barrier: Barrier,
}

/// Gains, errors and barriers around the paper's, a fifth of them outside the barrier, with
/// σ = 0 and η1 = 0 exactly in some (where sgn and the barrier's side switch).
fn cases(n: usize) -> Vec<Case> {
    let mut state = 0xd1b5_4a32_d192_ed03_u64;
    let mut uniform = move |lo: f64, hi: f64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    (0..n)
        .map(|i| {
            let gains = Gains {
                phi: uniform(0.05, 0.2),
                k1: uniform(2.0, 4.0),
                k2: uniform(3.0, 5.0),
                ..Gains::paper(uniform(1.0, 3.0), uniform(3.0, 6.0), uniform(0.5, 1.5))
            };
            let barrier = Barrier {
                below: uniform(0.1, 0.3),
                above: uniform(0.1, 0.3),
            };
            let value = uniform(-0.2, 0.2);
            let y = match i % 7 {
                0 => value,
                _ => value + uniform(-0.35, 0.35),
            };
            let rate = uniform(-1.0, 1.0);
            let slope = Slope {
                c1: gains.c1,
                compensation: if i % 3 == 0 { uniform(0.0, 2.0) } else { 0.0 },
                rate: if i % 3 == 0 { uniform(-1.0, 1.0) } else { 0.0 },
            };
            // σ = λ η1 + η2 = 0 exactly where η1 = 0 and ẏ = ẏ_d.
            let y_rate = if i % 7 == 0 { rate } else { rate + uniform(-2.0, 2.0) };
            Case {
                gains,
                twisting: uniform(-1.0, 1.0),
                y: [y, y_rate],
                reference: ReferenceSample {
                    value,
                    rate,
                    acceleration: uniform(-1.0, 1.0),
                },
                slope,
                terms: [uniform(-20.0, 20.0), uniform(-2.0, 2.0), uniform(-1.0, 1.0)],
                barrier,
            }
        })
        .collect()
}

fn law(kind: Law, case: &Case, disturbance_term: DisturbanceTerm, signed: bool) -> SlidingLaw {
    SlidingLaw {
        law: kind,
        gains: case.gains,
        disturbance_term,
        signed_barrier_term: signed,
        twisting: case.twisting,
    }
}

/// A run's input alone: Ok(u), or the barrier it left.
fn alone(kind: Law, term: DisturbanceTerm, signed: bool, case: &Case) -> Result<u64, OutsideBarrier> {
    let slope = case.slope.c1 + case.slope.compensation;
    let errors = Errors::new(case.y[0], case.y[1], &case.reference, slope);
    let [f, g, _] = case.terms;
    law(kind, case, term, signed)
        .input(&errors, &case.slope, f, g, case.reference.acceleration, &case.barrier)
        .map(f64::to_bits)
}

/// Every case's input, W at a time in the lanes of `S`: the bits, or none where outside.
struct InLanes<'a> {
    kind: Law,
    term: DisturbanceTerm,
    signed: bool,
    cases: &'a [Case],
}

impl WithSimd for InLanes<'_> {
    type Output = Vec<Option<u64>>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let width = S::F64_LANES;
        let mut out = Vec::with_capacity(self.cases.len());
        for group in self.cases.chunks_exact(width) {
            let case = |lane: usize| &group[lane];
            let law = SlidingLaw::gather(simd, |lane| SlidingLaw {
                law: self.kind,
                gains: case(lane).gains,
                disturbance_term: self.term,
                signed_barrier_term: self.signed,
                twisting: case(lane).twisting,
            });
            let slope = Slope::gather(simd, |lane| case(lane).slope);
            let errors = Errors::lanes(
                <[f64; 2]>::gather(simd, |lane| case(lane).y),
                <[f64; 2]>::gather(simd, |lane| [case(lane).reference.value, case(lane).reference.rate]),
                slope.lane_value(),
            );
            let barrier = Barrier::gather(simd, |lane| case(lane).barrier);
            let terms = <[f64; 3]>::gather(simd, |lane| {
                let c = case(lane);
                [c.terms[0], c.terms[1], c.reference.acceleration]
            });
            let (u, outside) = law.lane_input(&errors, &slope, terms, &barrier);
            let (u, outside) = (f64::scatter::<S>(&u), bool::scatter::<S>(&outside));
            out.extend((0..width).map(|lane| (!outside[lane]).then(|| u[lane].to_bits())));
        }
        out
    }
}

#[test]
fn every_lane_width_gives_each_run_its_own_input_bit_for_bit_and_its_own_barrier_fault() {
    let cases = cases(1024);
    let mut widths = vec![];
    for kind in Law::ALL {
        for (term, signed) in [
            (DisturbanceTerm::Linear, false),
            (DisturbanceTerm::Sign, false),
            (DisturbanceTerm::Linear, true),
        ] {
            let one: Vec<Option<u64>> = cases.iter().map(|c| alone(kind, term, signed, c).ok()).collect();
            if kind.has_barrier() {
                let outside = one.iter().filter(|u| u.is_none()).count();
                assert!(
                    outside > 50 && outside < 900,
                    "{outside} of 1024 cases outside the barrier"
                );
            }
            let lanes = |cases| InLanes {
                kind,
                term,
                signed,
                cases,
            };
            widths.clear();
            for (width, got) in at_every_width(|| lanes(&cases)) {
                assert_eq!(got, one, "{kind:?}, {term:?}: {width} lanes differ from the law alone");
                widths.push(width);
            }
        }
    }
    eprintln!("lane widths compared with the law alone: {widths:?}");
}
