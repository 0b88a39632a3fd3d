//! The built-in laws over the lanes: each sliding law (its w for super-twisting) and the PID,
//! each lane its own gains and state. Their arithmetic is the controllers' own
//! ([`SlidingLaw::lane_input`], [`model_terms`], [`PidGains::wanted`]), which a controller
//! alone runs at `V = f64`, so that a lane's numbers are its run's alone.

use pulp::Simd;

use super::{ChannelLanes, Run};
use crate::channel::{Channel, PerChannel};
use crate::control::{Equations, Errors, PidGains, SignalValues, SlidingLaw, Slope, model_terms, signal_values};
use crate::lanes::{Gather, Lanes, Mask, Real};
use crate::plant::{Attitude, Coefficients};
use crate::sim::vehicle::BuiltIn;

/// A built-in law over the lanes, with the coefficients of the vehicle it believes in.
pub(crate) struct LaneLaw<S: Simd> {
    pub model: Coefficients<Lanes<S>>,
    /// Every lane's controller has a safety filter (which filters its command per lane).
    pub filtered: bool,
    kind: Kind<S>,
}

enum Kind<S: Simd> {
    Sliding {
        /// Each channel's law, with super-twisting's w at the last sample.
        laws: PerChannel<SlidingLaw<Lanes<S>>>,
        equations: Equations,
        /// Super-twisting's ẇ = −k2 sgn σ per channel at each lane's last sample.
        twisting: Option<PerChannel<Lanes<S>>>,
    },
    Pid {
        gains: PerChannel<PidGains<Lanes<S>>>,
        /// I = ∫η1 dt per channel.
        integral: PerChannel<Lanes<S>>,
    },
}

/// A law's state at its last sample: its time (s), the lanes that have had one, and the time
/// from it to this sample (s).
struct Clock<S: Simd> {
    last: Lanes<S>,
    started: Mask<S>,
    dt: Lanes<S>,
}

/// One channel's input in lanes, with its errors, its surface's slope, and the lanes outside the
/// barrier.
pub(crate) struct ChannelInput<S: Simd> {
    pub u: Lanes<S>,
    pub errors: Errors<Lanes<S>>,
    pub slope: Slope<Lanes<S>>,
    pub outside: Mask<S>,
}

/// A built-in law over the lanes, and its clock.
pub(crate) struct LaneController<S: Simd> {
    pub law: LaneLaw<S>,
    clock: Clock<S>,
}

impl<S: Simd> LaneController<S> {
    /// Controller `c` of `runs` (one per lane), if every lane's is a built-in law (of one kind:
    /// the runs share lanes).
    #[inline(always)]
    pub fn new(simd: S, runs: &[Run], c: usize) -> Option<Self> {
        let each: Vec<&BuiltIn> = runs
            .iter()
            .map(|run| run.vehicles[c].lane_law.as_ref())
            .collect::<Option<_>>()?;
        let zero = Lanes::splat_in(simd, 0.0);
        let kind = match each[0] {
            BuiltIn::Sliding(first) => {
                let sliding = |lane: usize| match each[lane] {
                    BuiltIn::Sliding(s) => s,
                    BuiltIn::Pid(_) => unreachable!("runs that share lanes share their laws"),
                };
                Kind::Sliding {
                    laws: PerChannel::from_fn(|channel| {
                        SlidingLaw::gather(simd, |lane| sliding(lane).sliding_law(channel))
                    }),
                    equations: first.equations,
                    twisting: first.law.integrates().then(|| PerChannel::from_fn(|_| zero)),
                }
            }
            BuiltIn::Pid(_) => {
                let pid = |lane: usize| match each[lane] {
                    BuiltIn::Pid(p) => p,
                    BuiltIn::Sliding(_) => unreachable!("runs that share lanes share their laws"),
                };
                Kind::Pid {
                    gains: PerChannel::<PidGains>::gather(simd, |lane| pid(lane).gains),
                    integral: PerChannel::from_fn(|_| zero),
                }
            }
        };
        let law = LaneLaw {
            model: Coefficients::gather(simd, |lane| runs[lane].vehicles[c].model.coefficients()),
            filtered: runs[0].vehicles[c].is_filtered(),
            kind,
        };
        let clock = Clock {
            last: zero,
            started: Mask::splat_in(simd, false),
            dt: zero,
        };
        Some(Self { law, clock })
    }

    /// A sample at `time` (s) in the lanes `sampling`: the time since the last, and
    /// super-twisting's w moved on by its ẇ there.
    #[inline(always)]
    pub fn begin(&mut self, time: Lanes<S>, sampling: Mask<S>) {
        let clock = &mut self.clock;
        clock.dt = time - Lanes::select(clock.started, clock.last, time);
        if let Kind::Sliding {
            laws,
            twisting: Some(rates),
            ..
        } = &mut self.law.kind
        {
            let moved = sampling & clock.started;
            for (channel, law) in laws.iter_mut() {
                let w = law.twisting + rates[channel] * (time - clock.last);
                law.twisting = Lanes::select(moved, w, law.twisting);
            }
        }
    }

    /// The end of the sample at `time` in the lanes `sampling`, with each channel's errors
    /// there: super-twisting's ẇ = −k2 sgn σ, and the clock.
    #[inline(always)]
    pub fn end(&mut self, time: Lanes<S>, sampling: Mask<S>, errors: &PerChannel<Errors<Lanes<S>>>) {
        if let Kind::Sliding {
            laws,
            twisting: Some(rates),
            ..
        } = &mut self.law.kind
        {
            for (channel, rate) in rates.iter_mut() {
                let now = -laws[channel].gains.k2 * errors[channel].sigma.sgn();
                *rate = Lanes::select(sampling, now, *rate);
            }
        }
        let clock = &mut self.clock;
        clock.last = Lanes::select(sampling, time, clock.last);
        clock.started = clock.started | sampling;
    }

    /// `channel`'s input in each lane of `sampling` for what the controller sees (its output
    /// `[y, ẏ]`, the angular rates, the attitude, Ωr) and the reference `[y_d, ẏ_d, ÿ_d]`,
    /// where the channel is `now`: with its errors and surface slope, and the lanes outside
    /// the barrier.
    #[inline(always)]
    #[expect(clippy::too_many_arguments, reason = "what one channel's law reads, in lanes")]
    pub fn input(
        &mut self,
        channel: Channel,
        output: [Lanes<S>; 2],
        [rates, reference]: [[Lanes<S>; 3]; 2],
        attitude: &Attitude<Lanes<S>>,
        omega_r: Lanes<S>,
        now: &ChannelLanes<S>,
        sampling: Mask<S>,
    ) -> ChannelInput<S> {
        let slope = self.law.slope(channel, now);
        let [value, rate, acceleration] = reference;
        let e = Errors::lanes(output, [value, rate], slope.lane_value());
        let model = &self.law.model;
        match &mut self.law.kind {
            Kind::Sliding { laws, equations, .. } => {
                let law = &laws[channel];
                let (f, g) = model_terms(law.law, *equations, channel, model, rates, attitude, omega_r);
                let (u, outside) = law.lane_input(&e, &slope, [f, g, acceleration], &now.barriers[0]);
                ChannelInput {
                    u,
                    errors: e,
                    slope,
                    outside,
                }
            }
            Kind::Pid { gains, integral } => {
                let (wanted, i) = gains[channel].wanted(
                    integral[channel],
                    e.eta1,
                    output[1],
                    [rate, acceleration],
                    self.clock.dt,
                );
                integral[channel] = Lanes::select(sampling, i, integral[channel]);
                let f = model.lane_drift(channel, rates, omega_r);
                let g = model.lane_input_gain(channel, attitude);
                ChannelInput {
                    u: (wanted - f) / g,
                    errors: e,
                    slope,
                    outside: sampling & !sampling,
                }
            }
        }
    }
}

impl<S: Simd> LaneLaw<S> {
    /// Whether the law slides on a surface (the PID does not).
    pub fn slides(&self) -> bool {
        matches!(self.kind, Kind::Sliding { .. })
    }

    /// The slope of `channel`'s surface where its barrier is `now`'s: c1, smc-blf-rate's
    /// c1 + k̄, or none (0) for the PID.
    #[inline(always)]
    pub fn slope(&self, channel: Channel, now: &ChannelLanes<S>) -> Slope<Lanes<S>> {
        let zero = now.lower.splat(0.0);
        let c1 = match &self.kind {
            Kind::Sliding { laws, .. } if laws[channel].law.follows_barrier() => {
                let gains = &laws[channel].gains;
                return Slope::following(gains.c1, gains.beta, &now.barriers);
            }
            Kind::Sliding { laws, .. } => laws[channel].gains.c1,
            Kind::Pid { .. } => zero,
        };
        Slope {
            c1,
            compensation: zero,
            rate: zero,
        }
    }

    /// Lane `lane`'s signal values on `channel` at this sample, from its `errors` and `slope`
    /// there and the channel's `barrier` (a recording's).
    pub fn signals(
        &self,
        lane: usize,
        channel: Channel,
        errors: &Errors,
        slope: &Slope,
        barrier: &crate::control::Barrier,
    ) -> SignalValues {
        match &self.kind {
            Kind::Sliding { laws, .. } => {
                signal_values(&SlidingLaw::lane::<S>(&laws[channel], lane), errors, slope, barrier)
            }
            Kind::Pid { integral, .. } => [f64::lane::<S>(&integral[channel], lane), 0.0, 0.0, 0.0],
        }
    }
}
