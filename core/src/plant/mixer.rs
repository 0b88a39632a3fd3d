//! The rotor mixer, eqs. 7–10: inputs U1..U4 from rotor speeds, and its inverse.

use pulp::{Scalar, Simd};

use super::{Inputs, Vehicle};

/// Rotor speeds from the mixer, with how many rotors had to be clamped at Ω = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorSpeeds {
    /// Ω1..Ω4, rad/s.
    pub speeds: [f64; 4],
    /// Rotors whose Ω² would have been negative.
    pub clamped: u32,
}

impl RotorSpeeds {
    /// The gyroscopic rotor speed Ωr = −Ω1 + Ω2 − Ω3 + Ω4, rad/s.
    pub fn residual(&self) -> f64 {
        lane_residual(Scalar::new(), self.speeds)
    }
}

impl Vehicle {
    /// Rotor speeds Ω1..Ω4 (rad/s) that realise `u`, inverting eqs. 7–10. A rotor whose Ω² would
    /// be negative is clamped to zero; the result says how many were.
    pub fn rotor_speeds(&self, u: &Inputs) -> RotorSpeeds {
        let mut clamped = 0;
        let speeds = self.rotor_speeds_squared(u).map(|s| {
            if s < 0.0 {
                clamped += 1;
                0.0
            } else {
                s.sqrt()
            }
        });
        RotorSpeeds { speeds, clamped }
    }

    /// Ω1²..Ω4² (rad²/s²) that realise `u`, eqs. 7–10 inverted: linear in `u`, and negative
    /// where no rotor speed can realise it.
    pub fn rotor_speeds_squared(&self, u: &Inputs) -> [f64; 4] {
        let coefficients = [self.thrust_coefficient, self.drag_coefficient];
        lane_rotor_speeds_squared(Scalar::new(), coefficients, u.as_array())
    }

    /// The inputs U1..U4 that rotor speeds Ω1..Ω4 (rad/s) produce, eqs. 7–10.
    pub fn inputs_from_rotor_speeds(&self, speeds: &[f64; 4]) -> Inputs {
        let coefficients = [self.thrust_coefficient, self.drag_coefficient];
        let [u1, u2, u3, u4] = lane_inputs_from_rotor_speeds(Scalar::new(), coefficients, *speeds);
        Inputs::new(u1, u2, u3, u4)
    }
}

/// Ωr = −Ω1 + Ω2 − Ω3 + Ω4 (rad/s) in each lane.
#[inline(always)]
pub fn lane_residual<S: Simd>(simd: S, [w1, w2, w3, w4]: [S::f64s; 4]) -> S::f64s {
    simd.add_f64s(simd.sub_f64s(simd.add_f64s(simd.neg_f64s(w1), w2), w3), w4)
}

/// Ω1²..Ω4² that realise U1..U4 (eqs. 7–10 inverted) in each lane, for thrust and drag
/// coefficients `[b, d]`.
#[inline(always)]
pub fn lane_rotor_speeds_squared<S: Simd>(
    simd: S,
    [b, d]: [S::f64s; 2],
    [u1, u2, u3, u4]: [S::f64s; 4],
) -> [S::f64s; 4] {
    let (two, four) = (simd.splat_f64s(2.0), simd.splat_f64s(4.0));
    let thrust = simd.div_f64s(u1, simd.mul_f64s(four, b));
    let roll = simd.div_f64s(u2, simd.mul_f64s(two, b));
    let pitch = simd.div_f64s(u3, simd.mul_f64s(two, b));
    let yaw = simd.div_f64s(u4, simd.mul_f64s(four, d));
    [
        simd.sub_f64s(simd.add_f64s(thrust, pitch), yaw),
        simd.add_f64s(simd.sub_f64s(thrust, roll), yaw),
        simd.sub_f64s(simd.sub_f64s(thrust, pitch), yaw),
        simd.add_f64s(simd.add_f64s(thrust, roll), yaw),
    ]
}

/// U1..U4 from rotor speeds Ω1..Ω4 (eqs. 7–10) in each lane, for coefficients `[b, d]`.
#[inline(always)]
pub fn lane_inputs_from_rotor_speeds<S: Simd>(simd: S, [b, d]: [S::f64s; 2], speeds: [S::f64s; 4]) -> [S::f64s; 4] {
    let [w1, w2, w3, w4] = speeds;
    let [w1, w2, w3, w4] = [
        simd.mul_f64s(w1, w1),
        simd.mul_f64s(w2, w2),
        simd.mul_f64s(w3, w3),
        simd.mul_f64s(w4, w4),
    ];
    let sum = simd.add_f64s(simd.add_f64s(simd.add_f64s(w1, w2), w3), w4);
    let yaw = simd.add_f64s(simd.sub_f64s(simd.add_f64s(simd.neg_f64s(w1), w2), w3), w4);
    [
        simd.mul_f64s(b, sum),
        simd.mul_f64s(b, simd.sub_f64s(w4, w2)),
        simd.mul_f64s(b, simd.sub_f64s(w1, w3)),
        simd.mul_f64s(d, yaw),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * (1.0 + b.abs())
    }

    #[test]
    fn hover_spins_every_rotor_at_the_same_speed() {
        let vehicle = Vehicle::default();
        let rotors = vehicle.rotor_speeds(&Inputs::new(vehicle.hover_thrust(), 0.0, 0.0, 0.0));
        assert_eq!(rotors.clamped, 0);
        // Ω = √(m g / 4b) = 225.7 rad/s for the OS4 (docs/model.md).
        let expected = (vehicle.hover_thrust() / (4.0 * vehicle.thrust_coefficient)).sqrt();
        assert!((expected - 225.7).abs() < 0.05, "{expected}");
        assert!(rotors.speeds.iter().all(|&w| close(w, expected)), "{rotors:?}");
        assert!(rotors.residual().abs() < 1e-12);
    }

    #[test]
    fn forward_map_inverts_the_mixer() {
        let vehicle = Vehicle::default();
        for u in [
            Inputs::new(6.0, 0.01, -0.02, 0.001),
            Inputs::new(9.0, -0.1, 0.1, -0.002),
            Inputs::new(3.0, 0.0, 0.0, 0.0),
        ] {
            let rotors = vehicle.rotor_speeds(&u);
            assert_eq!(rotors.clamped, 0, "{u:?}");
            let back = vehicle.inputs_from_rotor_speeds(&rotors.speeds);
            for (a, b) in back.as_array().into_iter().zip(u.as_array()) {
                assert!(close(a, b), "{back:?} against {u:?}");
            }
        }
    }

    #[test]
    fn each_torque_moves_the_rotors_of_its_axis() {
        let vehicle = Vehicle::default();
        let hover = vehicle
            .rotor_speeds(&Inputs::new(vehicle.hover_thrust(), 0.0, 0.0, 0.0))
            .speeds;
        let faster = |u: Inputs| {
            let speeds = vehicle.rotor_speeds(&u).speeds;
            std::array::from_fn::<bool, 4, _>(|k| speeds[k] > hover[k] + 1e-9)
        };
        let m_g = vehicle.hover_thrust();
        // Plus layout: rotor 1 front, 2 right, 3 back, 4 left; 2 and 4 spin the other way.
        assert_eq!(
            faster(Inputs::new(m_g, 0.01, 0.0, 0.0)),
            [false, false, false, true],
            "roll U2 > 0"
        );
        assert_eq!(
            faster(Inputs::new(m_g, 0.0, 0.01, 0.0)),
            [true, false, false, false],
            "pitch U3 > 0"
        );
        assert_eq!(
            faster(Inputs::new(m_g, 0.0, 0.0, 1e-4)),
            [false, true, false, true],
            "yaw U4 > 0"
        );
    }

    #[test]
    fn a_rotor_that_would_spin_backwards_is_clamped_and_counted() {
        let vehicle = Vehicle::default();
        let rotors = vehicle.rotor_speeds(&Inputs::new(0.1, 0.5, 0.0, 0.0));
        assert_eq!(rotors.clamped, 1);
        assert_eq!(rotors.speeds[1], 0.0);
        assert!(rotors.speeds.iter().all(|w| w.is_finite() && *w >= 0.0));
    }
}
