//! Campaign runs stepped in SIMD lanes (`quadviz_core::runs`): every run's result is the
//! one it has stepped alone, and the results are the same at any thread count. The runs differ
//! in vehicle, gains, disturbance, rotor lag and SMC-BLF's model of the vehicle, and some fault
//! (a disturbance beyond κ).

use quadviz::campaign::{Campaign, CampaignOptions, Shard, execute};
use quadviz::runs::laws_in_lanes;

use crate::common::{scenario, write_campaign};

const RUNS: u64 = 37;

fn campaign(dir: &std::path::Path) -> Campaign {
    let text = format!(
        "base = {:?}\nruns = {RUNS}\nseed = 5\n\
         [[vary]]\nfield = \"vehicle.mass\"\nuniform = [0.5, 0.8]\n\
         [[vary]]\nfield = \"channels.*.disturbance.amplitude\"\nuniform = [0.0, 9.0]\n\
         [[vary]]\nfield = \"channels.roll.gains.kappa\"\nuniform = [3.0, 7.0]\n\
         [[vary]]\nfield = \"motors.time_constant\"\nuniform = [0.0, 0.02]\n\
         [[vary]]\nfield = \"controllers.SMC-BLF.model.mass\"\nuniform = [0.6, 0.7]\n",
        scenario("paper.toml")
    );
    Campaign::load(&write_campaign(dir, "lanes.toml", &text)).expect("a valid campaign")
}

#[test]
fn a_campaign_in_lanes_gives_each_run_its_result_alone_at_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let campaign = campaign(dir.path());
    assert!(laws_in_lanes(&campaign.base), "the lanes fly these runs' laws");
    let alone: Vec<_> = (0..RUNS).map(|index| campaign.simulate(index)).collect();
    let faulted = alone
        .iter()
        .filter(|r| {
            r.outcome
                .as_ref()
                .is_ok_and(|s| s.controllers.iter().any(|c| c.fault.is_some()))
        })
        .count();
    assert!(faulted > 0 && faulted < RUNS as usize, "{faulted} runs with a fault");
    assert_eq!(campaign.simulate_many(0..RUNS), alone, "in lanes as alone");
    // An odd start: groups that begin elsewhere in the run order.
    assert_eq!(campaign.simulate_many(3..RUNS), alone[3..], "groups begun at run 3");
    let results = |threads| {
        let options = CampaignOptions {
            out: None,
            collect: true,
            shard: Shard::WHOLE,
            threads: Some(threads),
            keep_worst: 0,
            stop: Default::default(),
            progress: false,
            save: None,
        };
        execute(&campaign, &options).expect("the campaign runs").batches
    };
    assert_eq!(results(1), results(2), "one thread and two");
}
