//! `cargo bench -p quadviz-core --bench filter`: µs per QP the CBF safety filter solves, median of
//! 7 timings, over two fixed sets of problems captured by flying them once: the campaign base
//! `campaigns/bases/controllers.toml` as it stands (its six filtered controllers, at the samples
//! where each filter solves), and `scenarios/paper.toml`'s SMC under rotors ≤ 240 rad/s, which
//! makes every sample solve. The timed loop replays each controller's samples, in order, through
//! a fresh `SafetyFilter` (so one filter sees a sequence of problems, as in a run). It also
//! prints a hash of the bits of every filtered command: equal hashes, equal answers.

use std::hint::black_box;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use quadviz_core::channel::{Channel, PerChannel};
use quadviz_core::control::{
    Barrier, Cbf, Command, ControlFault, Controller, Corridor, Decision, Errors, Observation, SafetyFilter, Signal,
    Surface,
};
use quadviz_core::motors::Motors;
use quadviz_core::plant::{Attitude, Coefficients, Inputs, State, Vehicle};
use quadviz_core::reference::ReferenceSample;
use quadviz_core::scenario::Scenario;

const TIMINGS: usize = 7;

/// What a controller saw at one sample, and what it asked for.
#[derive(Clone, Copy)]
struct Sample {
    time: f64,
    state: State,
    attitude: Attitude,
    references: PerChannel<ReferenceSample>,
    corridors: PerChannel<Corridor>,
    coefficients: Coefficients,
    omega_r: f64,
    nominal: Inputs,
}

/// A controller that flies another and keeps what it saw.
struct Recorder {
    inner: Box<dyn Controller>,
    log: Arc<Mutex<Vec<Sample>>>,
}

impl Controller for Recorder {
    fn law(&self) -> &str {
        self.inner.law()
    }
    fn signals(&self) -> &[Signal] {
        self.inner.signals()
    }
    fn sliding_surface(&self) -> Option<PerChannel<Surface>> {
        self.inner.sliding_surface()
    }
    fn reaching_bound(&self, channel: Channel, e0: &Errors, barrier: &Barrier) -> Option<f64> {
        self.inner.reaching_bound(channel, e0, barrier)
    }
    fn needs_barrier(&self) -> bool {
        self.inner.needs_barrier()
    }
    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        let decision = self.inner.command(o)?;
        if let Command::Inputs(nominal) = decision.command {
            self.log.lock().unwrap().push(Sample {
                time: o.time,
                state: *o.state,
                attitude: *o.attitude,
                references: *o.references,
                corridors: *o.corridors,
                coefficients: *o.coefficients,
                omega_r: o.omega_r,
                nominal,
            });
        }
        Ok(decision)
    }
}

/// One filtered controller's problems: the filter's set-up and the samples at which it solves.
struct Flight {
    cbf: Cbf,
    motors: Motors,
    barrier: bool,
    model: Vehicle,
    samples: Vec<Sample>,
}

impl Flight {
    fn filter(&self) -> SafetyFilter {
        SafetyFilter::new(self.cbf, &self.motors, self.barrier)
    }

    /// The filtered command at each sample, through one filter.
    fn replay(&self, samples: &[Sample]) -> Vec<(Inputs, bool)> {
        let mut filter = self.filter();
        let coefficients = self.model.coefficients();
        samples
            .iter()
            .map(|s| {
                assert_eq!(s.coefficients, coefficients);
                let o = Observation {
                    time: s.time,
                    state: &s.state,
                    attitude: &s.attitude,
                    references: &s.references,
                    corridors: &s.corridors,
                    model: &self.model,
                    coefficients: &s.coefficients,
                    omega_r: s.omega_r,
                };
                let (command, filtering) = filter.filter(&o, s.nominal);
                (command, filtering.infeasible)
            })
            .collect()
    }
}

/// Fly `scenario` once and keep, per filtered controller, the samples at which its filter solves
/// a QP (those whose command differs from the nominal, or that it reports infeasible).
fn capture(mut scenario: Scenario) -> Vec<Flight> {
    let mut flights = Vec::new();
    let mut logs = Vec::new();
    for spec in scenario.controllers.iter_mut() {
        let Some(cbf) = spec.safety_filter else { continue };
        let log = Arc::new(Mutex::new(Vec::new()));
        let (design, shared) = (spec.design.clone(), log.clone());
        spec.design = quadviz_core::control::Design::Custom(Arc::new(move || {
            Box::new(Recorder {
                inner: design.build(),
                log: shared.clone(),
            }) as Box<dyn Controller>
        }));
        flights.push(Flight {
            cbf,
            motors: if spec.ideal { Motors::default() } else { scenario.motors },
            barrier: spec.design.build().needs_barrier(),
            model: spec.model,
            samples: Vec::new(),
        });
        logs.push(log);
    }
    quadviz_core::simulate(&scenario);
    for (flight, log) in flights.iter_mut().zip(logs) {
        let all = std::mem::take(&mut *log.lock().unwrap());
        let results = flight.replay(&all);
        flight.samples = all
            .into_iter()
            .zip(results)
            .filter(|(s, (command, infeasible))| *command != s.nominal || *infeasible)
            .map(|(s, _)| s)
            .collect();
    }
    flights
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// FNV-1a over the bits of every command and infeasible flag.
fn hash(results: &[(Inputs, bool)], mut h: u64) -> u64 {
    for (command, infeasible) in results {
        for v in command
            .as_array()
            .iter()
            .map(|v| v.to_bits())
            .chain([u64::from(*infeasible)])
        {
            h = (h ^ v).wrapping_mul(0x100_0000_01b3);
        }
    }
    h
}

fn load(relative: &str, edit: impl Fn(String) -> String) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    let text = edit(std::fs::read_to_string(&path).expect("readable scenario"));
    Scenario::parse(&text, &path).expect("valid scenario")
}

fn main() {
    let base = load("../campaigns/bases/controllers.toml", |t| t);
    // paper.toml's SMC alone, filtered, on rotors that top out at 240 rad/s (hover: 225.7).
    let weak = load("../scenarios/paper.toml", |text| {
        let cut = text.find("[[controllers]]").expect("paper.toml has controllers");
        format!(
            "{}[[controllers]]\nname = \"SMC+CBF\"\nlaw = \"smc\"\nsafety_filter = {{ kind = \"cbf\" }}\n",
            text[..cut].replacen("dt = 0.001", "dt = 0.001\n[motors]\nmax_speed = 240.0\n", 1)
        )
    });
    let sets = [
        ("controllers base, 6 filtered controllers", capture(base)),
        ("paper SMC+CBF, rotors <= 240 rad/s", capture(weak)),
    ];
    let mut timings = vec![Vec::new(); sets.len()];
    let mut hashes = vec![0xcbf2_9ce4_8422_2325_u64; sets.len()];
    for round in 0..TIMINGS {
        for (k, (_, flights)) in sets.iter().enumerate() {
            let solves: usize = flights.iter().map(|f| f.samples.len()).sum();
            let started = Instant::now();
            let results: Vec<_> = flights.iter().map(|f| black_box(f.replay(&f.samples))).collect();
            timings[k].push(started.elapsed().as_secs_f64() * 1e6 / solves as f64);
            if round == 0 {
                hashes[k] = results.iter().fold(hashes[k], |h, r| hash(r, h));
            }
        }
    }
    println!("CBF safety filter, µs per QP solve (median of {TIMINGS}, each a replay of every problem):");
    for (k, (name, flights)) in sets.iter().enumerate() {
        let solves: usize = flights.iter().map(|f| f.samples.len()).sum();
        let (lo, hi) = timings[k]
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), t| (lo.min(*t), hi.max(*t)));
        println!(
            "  {name}: {solves} QPs, {:.2} µs (range {lo:.2}–{hi:.2}); answers' hash {:016x}",
            median(timings[k].clone()),
            hashes[k]
        );
    }
}
