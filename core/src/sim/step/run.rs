//! A run in its lane: what stays per run (its channels, disturbance, sensors and rotor noise),
//! each of its vehicles, and its frame.

use crate::channel::PerChannel;
use crate::constraint::Constraint;
use crate::disturbance::DisturbanceSource;
use crate::motors::MotorNoise;
use crate::scenario::{ChannelReference, Scenario};
use crate::sensors::{Reading, Sensors};
use crate::sim::vehicle::{ControlSample, FlyingVehicle, Plant};
use crate::sim::{Fault, Frame, VehicleFrame};
use crate::trajectory::Trajectory;

pub(crate) struct Run {
    pub steps: u64,
    pub dt: f64,
    pub control_every: u64,
    pub plant: Plant,
    pub references: PerChannel<ChannelReference>,
    pub trajectory: Option<Trajectory>,
    pub constraints: PerChannel<Constraint>,
    pub disturbance: DisturbanceSource,
    /// None for perfect sensors; the noise and bias drawn at the current control sample.
    pub sensors: Option<Sensors>,
    pub offsets: Option<PerChannel<Reading>>,
    /// None for rotors without speed noise.
    pub motor_noise: Option<MotorNoise>,
    pub vehicles: Vec<FlyingVehicle>,
    pub frame: Frame,
    /// The run has ended: its last frame is observed.
    pub done: bool,
}

impl Run {
    /// `scenario` at frame 0, every vehicle at the initial state, nothing sensed yet.
    pub fn new(scenario: &Scenario) -> Self {
        let x0 = crate::sim::initial_state(scenario);
        let plant = Plant {
            vehicle: scenario.vehicle,
            coefficients: scenario.vehicle.coefficients(),
            motors: scenario.motors,
        };
        let sensors = sensors(scenario);
        let longest_delay = sensors.as_ref().map_or(0, Sensors::longest_delay);
        let position = scenario.position.as_ref();
        let vehicles = (scenario.controllers.iter())
            .map(|spec| FlyingVehicle::new(spec, &plant, &x0, longest_delay, position, scenario.inner_loops))
            .collect();
        Run {
            steps: scenario.steps,
            dt: scenario.dt,
            control_every: scenario.control_every,
            plant,
            references: scenario.channels.map(|c| c.reference),
            trajectory: position.map(|p| p.trajectory.clone()),
            constraints: scenario.channels.map(|c| c.constraint),
            disturbance: DisturbanceSource::new(scenario.channels.map(|c| c.disturbance), scenario.seed),
            sensors,
            offsets: None,
            motor_noise: (scenario.motors.noise > 0.0).then(|| MotorNoise::new(&scenario.motors, scenario.seed)),
            vehicles,
            frame: Frame::initial(x0, scenario.controllers.len()),
            done: false,
        }
    }

    /// True once the frame at the final time has been computed, or every controller stopped.
    pub fn is_done(&self) -> bool {
        self.frame.step >= self.steps || (0..self.vehicles.len()).all(|c| !self.flies(c))
    }

    /// Whether controller `c` still flies: its frame is active until it stops.
    pub fn flies(&self, c: usize) -> bool {
        self.frame.controllers[c].active
    }

    /// Whether the current step is a control sample (the controllers compute a command).
    pub fn is_control_sample(&self) -> bool {
        self.frame.step.is_multiple_of(self.control_every)
    }

    /// Controller `c` stops on `fault` at this frame.
    pub fn stop(&mut self, c: usize, fault: Fault) {
        self.frame.controllers[c].active = false;
        self.frame.faults.push((c, fault));
    }

    /// Controller `c`'s command at the current step by its own code (a controller that is not a
    /// built-in law in lanes): it stops on a fault.
    pub fn decide_alone(&mut self, c: usize) {
        let sampled = self.is_control_sample();
        let flown = self.fly(c, |vehicle, plant, frame, sample| {
            vehicle.decide(plant, frame, sampled.then_some(sample))
        });
        if let Err(fault) = flown {
            self.stop(c, fault);
        }
    }

    /// `f` of vehicle `c`, the plant, the vehicle's frame, and what a control sample gives it now.
    pub fn fly<R>(
        &mut self,
        c: usize,
        f: impl FnOnce(&mut FlyingVehicle, &Plant, &mut VehicleFrame, &ControlSample) -> R,
    ) -> R {
        let Run {
            plant, vehicles, frame, ..
        } = self;
        let sample = ControlSample {
            time: frame.time,
            references: &frame.references,
            corridors: &frame.corridors,
        };
        f(&mut vehicles[c], plant, &mut frame.controllers[c], &sample)
    }
}

/// The scenario's sensors, if they are not perfect.
fn sensors(scenario: &Scenario) -> Option<Sensors> {
    let sensors = Sensors::new(
        scenario.channels.map(|c| c.sensor),
        scenario.channels.map(|c| c.sensor_delay),
        scenario.seed,
    );
    (!sensors.is_ideal()).then_some(sensors)
}
