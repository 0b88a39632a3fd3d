use super::*;

#[test]
fn wilson_intervals_match_known_values() {
    // 0 of 1000: [0, 0.38 %]; 50 of 100: 50 % ± 9.6 %.
    let [lo, hi] = wilson(0, 1000);
    assert_eq!(lo, 0.0);
    assert!((hi - 0.003_826).abs() < 1e-5, "{hi}");
    let [lo, hi] = wilson(50, 100);
    assert!((lo - 0.4038).abs() < 1e-4 && (hi - 0.5962).abs() < 1e-4, "{lo} {hi}");
    assert_eq!(wilson(0, 0), [0.0, 1.0]);
}

#[test]
fn memory_is_bounded_whatever_the_runs() {
    let runs = 3 * RESERVOIR as u64;
    let mut builder = StatsBuilder::default();
    for run in 0..runs {
        builder.observe(&Row {
            run,
            seed: 0,
            values: vec![],
            controller: "SMC".into(),
            law: Law::Smc,
            channel: Channel::Roll,
            rejected: None,
            metrics: Some(crate::campaign::Metrics {
                max_abs_output: 0.1,
                constraint_held: true,
                margin: 0.1,
                time_outside_constraint: 0.0,
                max_abs_error: 0.1,
                reaching_time: None,
                reaching_bound: Some(1.0),
                settling_time: (run % 2 == 0).then_some(run as f64),
                rms_error: 0.0,
                chattering: run as f64,
                steady_chattering: 0.0,
                fault: None,
                fault_time: None,
                filter_changed: None,
                filter_infeasible: None,
                filter_mean_change: None,
                position_rms_error: None,
                position_max_error: None,
                box_margin: None,
            }),
        });
    }
    let channel = &builder.gathered["SMC"].channels[&Channel::Roll];
    assert_eq!(
        channel.runs.values().count(),
        RESERVOIR,
        "the sample holds at most RESERVOIR runs"
    );
    let summary = builder.finish("c", false, None);
    let roll = &summary.controllers[0].channels[0];
    assert_eq!(summary.runs, runs);
    assert_eq!(roll.never_settled, runs / 2, "counted exactly, not from the sample");
    assert_eq!(roll.sampled, Some(RESERVOIR as u64));
    // A uniform sample's median TV is near the middle of 0..runs.
    assert!((roll.tv_median / runs as f64 - 0.5).abs() < 0.01, "{}", roll.tv_median);
}

#[test]
fn quantiles_are_nearest_rank() {
    let values: Vec<f64> = (1..=100).map(f64::from).collect();
    assert_eq!(quantile(&values, 0.5), 50.0);
    assert_eq!(quantile(&values, 0.95), 95.0);
    assert_eq!(quantile(&[3.0], 0.95), 3.0);
    assert!(quantile(&[], 0.5).is_nan());
}

#[test]
fn the_table_says_a_huge_number_in_a_few_digits() {
    // A run that diverged can leave a margin of −1e200: fixed decimals printed 200 digits.
    assert_eq!(fixed_or_exponent(-1e200, 5), "-1.000e200");
    assert_eq!(fixed_or_exponent(0.012345678, 5), "0.01235");
    assert_eq!(fixed_or_exponent(149.25, 4), "149.2500");
    assert_eq!(fixed_or_exponent(f64::NEG_INFINITY, 5), "-inf");
}
