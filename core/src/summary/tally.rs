//! A controller's samples and times over the run, over lanes: how many samples of its state
//! counted, when the first and last were, when it last flew an input, the time it ran to, and
//! its rotors' clamped steps and saturated time. `V` is one run's `f64` (as
//! [`super::SummaryBuilder`] keeps them) or W runs' [`Lanes`](crate::lanes::Lanes) (as runs
//! stepped in lanes keep them), so that a lane's tally is its run's alone.

use crate::lanes::Real;

/// One controller's tally so far, in each lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tally<V> {
    /// Samples of the state counted.
    pub samples: V,
    /// The first and last sample of the state, and the last of the input (one step earlier at
    /// a fault: no input is computed from the state that faulted), s.
    pub first_time: V,
    pub last_time: V,
    pub last_input_time: V,
    /// The time the controller ran to, s.
    pub end_time: V,
    /// Steps in which at least one rotor was clamped at Ω = 0.
    pub clamped_steps: V,
    /// Time each rotor's command spent outside the rotors' limits, s.
    pub saturation: [V; 4],
}

/// What one frame says of a controller, in each lane (`M` a lane mask).
#[derive(Debug, Clone, Copy)]
pub struct Moment<M, V> {
    /// The frame's time, s.
    pub time: V,
    /// Its state counts: it flies, or it stopped at this frame in a state that is a number.
    pub counted: M,
    /// It flies an input at this frame.
    pub flown: M,
    /// It stopped at this frame.
    pub stopped: M,
    /// A rotor is clamped at Ω = 0, and which rotors saturate, under its last command.
    pub clamped: M,
    pub saturated: [M; 4],
}

impl<V: Real> Tally<V> {
    /// Nothing observed yet, in the lanes of `zero`.
    #[inline(always)]
    pub fn new(zero: V) -> Self {
        Self {
            samples: zero,
            first_time: zero,
            last_time: zero,
            last_input_time: zero,
            end_time: zero,
            clamped_steps: zero,
            saturation: [zero; 4],
        }
    }

    /// Take `moment` into account; `dt` is the step, s.
    #[inline(always)]
    pub fn observe(&mut self, moment: &Moment<V::Mask, V>, dt: V) {
        let Moment {
            time,
            counted,
            flown,
            stopped,
            clamped,
            saturated,
        } = *moment;
        self.end_time = V::select(flown | stopped, time, self.end_time);
        self.clamped_steps = V::select(flown & clamped, self.clamped_steps + 1.0, self.clamped_steps);
        for (time_saturated, saturated) in self.saturation.iter_mut().zip(saturated) {
            *time_saturated = V::select(flown & saturated, *time_saturated + dt, *time_saturated);
        }
        let first = counted & self.samples.equals(time.splat(0.0));
        self.first_time = V::select(first, time, self.first_time);
        self.samples = V::select(counted, self.samples + 1.0, self.samples);
        self.last_time = V::select(counted, time, self.last_time);
        self.last_input_time = V::select(flown, time, self.last_input_time);
    }
}

crate::lanewise!(Tally {
    samples,
    first_time,
    last_time,
    last_input_time,
    end_time,
    clamped_steps,
    saturation
});
