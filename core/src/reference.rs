//! Signals of time with their first two derivatives, all analytic: the references y_d(t), and the
//! bounds y_lo(t), y_hi(t) of an output constraint, which take the same forms.

use serde::Deserialize;

use crate::lanes::{Real, sin_cos1};

/// y_d, ẏ_d, ÿ_d at one instant (units of the channel: rad or m, per s, per s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceSample {
    pub value: f64,
    pub rate: f64,
    pub acceleration: f64,
}

/// offset + amplitude · sin(ω t + φ), or · cos, as a sine or cosine reference has it (or bound):
/// one run's (`V = f64`) or, over lanes, W runs' ([`crate::lanes::Lanes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid<V = f64> {
    /// Channel units.
    pub offset: V,
    /// Channel units.
    pub amplitude: V,
    /// rad/s.
    pub omega: V,
    /// rad.
    pub phase: V,
    /// Its value follows the cosine (else the sine).
    pub cosine: bool,
}

impl<V: Real> Sinusoid<V> {
    /// ω t + φ (rad) in each lane.
    #[inline(always)]
    pub fn lane_argument(&self, t: V) -> V {
        self.omega * t + self.phase
    }

    /// y_d, ẏ_d and ÿ_d in each lane from the sine `s` and cosine `c` of the argument: with f the
    /// sine (f′ = cos) or the cosine (f′ = −sin), offset + a f, a ω f′ and −a ω² f.
    #[inline(always)]
    pub fn lane_sample(&self, s: V, c: V) -> [V; 3] {
        let (f, slope) = if self.cosine { (c, -s) } else { (s, c) };
        let (a, omega) = (self.amplitude, self.omega);
        [self.offset + a * f, a * omega * slope, -a * omega * omega * f]
    }
}

crate::lanewise!(Sinusoid { offset, amplitude, omega, phase } same { cosine });

/// A reference trajectory for one channel. In a scenario: `reference = { kind = "...", ... }`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Reference {
    /// y_d = value.
    Constant {
        /// Channel units. Default 0.
        #[serde(default)]
        value: f64,
    },
    /// y_d = offset + amplitude · sin(omega t + phase).
    Sine {
        /// Channel units. Default 0.
        #[serde(default)]
        offset: f64,
        /// Channel units. Required.
        amplitude: f64,
        /// Angular frequency, rad/s. Required.
        omega: f64,
        /// rad. Default 0.
        #[serde(default)]
        phase: f64,
    },
    /// y_d = offset + amplitude · cos(omega t + phase) (the paper's references are cosines).
    Cosine {
        /// Channel units. Default 0.
        #[serde(default)]
        offset: f64,
        /// Channel units. Required.
        amplitude: f64,
        /// Angular frequency, rad/s. Required.
        omega: f64,
        /// rad. Default 0.
        #[serde(default)]
        phase: f64,
    },
    /// y_d = from before `time`, `to` after; its derivatives are zero (the impulse at the step is
    /// not fed forward).
    Step {
        /// Channel units. Default 0.
        #[serde(default)]
        from: f64,
        /// Channel units. Required.
        to: f64,
        /// s. Default 0.
        #[serde(default)]
        time: f64,
    },
    /// An exponential funnel (from − to) e^(−rate t) + to: from `from` at t = 0 towards `to`.
    Funnel {
        /// Channel units. Required.
        from: f64,
        /// Channel units. Required.
        to: f64,
        /// 1/s, > 0. Required.
        rate: f64,
    },
    /// A minimum-jerk (quintic) move from `from` to `to`, starting at `start` and lasting
    /// `duration`: y_d, ẏ_d and ÿ_d are continuous and ẏ_d = ÿ_d = 0 at both ends.
    MinimumJerk {
        /// Channel units. Default 0.
        #[serde(default)]
        from: f64,
        /// Channel units. Required.
        to: f64,
        /// s. Default 0.
        #[serde(default)]
        start: f64,
        /// s, > 0. Required.
        duration: f64,
    },
}

impl Reference {
    /// y_d, ẏ_d, ÿ_d at time `t` (s).
    pub fn sample(&self, t: f64) -> ReferenceSample {
        self.sample_from(t, self.argument(t).map_or((0.0, 1.0), sin_cos1))
    }

    /// ω t + φ of a sinusoid (rad), whose sine and cosine [`Self::sample_from`] takes; none for
    /// the other kinds.
    pub fn argument(&self, t: f64) -> Option<f64> {
        self.sinusoid().map(|s| s.lane_argument(t))
    }

    /// Its sinusoid, if it is a sine or a cosine.
    pub fn sinusoid(&self) -> Option<Sinusoid> {
        let (cosine, [offset, amplitude, omega, phase]) = match *self {
            Reference::Sine {
                offset,
                amplitude,
                omega,
                phase,
            } => (false, [offset, amplitude, omega, phase]),
            Reference::Cosine {
                offset,
                amplitude,
                omega,
                phase,
            } => (true, [offset, amplitude, omega, phase]),
            _ => return None,
        };
        Some(Sinusoid {
            offset,
            amplitude,
            omega,
            phase,
            cosine,
        })
    }

    /// [`Self::sample`] with the sine and cosine of [`Self::argument`] taken elsewhere (by lanes,
    /// for many runs at once); ignored by the kinds that have none.
    pub fn sample_from(&self, t: f64, (s, c): (f64, f64)) -> ReferenceSample {
        match *self {
            Reference::Constant { value } => ReferenceSample {
                value,
                ..Default::default()
            },
            Reference::Sine { .. } | Reference::Cosine { .. } => {
                let sinusoid = self.sinusoid().expect("a sine or a cosine is a sinusoid");
                let [value, rate, acceleration] = sinusoid.lane_sample(s, c);
                ReferenceSample {
                    value,
                    rate,
                    acceleration,
                }
            }
            Reference::Step { from, to, time } => ReferenceSample {
                value: if t < time { from } else { to },
                ..Default::default()
            },
            Reference::Funnel { from, to, rate } => {
                let decay = (from - to) * (-rate * t).exp();
                ReferenceSample {
                    value: decay + to,
                    rate: -rate * decay,
                    acceleration: rate * rate * decay,
                }
            }
            Reference::MinimumJerk {
                from,
                to,
                start,
                duration,
            } => {
                let tau = ((t - start) / duration).clamp(0.0, 1.0);
                let moving = t > start && t < start + duration;
                let delta = to - from;
                let (t2, t3) = (tau * tau, tau * tau * tau);
                ReferenceSample {
                    value: from + delta * t3 * (10.0 - 15.0 * tau + 6.0 * t2),
                    rate: if moving {
                        delta / duration * 30.0 * t2 * (1.0 - tau) * (1.0 - tau)
                    } else {
                        0.0
                    },
                    acceleration: if moving {
                        delta / (duration * duration) * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
                    } else {
                        0.0
                    },
                }
            }
        }
    }

    /// An upper bound on |y_d(t)| over all t, as the barrier h_b = h_c − sup|y_d| needs.
    pub fn sup_abs(&self) -> f64 {
        match *self {
            Reference::Constant { value } => value.abs(),
            Reference::Sine { offset, amplitude, .. } | Reference::Cosine { offset, amplitude, .. } => {
                offset.abs() + amplitude.abs()
            }
            Reference::Step { from, to, .. }
            | Reference::MinimumJerk { from, to, .. }
            | Reference::Funnel { from, to, .. } => from.abs().max(to.abs()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kind, with values that exercise its phase, offset and timing.
    fn references() -> Vec<Reference> {
        vec![
            Reference::Constant { value: 0.3 },
            Reference::Sine {
                offset: 0.1,
                amplitude: 0.2,
                omega: 1.5,
                phase: 0.4,
            },
            Reference::Cosine {
                offset: 1.0,
                amplitude: 0.2,
                omega: 1.0,
                phase: -0.3,
            },
            Reference::Step {
                from: 0.0,
                to: 0.5,
                time: 2.0,
            },
            Reference::MinimumJerk {
                from: 1.0,
                to: 0.4,
                start: 1.0,
                duration: 2.0,
            },
            Reference::Funnel {
                from: 0.5,
                to: 0.1,
                rate: 1.5,
            },
        ]
    }

    /// ẏ_d and ÿ_d agree with central differences of y_d and ẏ_d, away from a step's jump. The
    /// tolerance on ÿ_d allows for the jerk's jump at a minimum-jerk move's ends (an O(h) error).
    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-5;
        for reference in references() {
            for k in 0..=400 {
                let t = k as f64 * 0.0125;
                if matches!(reference, Reference::Step { time, .. } if (t - time).abs() < 2.0 * h) {
                    continue;
                }
                let (before, now, after) = (reference.sample(t - h), reference.sample(t), reference.sample(t + h));
                let rate = (after.value - before.value) / (2.0 * h);
                let acceleration = (after.rate - before.rate) / (2.0 * h);
                assert!(
                    (rate - now.rate).abs() < 1e-6,
                    "{reference:?} at t = {t}: ẏ_d = {} but the difference gives {rate}",
                    now.rate
                );
                assert!(
                    (acceleration - now.acceleration).abs() < 1e-4,
                    "{reference:?} at t = {t}: ÿ_d = {} but the difference gives {acceleration}",
                    now.acceleration
                );
            }
        }
    }

    #[test]
    fn minimum_jerk_starts_and_ends_at_rest_on_its_levels() {
        let reference = Reference::MinimumJerk {
            from: 1.0,
            to: 0.4,
            start: 1.0,
            duration: 2.0,
        };
        for (t, level) in [(0.0, 1.0), (1.0, 1.0), (3.0, 0.4), (5.0, 0.4)] {
            let s = reference.sample(t);
            assert!((s.value - level).abs() < 1e-12, "y_d({t}) = {}", s.value);
            assert_eq!((s.rate, s.acceleration), (0.0, 0.0), "at rest at t = {t}");
        }
        // Halfway, it is halfway, at its fastest: 15/8 of the mean speed.
        let mid = reference.sample(2.0);
        assert!((mid.value - 0.7).abs() < 1e-12);
        assert!((mid.rate - 1.875 * (0.4 - 1.0) / 2.0).abs() < 1e-12);
    }

    #[test]
    fn sup_abs_bounds_every_sample() {
        for reference in references() {
            let sup = reference.sup_abs();
            for k in 0..=2000 {
                let value = reference.sample(k as f64 * 0.01).value;
                assert!(value.abs() <= sup + 1e-12, "{reference:?}: |{value}| > {sup}");
            }
        }
    }
}
