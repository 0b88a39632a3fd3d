//! A run's frames are the same whether the simulation steps on a thread of its own
//! (`sim::spawn`, in any block length) or on the caller's (`sim::inline`); and either stream
//! says the same when it is stopped, left early, or its simulation panics.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use quadviz_core::channel::PerChannel;
use quadviz_core::control::{Command, ControlFault, Controller, Decision, Observation};
use quadviz_core::plant::Inputs;
use quadviz_core::scenario::Scenario;
use quadviz_core::sim::{self, Frame, FrameStream, Pacing};

const PAPER: &str = include_str!("../../scenarios/paper.toml");

fn paper(seconds: f64) -> Scenario {
    let text = PAPER.replace("duration = 10.0", &format!("duration = {seconds}"));
    Scenario::parse(&text, Path::new("paper.toml")).unwrap()
}

fn streams(scenario: &Scenario, stop: &Arc<AtomicBool>) -> [(&'static str, FrameStream); 3] {
    let pacing = Pacing::AsFastAsPossible;
    [
        ("inline", sim::inline(scenario, stop.clone())),
        (
            "thread, blocks of 500",
            sim::spawn(scenario.clone(), pacing, stop.clone(), 500, 2).unwrap(),
        ),
        (
            "thread, blocks of 10",
            sim::spawn(scenario.clone(), pacing, stop.clone(), 10, 64).unwrap(),
        ),
    ]
}

fn every_frame(stream: &mut FrameStream) -> Vec<Frame> {
    let mut frames = Vec::new();
    while let Some(block) = stream.next_frames() {
        frames.extend(block.iter().cloned());
    }
    frames
}

#[test]
fn inline_and_threaded_streams_give_the_same_frames() {
    let scenario = paper(1.0);
    let stop = Arc::new(AtomicBool::new(false));
    let [(_, mut reference), others @ ..] = streams(&scenario, &stop);
    let expected = every_frame(&mut reference);
    assert_eq!(expected.len(), 1001, "frames 0 to 1 s at 1 kHz");
    assert!(!reference.finish().unwrap().interrupted);
    for (name, mut stream) in others {
        assert!(every_frame(&mut stream) == expected, "{name}: other frames");
        assert!(!stream.finish().unwrap().interrupted, "{name}");
    }
}

#[test]
fn a_stream_left_before_its_end_says_it_was_interrupted() {
    let scenario = paper(1.0);
    let stop = Arc::new(AtomicBool::new(false));
    for (name, mut stream) in streams(&scenario, &stop) {
        assert!(stream.next_frames().is_some(), "{name}");
        assert!(stream.finish().unwrap().interrupted, "{name}");
    }
}

#[test]
fn the_stop_flag_ends_either_stream_early_as_interrupted() {
    let scenario = paper(10.0);
    let stop = Arc::new(AtomicBool::new(false));
    for (name, mut stream) in streams(&scenario, &stop) {
        stop.store(false, Ordering::SeqCst);
        assert!(stream.next_frames().is_some(), "{name}");
        stop.store(true, Ordering::SeqCst);
        let rest = every_frame(&mut stream);
        assert!(rest.len() < 10_000, "{name}: stopped well before the end");
        assert!(stream.finish().unwrap().interrupted, "{name}");
    }
}

/// Hovers, and panics at its 50th call.
struct PanicsLater(u32);

impl Controller for PanicsLater {
    fn law(&self) -> &str {
        "panics-later"
    }

    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        self.0 += 1;
        assert!(self.0 < 50, "a controller's bug");
        Ok(Decision {
            command: Command::Inputs(Inputs::new(o.model.hover_thrust(), 0.0, 0.0, 0.0)),
            signals: PerChannel::default(),
        })
    }
}

#[test]
fn a_panic_in_the_simulation_ends_either_stream_with_panicked() {
    let mut scenario = paper(1.0);
    scenario.controllers.clear();
    scenario
        .add_controller("buggy", || Box::new(PanicsLater(0)) as Box<dyn Controller>)
        .unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    for (name, mut stream) in streams(&scenario, &stop) {
        let frames = every_frame(&mut stream);
        assert!(frames.len() < 1001, "{name}: ended early");
        assert!(stream.finish().is_err(), "{name}: says it panicked");
    }
}
