//! The summary as the fixed-width text table printed at the end of a run.

use std::fmt::Write as _;

use super::Summary;
use crate::channel::Channel;

/// `v` with `decimals`, or in exponent form when so large that the columns would not hold it (a
/// run that diverged has figures of 1e300).
fn number(v: f64, decimals: usize) -> String {
    if v.abs() >= 1e9 {
        format!("{v:.2e}")
    } else {
        format!("{v:.decimals$}")
    }
}

impl Summary {
    /// The summary as a fixed-width text table, one row per controller and channel.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let opt = |v: Option<f64>| v.map_or("never".to_owned(), |v| format!("{v:.3}"));
        // A bound or barrier that moves has no single value: "t" (it varies in time).
        let fixed = |v: Option<f64>| v.map_or("t".to_owned(), |v| format!("{v:.3}"));
        let _ = writeln!(
            out,
            "{:<16} {:<8} {:>9} {:>7} {:>5} {:>9} {:>7} {:>8} {:>8} {:>8} {:>9} {:>11} {:>11}",
            "controller",
            "channel",
            "max|y|",
            "h_c",
            "held",
            "max|η1|",
            "h_b",
            "reach s",
            "bound s",
            "settle s",
            "RMS η1",
            "TV(u)/s",
            "steady TV/s"
        );
        for c in &self.controllers {
            for m in c.channels.values() {
                let _ = writeln!(
                    out,
                    "{:<16} {:<8} {:>9} {:>7} {:>5} {:>9} {:>7} {:>8} {:>8} {:>8} {:>9} {:>11} {:>11}",
                    c.name,
                    m.channel,
                    number(m.max_abs_output, 4),
                    fixed(m.constraint),
                    if m.constraint_held { "yes" } else { "NO" },
                    number(m.max_abs_error, 4),
                    fixed(m.barrier),
                    // A controller with no sliding surface or bound of its own has neither.
                    match (m.reaching_time, m.reaching_bound) {
                        (None, None) => "-".to_owned(),
                        (time, _) => opt(time),
                    },
                    m.reaching_bound.map_or("-".to_owned(), |b| number(b, 3)),
                    opt(m.settling_time),
                    number(m.rms_error, 5),
                    number(m.chattering, 4),
                    number(m.steady_chattering, 4)
                );
            }
            if c.clamped_steps > 0 {
                let _ = writeln!(
                    out,
                    "{:<16} rotors clamped at Ω = 0 in {} steps",
                    c.name, c.clamped_steps
                );
            }
            if let Some(saturation) = c.rotor_saturation {
                let [a, b, c_, d] = saturation;
                let _ = writeln!(
                    out,
                    "{:<16} rotors saturated for {a:.3}, {b:.3}, {c_:.3}, {d:.3} s (Ω1..Ω4)",
                    c.name
                );
            }
            if !c.model_mismatch.is_empty() {
                let _ = writeln!(
                    out,
                    "{:<16} controller's model differs from the plant: {}",
                    c.name,
                    c.model_mismatch.join(", ")
                );
            }
            if let Some(filter) = &c.safety_filter {
                let change: Vec<String> = Channel::ALL
                    .iter()
                    .map(|&ch| format!("{} {:.4} {}", ch.input_name(), filter.mean_change[ch], ch.input_unit()))
                    .collect();
                let _ = writeln!(
                    out,
                    "{:<16} safety filter changed {} of {} samples ({} infeasible); mean change {}",
                    c.name,
                    filter.changed,
                    filter.samples,
                    filter.infeasible,
                    change.join(", ")
                );
            }
            if let Some(position) = &c.position {
                let [x, y, z] = position.rms_error_axes;
                let held = match (position.box_held, position.box_margin) {
                    (Some(held), Some(margin)) => format!(
                        "; box {} (margin {margin:.3} m)",
                        if held { "held" } else { "NOT held" }
                    ),
                    _ => String::new(),
                };
                let _ = writeln!(
                    out,
                    "{:<16} position error RMS {:.4} m (x {x:.4}, y {y:.4}, z {z:.4}), max {:.4} m{held}",
                    c.name, position.rms_error, position.max_error
                );
            }
            if let Some(fault) = &c.fault {
                let _ = writeln!(
                    out,
                    "{:<16} STOPPED at t = {:.3} s: {}; its figures above cover only t = 0 to {:.3} s",
                    c.name, fault.time, fault.cause, fault.figures_to
                );
            }
        }
        let _ = writeln!(
            out,
            "TV(u)/s: total variation of the channel's input per second (chattering); steady: from t = {} s",
            self.steady_from
        );
        if self.interrupted {
            let _ = writeln!(
                out,
                "interrupted at t = {:.3} s: the figures cover what ran",
                self.simulated_time
            );
        }
        out
    }
}
