//! The plant over lanes: W vehicles' ẋ at once, each lane its own vehicle, state, input and
//! disturbance, has the same bits as each vehicle's ẋ alone, at every lane width the CPU has
//! (the scalar plant is the one-lane case, so that a run's numbers do not depend on its lane).

use pulp::{Simd, WithSimd};
use quadviz_core::channel::PerChannel;
use quadviz_core::lanes::Gather;
use quadviz_core::plant::{Attitude, Coefficients, Inputs, State, Vehicle};

#[path = "support/widths.rs"]
mod widths;
use widths::at_every_width;

/// One vehicle's case: its coefficients, state, input, Ωr and disturbance.
#[derive(Clone, Copy)]
struct Case {
    coefficients: Coefficients,
    x: [f64; 12],
    u: [f64; 4],
    omega_r: f64,
    disturbance: [f64; 4],
}

/// Vehicles within ±30 % of the OS4 in every parameter, in states, inputs, Ωr and disturbances
/// across what a run meets (angles to ±1.5 rad, rates to ±10, thrust 0 to 3 m g).
fn cases(n: usize) -> Vec<Case> {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut uniform = move |lo: f64, hi: f64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    (0..n)
        .map(|_| {
            let os4 = Vehicle::default();
            let mut scale = |v: f64| v * uniform(0.7, 1.3);
            let vehicle = Vehicle {
                mass: scale(os4.mass),
                gravity: os4.gravity,
                arm_length: scale(os4.arm_length),
                ix: scale(os4.ix),
                iy: scale(os4.iy),
                iz: scale(os4.iz),
                rotor_inertia: scale(os4.rotor_inertia),
                thrust_coefficient: scale(os4.thrust_coefficient),
                drag_coefficient: scale(os4.drag_coefficient),
            };
            let x = std::array::from_fn(|i| {
                if i % 2 == 0 {
                    uniform(-1.5, 1.5)
                } else {
                    uniform(-10.0, 10.0)
                }
            });
            let hover = vehicle.hover_thrust();
            let u = [
                uniform(0.0, 3.0 * hover),
                uniform(-0.5, 0.5),
                uniform(-0.5, 0.5),
                uniform(-0.05, 0.05),
            ];
            Case {
                coefficients: vehicle.coefficients(),
                x,
                u,
                omega_r: uniform(-50.0, 50.0),
                disturbance: std::array::from_fn(|_| uniform(-2.0, 2.0)),
            }
        })
        .collect()
}

/// ẋ of one vehicle alone.
fn alone(case: &Case) -> [f64; 12] {
    let x = State::from_array(case.x);
    let [u1, u2, u3, u4] = case.u;
    case.coefficients
        .derivative_with(
            &x,
            &Attitude::of(&x),
            &Inputs::new(u1, u2, u3, u4),
            case.omega_r,
            &PerChannel::new(case.disturbance),
        )
        .to_array()
}

/// ẋ of every case, W at a time in the lanes of `S` (the cases are a multiple of W).
struct InLanes<'a>(&'a [Case]);

impl WithSimd for InLanes<'_> {
    type Output = Vec<[f64; 12]>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let width = S::F64_LANES;
        let mut out = Vec::with_capacity(self.0.len());
        for group in self.0.chunks_exact(width) {
            let coefficients = Coefficients::gather(simd, |lane| group[lane].coefficients);
            let x = <[f64; 12]>::gather(simd, |lane| group[lane].x);
            let u = <[f64; 4]>::gather(simd, |lane| group[lane].u);
            let disturbance = PerChannel::<f64>::gather(simd, |lane| PerChannel::new(group[lane].disturbance));
            let attitude = Attitude::from_angles([x[0], x[2], x[4]]);
            let omega_r = f64::gather(simd, |lane| group[lane].omega_r);
            let dx = <[f64; 12]>::scatter::<S>(&coefficients.lane_derivative(&x, &attitude, &u, omega_r, &disturbance));
            out.extend_from_slice(&dx[..width]);
        }
        out
    }
}

fn same_bits(a: &[[f64; 12]], b: &[[f64; 12]]) -> bool {
    a.len() == b.len()
        && a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn every_lane_width_gives_each_vehicle_its_own_derivative_bit_for_bit() {
    let cases = cases(1024);
    let one: Vec<[f64; 12]> = cases.iter().map(alone).collect();
    let mut widths = Vec::new();
    for (width, got) in at_every_width(|| InLanes(&cases)) {
        assert!(same_bits(&got, &one), "{width} lanes differ from the plant alone");
        widths.push(width);
    }
    eprintln!("lane widths compared with the plant alone: {widths:?}");
}
