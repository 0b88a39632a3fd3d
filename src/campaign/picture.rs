//! The campaign as a picture, in a Rerun recording: per controller, the distribution of the
//! margin (a histogram) and the margin against each varied parameter (scatters), with a layout.

use std::sync::atomic::AtomicBool;

use rerun::external::re_sdk_types::blueprint::archetypes::{PlotLegend, VisualBounds2D};
use rerun::external::re_sdk_types::blueprint::components;
use rerun::external::re_sdk_types::datatypes::Range2D;
use rerun::{BarChart, Color, Points2D};

use super::picture_axes as axes;
use super::reservoir::Reservoir;
use super::results::Row;
use crate::output::Output;
use crate::record::viewport::{self, Container, Node, View};
use crate::scenario::Scenario;

const APPLICATION: &str = "quadviz-campaign";

/// Bins of the margin histogram.
const BINS: usize = 40;

/// Each run's varied values and each controller's least margin over its channels: of every run
/// up to [`super::reservoir::RESERVOIR`], of a uniform sample of that many beyond (so that memory stays bounded).
pub struct Picture {
    columns: Vec<String>,
    controllers: Vec<(String, Color)>,
    runs: Reservoir<(Vec<f64>, Vec<Option<f64>>)>,
}

impl Picture {
    pub fn new(base: &Scenario, columns: Vec<String>) -> Self {
        let controllers = base
            .controllers
            .iter()
            .map(|c| (c.name.clone(), Color::from_rgb(c.color[0], c.color[1], c.color[2])))
            .collect();
        Self {
            columns,
            controllers,
            runs: Reservoir::default(),
        }
    }

    /// One run's rows.
    pub fn observe(&mut self, rows: &[Row]) {
        let Some(first) = rows.first() else { return };
        let margins = self
            .controllers
            .iter()
            .map(|(name, _)| {
                rows.iter()
                    .filter(|r| r.controller == *name)
                    .filter_map(|r| r.metrics.as_ref().map(|m| m.margin))
                    .reduce(f64::min)
            })
            .collect();
        self.runs.offer(first.run, (first.values.clone(), margins));
    }

    /// Write the recording to `path`. A scatter's axes are scaled to [0, 1] (a 2D view keeps its
    /// aspect and draws no axes), and drawn in the scene with their ticks at the real values;
    /// larger margins are up.
    pub fn save(&self, name: &str, output: &Output, stop: &AtomicBool) -> anyhow::Result<()> {
        let pending = output.begin(stop)?;
        let margins = self.runs.values().flat_map(|(_, m)| m.iter().flatten().copied());
        let (lo, hi) = range(margins);
        let ranges: Vec<(f64, f64)> = (0..self.columns.len())
            .map(|c| range(self.runs.values().map(|(values, _)| values[c])))
            .collect();
        let rec = rerun::RecordingStreamBuilder::new(APPLICATION).save(pending.path())?;
        viewport::send(&rec, APPLICATION, self.layout(), None)?;
        rec.send_recording_name(name.to_owned()).ok();
        let width = if hi > lo { (hi - lo) / BINS as f64 } else { 1.0 };
        let centres: Vec<f64> = (0..BINS).map(|b| lo + (b as f64 + 0.5) * width).collect();
        for (k, (controller, color)) in self.controllers.iter().enumerate() {
            let mut counts = vec![0u64; BINS];
            for m in self.runs.values().filter_map(|(_, m)| m[k]) {
                counts[((unit(m, (lo, hi)) * BINS as f32) as usize).min(BINS - 1)] += 1;
            }
            rec.log_static(
                format!("campaign/{controller}/margin"),
                &BarChart::new(counts)
                    .with_abscissa(centres.as_slice())
                    .with_widths([width as f32])
                    .with_color(*color),
            )?;
            for (c, column) in self.columns.iter().enumerate() {
                let points: Vec<[f32; 2]> = self
                    .runs
                    .values()
                    .filter_map(|(values, m)| m[k].map(|m| [unit(values[c], ranges[c]), 1.0 - unit(m, (lo, hi))]))
                    .collect();
                let entity = format!("campaign/{controller}/against/{column}");
                rec.log_static(
                    entity.as_str(),
                    &Points2D::new(points).with_colors([*color]).with_radii([0.006]),
                )?;
                axes::log(&rec, &entity, column, ranges[c], (lo, hi))?;
            }
        }
        rec.flush_blocking()?;
        // Dropping the stream writes the file's footer.
        drop(rec);
        pending.commit()?;
        Ok(())
    }

    /// Per controller, a column: the histogram above, the scatters below in tabs.
    fn layout(&self) -> Container {
        let columns = self.controllers.iter().map(|(controller, _)| {
            let histogram = View::bar_chart(
                format!("{controller}: runs by least margin (rad or m)"),
                format!("/campaign/{controller}/margin"),
            )
            .with(&PlotLegend::new().with_visible(false));
            let (x, y) = axes::SHOWN;
            let shown = VisualBounds2D::new(components::VisualBounds2D(Range2D {
                x_range: x.into(),
                y_range: y.into(),
            }));
            // The tab shows the field's name: the controller heads the column.
            let scatters = self.columns.iter().map(|column| {
                Node::from(
                    View::spatial_2d(column.as_str(), format!("/campaign/{controller}/against/{column}")).with(&shown),
                )
            });
            Node::from(Container::vertical([
                histogram.into(),
                Container::tabs(scatters).into(),
            ]))
        });
        Container::horizontal(columns)
    }
}

/// Where `v` lies in `(a, b)`, from 0 to 1 (the middle when the range is a point).
fn unit(v: f64, (a, b): (f64, f64)) -> f32 {
    if b > a { ((v - a) / (b - a)) as f32 } else { 0.5 }
}

/// The least and greatest of `values`.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
}
