//! The default layout as the viewer reads it, from the blueprint a recording carries: the 3D view
//! and the outputs first, then one tab per topic that some controller records, no plot legend
//! (legends covered the data), titles short enough for their plot, one unit per quantity.

use std::collections::BTreeMap;
use std::path::Path;

use rerun::dataframe::external::arrow::array::{Array, AsArray};
use rerun::dataframe::external::arrow::datatypes::UInt8Type;
use rerun::dataframe::{
    ChunkStoreConfig, EntityPath, QueryEngine, QueryExpression, StorageEngine, ViewContentsSelector,
};

use crate::common::{quadviz, run_ok};

/// `ContainerKind::Tabs` as stored.
const TABS: u8 = 1;

/// The longest title that fits a plot a third of a 1600-pixel window wide (the narrowest).
const LONGEST_TITLE: usize = 60;

/// The blueprint store of a recording.
struct Blueprint {
    engine: QueryEngine<StorageEngine>,
}

impl Blueprint {
    fn of_scenario(file: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let rrd = dir.path().join("run.rrd");
        let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file);
        run_ok(quadviz().arg(&scenario).arg("--save").arg(&rrd).arg("-q"));
        Self::open(&rrd)
    }

    fn open(path: &Path) -> Self {
        let engines = QueryEngine::from_rrd_filepath(&ChunkStoreConfig::DEFAULT, path).expect("the .rrd decodes");
        let engine = engines
            .into_iter()
            .find_map(|(id, engine)| id.is_blueprint().then_some(engine))
            .expect("the .rrd holds a blueprint");
        Self { engine }
    }

    fn entities(&self) -> Vec<String> {
        self.engine
            .iter_entity_paths_sorted(&rerun::dataframe::EntityPathFilter::all())
            .map(|p| p.to_string())
            .collect()
    }

    /// The values of `entity`'s `component` (e.g. `ViewBlueprint:display_name`), decoded.
    fn values<T>(&self, entity: &str, component: &str, decode: impl Fn(&dyn Array) -> Vec<T>) -> Vec<T> {
        let query = QueryExpression {
            view_contents: Some(ViewContentsSelector(BTreeMap::from([(EntityPath::from(entity), None)]))),
            filtered_index: Some("blueprint".into()),
            ..Default::default()
        };
        let mut handle = self.engine.query(query);
        let schema = handle.selected_contents().to_vec();
        let Some(index) = schema.iter().position(|(_, c)| c.display_name().ends_with(component)) else {
            return Vec::new();
        };
        let mut values = Vec::new();
        while let Some(row) = handle.next_row() {
            let lists = row[index].as_list::<i32>();
            for i in (0..lists.len()).filter(|&i| !lists.is_null(i)) {
                values.extend(decode(lists.value(i).as_ref()));
            }
        }
        values
    }

    fn strings(&self, entity: &str, component: &str) -> Vec<String> {
        self.values(entity, component, |a| {
            let strings = a.as_string::<i32>();
            (0..strings.len()).map(|i| strings.value(i).to_owned()).collect()
        })
    }

    /// (class, title) of every view, and whether its legend is shown (None: not set).
    fn views(&self) -> Vec<(String, String, Option<bool>)> {
        let entities = self.entities();
        entities
            .iter()
            .filter(|e| e.starts_with("/view/") && e.matches('/').count() == 2)
            .map(|view| {
                let class = self.strings(view, "class_identifier").concat();
                let title = self.strings(view, "display_name").concat();
                let legend = self
                    .values(&format!("{view}/PlotLegend"), "PlotLegend:visible", |a| {
                        let b = a.as_boolean();
                        (0..b.len()).map(|i| b.value(i)).collect()
                    })
                    .first()
                    .copied();
                (class, title, legend)
            })
            .collect()
    }

    /// The titles of the Tabs containers' children that are containers (the topics).
    fn tab_names(&self) -> Vec<String> {
        let containers: Vec<String> = self
            .entities()
            .into_iter()
            .filter(|e| e.starts_with("/container/"))
            .collect();
        let mut names = Vec::new();
        for container in &containers {
            let kind = self.values(container, "container_kind", |a| {
                a.as_primitive::<UInt8Type>().values().to_vec()
            });
            if kind == [TABS] {
                for child in self.strings(container, "ContainerBlueprint:contents") {
                    names.extend(self.strings(&format!("/{child}"), "ContainerBlueprint:display_name"));
                }
            }
        }
        names
    }
}

fn titles(views: &[(String, String, Option<bool>)]) -> Vec<&str> {
    views.iter().map(|(_, title, _)| title.as_str()).collect()
}

/// Every time series has its legend off, and every title fits.
fn assert_plots_are_readable(views: &[(String, String, Option<bool>)]) {
    for (class, title, legend) in views {
        if class == "TimeSeries" {
            assert_eq!(*legend, Some(false), "{title}: its legend is not turned off");
        }
        assert!(
            title.chars().count() <= LONGEST_TITLE,
            "{title}: {} characters",
            title.chars().count()
        );
    }
}

#[test]
fn the_papers_layout_has_the_scene_and_outputs_then_a_tab_per_topic_and_no_legend() {
    let blueprint = Blueprint::of_scenario("paper.toml");
    let views = blueprint.views();
    assert_plots_are_readable(&views);
    let titles = titles(&views);
    assert!(titles.contains(&"3D (NED: z down)"), "{titles:?}");
    assert!(
        titles.contains(&"roll (rad): y_d (gold) ± h_b (grey), ±h_c (red)"),
        "{titles:?}"
    );
    // SMC's V = σ²/2 and SMC-BLF's V = |σ| + ½ ln(…) are two functions, each in its own unit.
    assert!(
        titles.contains(&"roll: V (rad/s)² for SMC; rad/s for SMC-BLF"),
        "{titles:?}"
    );
    assert!(titles.contains(&"altitude: σ (m/s)"), "{titles:?}");
    assert_eq!(
        blueprint.tab_names(),
        ["σ (sigma)", "V (lyapunov)", "inputs U", "rotors Ω"],
        "no safety filter, no position loop: no tab for them"
    );
}

#[test]
fn the_safety_filter_lesson_has_a_tab_for_h_and_the_integrators() {
    let blueprint = Blueprint::of_scenario("safety_filter.toml");
    let views = blueprint.views();
    assert_plots_are_readable(&views);
    assert!(titles(&views).contains(&"roll: V (rad/s)²"), "{:?}", titles(&views));
    assert_eq!(
        blueprint.tab_names(),
        [
            "∫η1 (integral)",
            "σ (sigma)",
            "V (lyapunov)",
            "safety filter h",
            "inputs U",
            "rotors Ω"
        ]
    );
}

#[test]
fn the_figure_eight_tracks_its_position_first_and_draws_its_crazyflies_larger_than_life() {
    let blueprint = Blueprint::of_scenario("figure-eight.toml");
    let views = blueprint.views();
    assert_plots_are_readable(&views);
    let titles = titles(&views);
    assert!(
        titles
            .iter()
            .any(|t| t.starts_with("3D (NED: z down), airframes drawn ×")),
        "{titles:?}"
    );
    assert!(
        titles.contains(&"roll (rad): each vehicle's y_d (pale), ±h_c (red)"),
        "{titles:?}"
    );
    assert!(!titles.iter().any(|t| t.contains("drift")), "{titles:?}");
    assert_eq!(blueprint.tab_names()[0], "position x, y, z");
}
