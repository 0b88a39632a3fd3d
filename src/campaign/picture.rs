//! The campaign as a picture, in a Rerun recording: per controller, the distribution of the
//! margin (a histogram) and the margin against each varied parameter (scatters), with a layout.

use std::sync::atomic::AtomicBool;

use rerun::blueprint::{BarChartView, Blueprint, ContainerLike, Horizontal, Spatial2DView, Tabs, Vertical};
use rerun::{BarChart, Color, Points2D};

use super::results::Row;
use super::sample::Sample;
use crate::output::Output;
use crate::scenario::Scenario;

/// Bins of the margin histogram.
const BINS: usize = 40;

/// Each run's varied values and each controller's least margin over its channels: of every run
/// up to [`super::sample::SAMPLE`], of a uniform sample of that many beyond (so that memory stays bounded).
pub struct Picture {
    columns: Vec<String>,
    controllers: Vec<(String, Color)>,
    runs: Sample<(Vec<f64>, Vec<Option<f64>>)>,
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
            runs: Sample::default(),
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

    /// Write the recording to `path`. Both axes of a scatter are scaled to [0, 1] (a 2D view
    /// keeps its aspect), with their ranges in the view's title; larger margins are up.
    pub fn save(&self, name: &str, output: &Output, stop: &AtomicBool) -> anyhow::Result<()> {
        let pending = output.begin(stop)?;
        let margins = self.runs.values().flat_map(|(_, m)| m.iter().flatten().copied());
        let (lo, hi) = range(margins);
        let ranges: Vec<(f64, f64)> = (0..self.columns.len())
            .map(|c| range(self.runs.values().map(|(values, _)| values[c])))
            .collect();
        let rec = rerun::RecordingStreamBuilder::new("quadviz-campaign")
            .with_blueprint(self.blueprint((lo, hi), &ranges))
            .save(pending.path())?;
        rec.send_recording_name(name.to_owned()).ok();
        let unit = |v: f64, (a, b): (f64, f64)| if b > a { ((v - a) / (b - a)) as f32 } else { 0.5 };
        for (k, (controller, color)) in self.controllers.iter().enumerate() {
            let mut counts = vec![0u64; BINS];
            for m in self.runs.values().filter_map(|(_, m)| m[k]) {
                counts[((unit(m, (lo, hi)) * BINS as f32) as usize).min(BINS - 1)] += 1;
            }
            rec.log_static(
                format!("campaign/{controller}/margin"),
                &BarChart::new(counts).with_color(*color),
            )?;
            for (c, column) in self.columns.iter().enumerate() {
                let points: Vec<[f32; 2]> = self
                    .runs
                    .values()
                    .filter_map(|(values, m)| m[k].map(|m| [unit(values[c], ranges[c]), 1.0 - unit(m, (lo, hi))]))
                    .collect();
                rec.log_static(
                    format!("campaign/{controller}/against/{column}"),
                    &Points2D::new(points).with_colors([*color]).with_radii([0.006]),
                )?;
            }
        }
        rec.flush_blocking()?;
        // Dropping the stream writes the file's footer.
        drop(rec);
        pending.commit()?;
        Ok(())
    }

    fn blueprint(&self, (lo, hi): (f64, f64), ranges: &[(f64, f64)]) -> Blueprint {
        let columns = self.controllers.iter().map(|(controller, _)| {
            let histogram = BarChartView::new(format!(
                "{controller}: runs by least margin, {BINS} bins from {lo:.4} to {hi:.4}"
            ))
            .with_origin(format!("/campaign/{controller}/margin"));
            let scatters = self.columns.iter().zip(ranges).map(|(column, (a, b))| {
                ContainerLike::from(
                    Spatial2DView::new(format!(
                        "{controller}: margin {lo:.4}…{hi:.4} (up) against {column} {a:.4}…{b:.4} (right)"
                    ))
                    .with_origin(format!("/campaign/{controller}/against/{column}")),
                )
            });
            ContainerLike::from(Vertical::new([
                ContainerLike::from(histogram),
                Tabs::new(scatters).into(),
            ]))
        });
        Blueprint::new(Horizontal::new(columns)).with_auto_views(false)
    }
}

/// The least and greatest of `values`.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
}
