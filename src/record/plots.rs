//! Each channel's plots: the output with its bands, the input and δ, and every signal the
//! controllers declare (σ, V, …), one entity per plot whose rows hold all its series.

use super::columns::ScalarColumn;
use super::layout::{self, Quantity, SignalPlot};
use crate::channel::{Channel, PerChannel};
use crate::scenario::{ChannelReference, Scenario};
use crate::sim::{Frame, VehicleFrame};

pub(super) struct ChannelPlots {
    /// Per channel, per [`Quantity`].
    quantities: PerChannel<[ScalarColumn; 3]>,
    /// Per signal the controllers declare, its plot on each channel.
    signals: Vec<(SignalPlot, PerChannel<ScalarColumn>)>,
    /// The channels whose references are each vehicle's own (roll and pitch under `[position]`):
    /// their output plots have no shared y_d and band (the vehicles' y_d are under them).
    own_reference: PerChannel<bool>,
}

impl ChannelPlots {
    pub fn new(scenario: &Scenario, signals: Vec<SignalPlot>) -> Self {
        let count = scenario.controllers.len();
        let quantities = PerChannel::from_fn(|channel| {
            Quantity::ALL.map(|quantity| {
                let width = match quantity {
                    Quantity::Output => 5 + count,
                    Quantity::Disturbance => 1,
                    Quantity::Input => count,
                };
                ScalarColumn::new(layout::plot(channel, quantity), width)
            })
        });
        let signals = signals
            .into_iter()
            .map(|plot| {
                let columns =
                    PerChannel::from_fn(|c| ScalarColumn::new(layout::signal(c, plot.name), plot.series.len()));
                (plot, columns)
            })
            .collect();
        let own_reference = PerChannel::from_fn(|channel| {
            scenario.position.is_some()
                && channel != Channel::Altitude
                && scenario.channels[channel].reference == ChannelReference::Position
        });
        Self {
            quantities,
            signals,
            own_reference,
        }
    }

    /// Every column, to send.
    pub fn columns(&mut self) -> impl Iterator<Item = &mut ScalarColumn> {
        self.quantities
            .values_mut()
            .flatten()
            .chain(self.signals.iter_mut().flat_map(|(_, columns)| columns.values_mut()))
    }

    /// One row of every plot at `time` (`row` is scratch). A controller that has stopped logs
    /// NaN, which the viewer leaves out: its state from the step after it stopped
    /// ([`Frame::shows_state`]), its command and signals from that step.
    pub fn push(&mut self, frame: &Frame, time: i64, row: &mut Vec<f64>) {
        let per_controller = |row: &mut Vec<f64>, of_state: bool, value: &dyn Fn(&VehicleFrame) -> f64| {
            row.extend(frame.controllers.iter().enumerate().map(|(i, v)| {
                let shown = if of_state { frame.shows_state(i) } else { v.active };
                if shown { value(v) } else { f64::NAN }
            }));
        };
        for (channel, [output, input, disturbance]) in self.quantities.iter_mut() {
            let y_d = if self.own_reference[channel] {
                f64::NAN
            } else {
                frame.references[channel].value
            };
            let c = &frame.corridors[channel];
            row.clear();
            row.extend([y_d, y_d + c.barrier.above, y_d - c.barrier.below, c.upper, c.lower]);
            per_controller(row, true, &|v| v.state.output(channel));
            output.push(time, row);
            row.clear();
            per_controller(row, false, &|v| v.command.channel(channel));
            input.push(time, row);
            disturbance.push(time, &[frame.disturbance[channel]]);
        }
        for (plot, columns) in &mut self.signals {
            for (channel, column) in columns.iter_mut() {
                row.clear();
                row.extend(plot.series.iter().map(|&(i, slot)| {
                    let v = &frame.controllers[i];
                    if v.active { v.signals[channel][slot] } else { f64::NAN }
                }));
                column.push(time, row);
            }
        }
    }
}
