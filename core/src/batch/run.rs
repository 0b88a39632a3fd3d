//! A run in its lane: what stays per run (its channels, disturbance, sensors and rotor noise),
//! each of its vehicles (rotors, the sensors' delay line, what the controller saw), its frame
//! and its summary. Set up as [`crate::sim::Simulation`] sets a run up.

use crate::channel::{Channel, PerChannel};
use crate::constraint::Constraint;
use crate::control::{BarrierFault, OutsideBarrier, SlidingController};
use crate::disturbance::DisturbanceSource;
use crate::motors::{MotorNoise, Motors};
use crate::plant::{Attitude, Inputs, State, Vehicle};
use crate::scenario::{ChannelReference, Scenario};
use crate::sensors::{DelayLine, Reading, Sensors};
use crate::sim::{self, Fault, Frame, Rotors};
use crate::summary::SummaryBuilder;

pub(super) struct Run {
    pub steps: u64,
    pub dt: f64,
    pub control_every: u64,
    /// The plant.
    pub vehicle: Vehicle,
    pub references: PerChannel<ChannelReference>,
    pub constraints: PerChannel<Constraint>,
    pub disturbance: DisturbanceSource,
    /// None for perfect sensors; the noise and bias drawn at the current control sample.
    pub sensors: Option<Sensors>,
    pub offsets: Option<PerChannel<Reading>>,
    /// None for rotors without speed noise.
    pub motor_noise: Option<MotorNoise>,
    pub vehicles: Vec<Flown>,
    pub frame: Frame,
    pub summary: SummaryBuilder,
    /// The run has ended: its last frame is observed.
    pub done: bool,
}

/// One controller's vehicle in a run, as `ControllerRun` keeps it.
pub(super) struct Flown {
    pub law: SlidingController,
    /// The vehicle the controller believes in.
    pub model: Vehicle,
    /// The plant's input is the command whenever no rotor saturates.
    pub exact: bool,
    /// It sees through the scenario's sensors (else the true state).
    pub sensed: bool,
    pub rotors: Rotors,
    pub history: DelayLine,
    /// What it saw at its last sample, if not the true state.
    pub seen: Option<(State, Attitude)>,
}

impl Run {
    /// `scenario` at frame 0, nothing sensed yet; its controllers are sliding ones
    /// ([`super::covers`]).
    pub fn new(scenario: &Scenario) -> Self {
        let sensors = sim::sensors(scenario);
        let longest_delay = sensors.as_ref().map_or(0, Sensors::longest_delay);
        let vehicles = scenario
            .controllers
            .iter()
            .filter_map(|spec| {
                let motors = if spec.ideal { Motors::default() } else { scenario.motors };
                Some(Flown {
                    law: spec.design.sliding()?.clone(),
                    model: spec.model,
                    exact: spec.model == scenario.vehicle && motors.is_ideal(),
                    sensed: !spec.ideal,
                    rotors: Rotors::new(motors),
                    history: DelayLine::new(longest_delay),
                    seen: None,
                })
            })
            .collect();
        Run {
            steps: scenario.steps,
            dt: scenario.dt,
            control_every: scenario.control_every,
            vehicle: scenario.vehicle,
            references: scenario.channels.map(|c| c.reference),
            constraints: scenario.channels.map(|c| c.constraint),
            disturbance: DisturbanceSource::new(scenario.channels.map(|c| c.disturbance), scenario.seed),
            sensors,
            offsets: None,
            motor_noise: sim::motor_noise(scenario),
            vehicles,
            frame: Frame::initial(sim::initial_state(scenario), scenario.controllers.len()),
            summary: SummaryBuilder::new(scenario),
            done: false,
        }
    }

    /// True once the frame at the final time has been computed, or every controller stopped (as
    /// `Simulation::is_done`).
    pub fn is_done(&self) -> bool {
        self.frame.step >= self.steps || (0..self.vehicles.len()).all(|c| !self.flies(c))
    }

    /// Whether controller `c` still flies: its frame is active until it stops.
    pub fn flies(&self, c: usize) -> bool {
        self.frame.controllers[c].active
    }

    /// Whether the current step is a control sample.
    pub fn is_control_sample(&self) -> bool {
        self.frame.step.is_multiple_of(self.control_every)
    }

    /// Controller `c` stops on `fault` at this frame.
    pub fn stop(&mut self, c: usize, fault: Fault) {
        self.frame.controllers[c].active = false;
        self.frame.faults.push((c, fault));
    }

    /// Fly controller `c`'s `command` at a sample, from its law with errors `eta1` (η1 per channel;
    /// the channels `outside` their barrier), as `SlidingController::command` and `ControllerRun::decide` do:
    /// the first channel outside stops it, then a command not finite. The frame's signals and
    /// level command are left alone: only a recording shows them, and runs in lanes give
    /// summaries.
    pub fn command(
        &mut self,
        c: usize,
        eta1: PerChannel<f64>,
        outside: PerChannel<bool>,
        command: &Inputs,
    ) -> Result<(), Fault> {
        if let Some(channel) = Channel::ALL.into_iter().find(|ch| outside[*ch]) {
            let outside = OutsideBarrier::at(eta1[channel], &self.frame.corridors[channel].barrier);
            return Err(Fault::Barrier(BarrierFault { channel, outside }));
        }
        if !command.is_finite() {
            return Err(Fault::NonFinite);
        }
        let vehicle = &mut self.vehicles[c];
        let frame = &mut self.frame.controllers[c];
        vehicle
            .rotors
            .apply(&vehicle.model, &self.vehicle, vehicle.exact, command, frame);
        frame.command = *command;
        Ok(())
    }
}
