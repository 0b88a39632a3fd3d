//! A simulation stepped sample by sample from outside (`Simulation::awaiting`), as a Gymnasium
//! environment steps it, gives the frames of a run bit for bit.

use quadviz_core::scenario::Scenario;
use quadviz_core::sim::{Frame, Simulation};

fn paper_at(control_rate: f64) -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/paper.toml");
    let text = std::fs::read_to_string(path).expect("scenarios/paper.toml");
    let text = text.replace("duration = 10.0 ", "duration = 2.0 ");
    let text = format!("control_rate = {control_rate}\n{text}");
    Scenario::parse(&text, std::path::Path::new("paper.toml")).expect("a valid scenario")
}

fn run(scenario: &Scenario) -> Vec<Frame> {
    let mut frames = Vec::new();
    Simulation::new(scenario).run_to_end(|frame| frames.push(frame.clone()));
    frames
}

fn stepped(scenario: &Scenario) -> Vec<Frame> {
    let mut frames = Vec::new();
    let mut simulation = Simulation::awaiting(scenario);
    loop {
        simulation.decide_now();
        frames.push(simulation.frame().clone());
        if simulation.is_done() {
            return frames;
        }
        simulation.advance_to_sample(|frame| frames.push(frame.clone()));
        assert!(simulation.is_control_sample() || simulation.is_done());
    }
}

#[test]
fn stepping_sample_by_sample_gives_the_frames_of_a_run() {
    for rate in [1000.0, 250.0] {
        let scenario = paper_at(rate);
        let (whole, by_sample) = (run(&scenario), stepped(&scenario));
        assert_eq!(whole.len(), by_sample.len(), "{rate} Hz");
        assert!(whole == by_sample, "{rate} Hz: the frames differ");
    }
}

#[test]
fn an_awaiting_frame_has_its_readings_but_not_its_commands() {
    let scenario = paper_at(250.0);
    let mut simulation = Simulation::awaiting(&scenario);
    let decided = Simulation::new(&scenario);
    let (waiting, done) = (simulation.frame(), decided.frame());
    assert_eq!(waiting.controllers[0].measured, done.controllers[0].measured);
    assert_ne!(waiting.controllers[0].command, done.controllers[0].command);
    simulation.decide_now();
    assert!(simulation.frame() == decided.frame());
}
