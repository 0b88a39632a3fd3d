//! One group of runs stepped together, one per lane: the order of [`Simulation`]'s steps
//! (sense, decide, integrate), with the attitude, the laws and RK4 over the lanes and the rest
//! per run. Every lane's arithmetic is the one a run alone does, operation for operation.

use std::ops::{Add, Mul};

use pulp::{Simd, WithSimd};

use super::super::frame::initial_state;
use super::super::rotors::Rotors;
use super::super::{DIVERGENCE_LIMIT, FLIP_TILT_COS, Fault, Frame};
use crate::channel::{Channel, PerChannel};
use crate::constraint::Constraint;
use crate::control::{Barrier, BarrierFault, Command, Errors, OutsideBarrier, SlidingController, SlidingLaw, Slope};
use crate::disturbance::DisturbanceSource;
use crate::integrate::{Dynamics, Stage, StagePoint, rk4_step_of};
use crate::lanes::sin_cos;
use crate::plant::{Attitude, Coefficients, Inputs, State, Vehicle, lanes};
use crate::scenario::{ChannelReference, Scenario};
use crate::summary::{Summary, SummaryBuilder};

/// The widest lanes there are.
const MAX: usize = 8;

/// One run in its lane: what stays per run.
struct Run {
    steps: u64,
    dt: f64,
    vehicle: Vehicle,
    references: PerChannel<ChannelReference>,
    constraints: PerChannel<Constraint>,
    disturbance: DisturbanceSource,
    /// Per controller: its law (for V, per run) and its rotors.
    laws: Vec<SlidingController>,
    rotors: Vec<Rotors>,
    stopped: Vec<bool>,
    frame: Frame,
    summary: SummaryBuilder,
    done: bool,
}

/// Runs that can share lanes ([`super::key`]), as many as there are lanes.
pub(super) struct Group {
    runs: Vec<Run>,
    controllers: usize,
}

impl Group {
    /// `lanes` runs of `group`: a group short of them fills the rest with copies of its last run.
    pub fn new(group: &[&Scenario], lanes: usize) -> Self {
        let runs = (0..lanes)
            .map(|lane| {
                let scenario = group[lane.min(group.len() - 1)];
                Run {
                    steps: scenario.steps,
                    dt: scenario.dt,
                    vehicle: scenario.vehicle,
                    references: scenario.channels.map(|c| c.reference),
                    constraints: scenario.channels.map(|c| c.constraint),
                    disturbance: DisturbanceSource::new(scenario.channels.map(|c| c.disturbance), scenario.seed),
                    laws: scenario
                        .controllers
                        .iter()
                        .filter_map(|spec| spec.design.sliding().cloned())
                        .collect(),
                    rotors: vec![Rotors::new(scenario.motors); scenario.controllers.len()],
                    stopped: vec![false; scenario.controllers.len()],
                    frame: Frame::initial(initial_state(scenario), scenario.controllers.len()),
                    summary: SummaryBuilder::new(scenario),
                    done: false,
                }
            })
            .collect();
        Self {
            runs,
            controllers: group[0].controllers.len(),
        }
    }
}

/// W plants' states in lanes, with the sums and scalings RK4 takes: each component as a run's
/// own [`State`] does it.
#[derive(Clone, Copy)]
struct StateLanes<S: Simd>(S, [S::f64s; 12]);

// Loops, not closures: a closure's body may not be inlined, and outside the lanes' context
// each SIMD operation would be a call.
impl<S: Simd> Add for StateLanes<S> {
    type Output = Self;

    #[inline(always)]
    fn add(mut self, other: Self) -> Self {
        for (a, b) in self.1.iter_mut().zip(other.1) {
            *a = self.0.add_f64s(*a, b);
        }
        self
    }
}

impl<S: Simd> Mul<f64> for StateLanes<S> {
    type Output = Self;

    #[inline(always)]
    fn mul(mut self, k: f64) -> Self {
        let k = self.0.splat_f64s(k);
        for a in &mut self.1 {
            *a = self.0.mul_f64s(*a, k);
        }
        self
    }
}

/// One controller's plant over a step, at RK4's stages: its input and Ωr held, the attitude
/// sensed at the step's start, δ at the stage points.
struct Step<'a, S: Simd> {
    simd: S,
    coefficients: &'a Coefficients<S::f64s>,
    sensed: Attitude<S::f64s>,
    input: [S::f64s; 4],
    omega_r: S::f64s,
    /// δ at the step's start, middle and end.
    disturbance: &'a [PerChannel<S::f64s>; 3],
}

impl<S: Simd> Dynamics<StateLanes<S>> for Step<'_, S> {
    #[inline(always)]
    fn derivative(&mut self, stage: Stage, _: f64, x: &StateLanes<S>) -> StateLanes<S> {
        let simd = self.simd;
        let attitude = if stage == Stage::First {
            self.sensed
        } else {
            Attitude::from_angles(simd, lanes::angles(&x.1))
        };
        let d = &self.disturbance[match stage.point() {
            StagePoint::Start => 0,
            StagePoint::Middle => 1,
            StagePoint::End => 2,
        }];
        let dx = self
            .coefficients
            .lane_derivative(simd, &x.1, &attitude, &self.input, self.omega_r, d);
        StateLanes(simd, dx)
    }
}

/// The lanes of `f(lane)` for each lane.
#[inline(always)]
fn gather<S: Simd>(f: impl Fn(usize) -> f64) -> S::f64s {
    let values: [f64; MAX] = std::array::from_fn(|lane| if lane < S::F64_LANES { f(lane) } else { 0.0 });
    S::as_simd_f64s(&values).0[0]
}

/// Each lane's value of `v`.
#[inline(always)]
fn scatter<S: Simd>(v: S::f64s) -> [f64; MAX] {
    let mut values = [0.0; MAX];
    S::as_mut_simd_f64s(&mut values).0[0] = v;
    values
}

/// Whether each lane of `mask` is set.
#[inline(always)]
fn lanes_set<S: Simd>(simd: S, mask: S::m64s) -> [bool; MAX] {
    scatter::<S>(simd.select_f64s(mask, simd.splat_f64s(1.0), simd.splat_f64s(0.0))).map(|v| v != 0.0)
}

/// One controller over the lanes: its plant's coefficients (its model: the lanes fly exact runs)
/// and its law per channel.
struct Controller<S: Simd> {
    coefficients: Coefficients<S::f64s>,
    laws: PerChannel<SlidingLaw<S::f64s>>,
}

impl WithSimd for Group {
    type Output = Vec<Summary>;

    #[inline(always)]
    fn with_simd<S: Simd>(mut self, simd: S) -> Vec<Summary> {
        assert_eq!(self.runs.len(), S::F64_LANES, "a group fills its lanes");
        let controllers: Vec<Controller<S>> = (0..self.controllers).map(|c| self.controller(c)).collect();
        let mut attitudes = vec![Attitude::from_angles(simd, [simd.splat_f64s(0.0); 3]); self.controllers];
        self.sense(simd, &mut attitudes);
        self.decide(simd, &controllers, &attitudes);
        loop {
            for run in self.runs.iter_mut().filter(|run| !run.done) {
                run.summary.observe(&run.frame);
                run.done = run.frame.step >= run.steps || run.stopped.iter().all(|s| *s);
            }
            if self.runs.iter().all(|run| run.done) {
                break;
            }
            self.integrate(simd, &controllers, &attitudes);
            self.sense(simd, &mut attitudes);
            self.decide(simd, &controllers, &attitudes);
        }
        self.runs.into_iter().map(|run| run.summary.finish(false)).collect()
    }
}

impl Group {
    /// Controller `c` over the lanes.
    #[inline(always)]
    fn controller<S: Simd>(&self, c: usize) -> Controller<S> {
        let runs = &self.runs;
        let coefficient = |f: fn(&Coefficients) -> f64| gather::<S>(|lane| f(&runs[lane].vehicle.coefficients()));
        let coefficients = Coefficients {
            a1: coefficient(|k| k.a1),
            a2: coefficient(|k| k.a2),
            a3: coefficient(|k| k.a3),
            a4: coefficient(|k| k.a4),
            a5: coefficient(|k| k.a5),
            b1: coefficient(|k| k.b1),
            b2: coefficient(|k| k.b2),
            b3: coefficient(|k| k.b3),
            mass: coefficient(|k| k.mass),
            gravity: coefficient(|k| k.gravity),
        };
        let laws = PerChannel::from_fn(|channel| {
            let law = |lane: usize| runs[lane].laws[c].sliding_law(channel);
            let gain = |f: fn(&SlidingLaw) -> f64| gather::<S>(|lane| f(&law(lane)));
            SlidingLaw {
                law: law(0).law,
                gains: crate::control::Gains {
                    c1: gain(|l| l.gains.c1),
                    kappa: gain(|l| l.gains.kappa),
                    l_delta: gain(|l| l.gains.l_delta),
                    phi: gain(|l| l.gains.phi),
                    k1: gain(|l| l.gains.k1),
                    k2: gain(|l| l.gains.k2),
                    l_rate: gain(|l| l.gains.l_rate),
                    beta: gain(|l| l.gains.beta),
                },
                disturbance_term: law(0).disturbance_term,
                signed_barrier_term: law(0).signed_barrier_term,
                twisting: gain(|l| l.twisting),
            }
        });
        Controller { coefficients, laws }
    }

    /// Each controller's state, in lanes.
    #[inline(always)]
    fn states<S: Simd>(&self, c: usize) -> [S::f64s; 12] {
        let mut states = [[0.0; 12]; MAX];
        for (state, run) in states.iter_mut().zip(&self.runs) {
            *state = run.frame.controllers[c].state.to_array();
        }
        let mut lanes = [S::as_simd_f64s(&[0.0; MAX]).0[0]; 12];
        for (i, lane) in lanes.iter_mut().enumerate() {
            *lane = gather::<S>(|l| states[l][i]);
        }
        lanes
    }

    /// References, corridors and disturbance now; each running vehicle's checks (as
    /// `ControllerRun::sense` makes them) and attitude.
    #[inline(always)]
    fn sense<S: Simd>(&mut self, simd: S, attitudes: &mut [Attitude<S::f64s>]) {
        // The references' sines and cosines over the lanes (for the runs whose are sinusoids).
        let mut arguments = [PerChannel::<Option<f64>>::default(); MAX];
        for (arguments, run) in arguments.iter_mut().zip(&self.runs) {
            *arguments = run
                .references
                .map(|r| r.signal().and_then(|r| r.argument(run.frame.time)));
        }
        let mut trig = [PerChannel::<(f64, f64)>::default(); MAX];
        for channel in Channel::ALL {
            if arguments[..self.runs.len()].iter().all(|a| a[channel].is_none()) {
                continue;
            }
            let (s, c) = sin_cos(simd, gather::<S>(|lane| arguments[lane][channel].unwrap_or(0.0)));
            let (s, c) = (scatter::<S>(s), scatter::<S>(c));
            for (lane, trig) in trig.iter_mut().enumerate() {
                trig[channel] = (s[lane], c[lane]);
            }
        }
        for (run, trig) in self.runs.iter_mut().zip(&trig).filter(|(run, _)| !run.done) {
            let t = run.frame.time;
            let references = PerChannel::from_fn(|c| {
                run.references[c]
                    .signal()
                    .map_or_else(Default::default, |r| r.sample_from(t, trig[c]))
            });
            run.frame.set_channels(references, &run.constraints);
            run.frame.disturbance = run.disturbance.now();
            run.frame.faults.clear();
        }
        for (c, attitude) in attitudes.iter_mut().enumerate() {
            *attitude = Attitude::from_angles(simd, lanes::angles(&self.states::<S>(c)));
            let tilt_cos = scatter::<S>(simd.mul_f64s(attitude.cos_phi, attitude.cos_theta));
            for (lane, run) in self.runs.iter_mut().enumerate().filter(|(_, run)| !run.done) {
                let vehicle = &mut run.frame.controllers[c];
                if run.stopped[c] {
                    vehicle.active = false;
                    continue;
                }
                let x = &vehicle.state;
                let fault = if !x.components().all(|v| v.abs() <= DIVERGENCE_LIMIT) {
                    Some(if x.components().all(f64::is_finite) {
                        Fault::Diverged
                    } else {
                        Fault::NonFinite
                    })
                } else if tilt_cos[lane] < FLIP_TILT_COS {
                    Some(Fault::Flipped {
                        tilt_cos: tilt_cos[lane],
                    })
                } else {
                    vehicle.measured = PerChannel::from_fn(|ch| [x.output(ch), x.rate(ch)]);
                    None
                };
                if let Some(fault) = fault {
                    stop(run, c, fault);
                }
            }
        }
    }

    /// Each running vehicle's command from its law, in lanes, then realised by its rotors.
    #[inline(always)]
    fn decide<S: Simd>(&mut self, simd: S, controllers: &[Controller<S>], attitudes: &[Attitude<S::f64s>]) {
        let zero = simd.splat_f64s(0.0);
        for (c, (controller, attitude)) in controllers.iter().zip(attitudes).enumerate() {
            let x = self.states::<S>(c);
            let runs = &self.runs;
            let controller_omega_r = gather::<S>(|lane| runs[lane].rotors[c].controller_omega_r);
            let rates = [Channel::Roll, Channel::Pitch, Channel::Yaw].map(|ch| lanes::output(&x, ch)[1]);
            let mut inputs = PerChannel::<[f64; MAX]>::default();
            let mut errors = PerChannel::<[[f64; MAX]; 3]>::default();
            let mut outside = PerChannel::<[bool; MAX]>::default();
            for channel in Channel::ALL {
                let law = &controller.laws[channel];
                let reference = |f: fn(&crate::reference::ReferenceSample) -> f64| {
                    gather::<S>(|lane| f(&runs[lane].frame.references[channel]))
                };
                let (value, rate, acceleration) = (
                    reference(|r| r.value),
                    reference(|r| r.rate),
                    reference(|r| r.acceleration),
                );
                let barrier = Barrier {
                    below: gather::<S>(|lane| runs[lane].frame.corridors[channel].barrier.below),
                    above: gather::<S>(|lane| runs[lane].frame.corridors[channel].barrier.above),
                };
                let slope = Slope {
                    c1: law.gains.c1,
                    compensation: zero,
                    rate: zero,
                };
                let slope_value = simd.add_f64s(slope.c1, slope.compensation);
                let e = Errors::lanes(simd, lanes::output(&x, channel), [value, rate], slope_value);
                let f = controller
                    .coefficients
                    .lane_drift(simd, channel, rates, controller_omega_r);
                let g = controller.coefficients.lane_input_gain(simd, channel, attitude);
                let (u, out) = law.lane_input(simd, &e, &slope, [f, g, acceleration], &barrier);
                inputs[channel] = scatter::<S>(u);
                errors[channel] = [scatter::<S>(e.eta1), scatter::<S>(e.eta2), scatter::<S>(e.sigma)];
                outside[channel] = lanes_set(simd, out);
            }
            for (lane, run) in self.runs.iter_mut().enumerate().filter(|(_, run)| !run.done) {
                if run.stopped[c] {
                    continue;
                }
                let lane_errors = |channel: Channel| {
                    let [eta1, eta2, sigma] = errors[channel].map(|e| e[lane]);
                    Errors { eta1, eta2, sigma }
                };
                if let Some(channel) = Channel::ALL.into_iter().find(|ch| outside[*ch][lane]) {
                    let eta1 = lane_errors(channel).eta1;
                    let barrier = run.frame.corridors[channel].barrier.for_error(eta1);
                    let outside = OutsideBarrier { eta1, barrier };
                    stop(run, c, Fault::Barrier(BarrierFault { channel, outside }));
                    continue;
                }
                let mut command = Inputs::zeros();
                for channel in Channel::ALL {
                    command.set_channel(channel, inputs[channel][lane]);
                }
                if !command.is_finite() {
                    stop(run, c, Fault::NonFinite);
                    continue;
                }
                let signals = PerChannel::from_fn(|channel| {
                    let e = lane_errors(channel);
                    let v = run.laws[c]
                        .sliding_law(channel)
                        .lyapunov(&e, &run.frame.corridors[channel].barrier);
                    [e.sigma, v, 0.0, 0.0]
                });
                let vehicle = &mut run.frame.controllers[c];
                vehicle.level_command = Command::Inputs(command);
                vehicle.signals = signals;
                run.rotors[c].apply(&run.vehicle, &run.vehicle, true, &command, vehicle);
                vehicle.command = command;
                run.rotors[c].report(&run.vehicle, true, vehicle);
            }
        }
    }

    /// Each running plant over one step with its held input, in lanes; then the next step.
    #[inline(always)]
    fn integrate<S: Simd>(&mut self, simd: S, controllers: &[Controller<S>], attitudes: &[Attitude<S::f64s>]) {
        // The disturbances' sines at the step's middle and end, over the lanes.
        let mut arguments = [[PerChannel::<f64>::default(); 2]; MAX];
        for (arguments, run) in arguments.iter_mut().zip(&self.runs) {
            *arguments = run.disturbance.arguments(run.frame.time, run.dt);
        }
        let mut sines = [[PerChannel::<f64>::default(); 2]; MAX];
        for point in 0..2 {
            for channel in Channel::ALL {
                let (s, _) = sin_cos(simd, gather::<S>(|lane| arguments[lane][point][channel]));
                let s = scatter::<S>(s);
                for (lane, sines) in sines.iter_mut().enumerate() {
                    sines[point][channel] = s[lane];
                }
            }
        }
        let mut steps = [None; MAX];
        for ((step, run), sines) in steps.iter_mut().zip(&mut self.runs).zip(sines) {
            let (t, dt) = (run.frame.time, run.dt);
            *step = (!run.done).then(|| run.disturbance.step_from(t, dt, sines));
        }
        let (t, dt) = (self.runs[0].frame.time, self.runs[0].dt);
        let disturbance = |point| {
            PerChannel::from_fn(|channel| {
                gather::<S>(|lane| steps[lane].as_ref().map_or(0.0, |step| step.at(point)[channel]))
            })
        };
        let points = [StagePoint::Start, StagePoint::Middle, StagePoint::End].map(disturbance);
        for (c, (controller, sensed)) in controllers.iter().zip(attitudes).enumerate() {
            let runs = &self.runs;
            let input: [S::f64s; 4] =
                std::array::from_fn(|k| gather::<S>(|lane| runs[lane].rotors[c].applied.as_array()[k]));
            let omega_r = gather::<S>(|lane| runs[lane].rotors[c].omega_r);
            let step = Step {
                simd,
                coefficients: &controller.coefficients,
                sensed: *sensed,
                input,
                omega_r,
                disturbance: &points,
            };
            let next = rk4_step_of(t, &StateLanes(simd, self.states::<S>(c)), dt, step);
            let components = next.1.map(scatter::<S>);
            for (lane, run) in self.runs.iter_mut().enumerate() {
                if !run.done && !run.stopped[c] {
                    run.frame.controllers[c].state = State::from_array(std::array::from_fn(|i| components[i][lane]));
                }
            }
        }
        for run in self.runs.iter_mut().filter(|run| !run.done) {
            run.frame.step += 1;
            run.frame.time = run.frame.step as f64 * run.dt;
        }
    }
}

/// Controller `c` of `run` stops on `fault` at this frame.
fn stop(run: &mut Run, c: usize, fault: Fault) {
    run.stopped[c] = true;
    run.frame.controllers[c].active = false;
    run.frame.faults.push((c, fault));
}
