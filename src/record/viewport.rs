//! A viewer layout, written as Rerun's own blueprint archetypes. rerun 0.36's `rerun::blueprint`
//! builders set no view property from Rust (a plot's legend, the 3D eye), so this writes the same
//! archetypes the SDK writes, and those properties beside them.

use rerun::blueprint::components::{
    AutoLayout, AutoViews, ColumnShare, ContainerKind, GridColumns, IncludedContent, PanelState, QueryExpression,
    RootContainer, RowShare, TimelineName, ViewClass,
};
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, PanelBlueprint, TimePanelBlueprint, ViewBlueprint, ViewContents, ViewportBlueprint,
};
use rerun::external::uuid::Uuid;
use rerun::{Archetype, AsComponents, RecordingStream, RecordingStreamBuilder, SerializedComponentBatch};

/// What writing the blueprint can fail with.
type RecordResult<T> = Result<T, rerun::RecordingStreamError>;

/// One view: its class (`TimeSeries`, `3D`, …), title, origin and properties.
pub struct View {
    id: Uuid,
    class: &'static str,
    name: String,
    origin: String,
    properties: Vec<(&'static str, Vec<SerializedComponentBatch>)>,
}

impl View {
    fn new(class: &'static str, name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self {
            id: Uuid::new_v4(),
            class,
            name: name.into(),
            origin: origin.into(),
            properties: Vec::new(),
        }
    }

    pub fn time_series(name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::new("TimeSeries", name, origin)
    }

    pub fn spatial_3d(name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::new("3D", name, origin)
    }

    pub fn spatial_2d(name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::new("2D", name, origin)
    }

    pub fn text_log(name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::new("TextLog", name, origin)
    }

    pub fn bar_chart(name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::new("BarChart", name, origin)
    }

    /// A property of the view (a `PlotLegend`, an `EyeControls3D`, …), stored where the viewer
    /// looks for it: under the view, by the archetype's short name.
    pub fn with<A: Archetype + AsComponents>(mut self, property: &A) -> Self {
        self.properties
            .push((A::name().short_name(), property.as_serialized_batches()));
        self
    }

    fn path(&self) -> String {
        format!("view/{}", self.id)
    }

    fn log(&self, rec: &RecordingStream) -> RecordResult<()> {
        let path = self.path();
        let contents = ViewContents::new([QueryExpression("$origin/**".into())]);
        rec.log(format!("{path}/ViewContents"), &contents)?;
        let view = ViewBlueprint::new(ViewClass(self.class.into()))
            .with_display_name(self.name.as_str())
            .with_space_origin(self.origin.as_str());
        rec.log(path.as_str(), &view)?;
        for (name, batches) in &self.properties {
            rec.log_serialized_batches(format!("{path}/{name}"), false, batches.iter().cloned())?;
        }
        Ok(())
    }
}

/// A container of views and containers.
pub struct Container {
    id: Uuid,
    kind: ContainerKind,
    name: Option<String>,
    children: Vec<Node>,
    shares: Option<Vec<f32>>,
    columns: Option<u32>,
}

/// What a container holds.
pub enum Node {
    View(View),
    Container(Container),
}

impl From<View> for Node {
    fn from(view: View) -> Self {
        Node::View(view)
    }
}

impl From<Container> for Node {
    fn from(container: Container) -> Self {
        Node::Container(container)
    }
}

impl Node {
    fn path(&self) -> String {
        match self {
            Node::View(view) => view.path(),
            Node::Container(container) => format!("container/{}", container.id),
        }
    }

    fn log(&self, rec: &RecordingStream) -> RecordResult<()> {
        match self {
            Node::View(view) => view.log(rec),
            Node::Container(container) => container.log(rec),
        }
    }
}

impl Container {
    fn new(kind: ContainerKind, children: impl IntoIterator<Item = Node>) -> Self {
        Self {
            id: Uuid::new_v4(),
            kind,
            name: None,
            children: children.into_iter().collect(),
            shares: None,
            columns: None,
        }
    }

    pub fn horizontal(children: impl IntoIterator<Item = Node>) -> Self {
        Self::new(ContainerKind::Horizontal, children)
    }

    pub fn vertical(children: impl IntoIterator<Item = Node>) -> Self {
        Self::new(ContainerKind::Vertical, children)
    }

    pub fn grid(children: impl IntoIterator<Item = Node>) -> Self {
        Self::new(ContainerKind::Grid, children)
    }

    pub fn tabs(children: impl IntoIterator<Item = Node>) -> Self {
        Self::new(ContainerKind::Tabs, children)
    }

    /// The tab's title, when this is a tab.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// How the width (horizontal) or height (vertical) is shared among the children.
    pub fn with_shares(mut self, shares: impl Into<Vec<f32>>) -> Self {
        self.shares = Some(shares.into());
        self
    }

    /// A grid's number of columns (else the viewer picks one for the space it has).
    pub fn with_columns(mut self, columns: u32) -> Self {
        self.columns = Some(columns);
        self
    }

    fn log(&self, rec: &RecordingStream) -> RecordResult<()> {
        for child in &self.children {
            child.log(rec)?;
        }
        let mut container = ContainerBlueprint::new(self.kind)
            .with_contents(self.children.iter().map(|c| IncludedContent(c.path().into())));
        if let Some(name) = &self.name {
            container = container.with_display_name(name.as_str());
        }
        if let Some(shares) = &self.shares {
            container = match self.kind {
                ContainerKind::Vertical => container.with_row_shares(shares.iter().map(|&s| RowShare(s.into()))),
                _ => container.with_col_shares(shares.iter().map(|&s| ColumnShare(s.into()))),
            };
        }
        if let Some(columns) = self.columns {
            container = container.with_grid_columns(GridColumns(columns.into()));
        }
        rec.log(format!("container/{}", self.id), &container)
    }
}

/// Send `root` to `rec` as its active blueprint, with the side panels and the time panel
/// collapsed (the time panel on `timeline`, if given), so that the views have the whole window.
pub fn send(
    rec: &RecordingStream,
    application: &'static str,
    root: Container,
    timeline: Option<&str>,
) -> RecordResult<()> {
    let (blueprint, storage) = RecordingStreamBuilder::new(application)
        .recording_id(Uuid::new_v4().to_string())
        .blueprint()
        .memory()?;
    blueprint.set_time_sequence("blueprint", 0);
    root.log(&blueprint)?;
    let viewport = ViewportBlueprint::new()
        .with_root_container(RootContainer(root.id.into()))
        .with_auto_layout(AutoLayout(false.into()))
        .with_auto_views(AutoViews(false.into()));
    blueprint.log("viewport", &viewport)?;
    for panel in ["blueprint_panel", "selection_panel"] {
        blueprint.log(panel, &PanelBlueprint::new().with_state(PanelState::Collapsed))?;
    }
    let mut time_panel = TimePanelBlueprint::new().with_state(PanelState::Collapsed);
    if let Some(timeline) = timeline {
        time_panel = time_panel.with_timeline(TimelineName(timeline.into()));
    }
    blueprint.log("time_panel", &time_panel)?;
    // Taking the messages flushes the stream first.
    let messages: Vec<LogMsg> = storage.take();
    if let Some(first) = messages.first() {
        let command = BlueprintActivationCommand {
            blueprint_id: first.store_id().clone(),
            make_active: true,
            make_default: true,
        };
        rec.send_blueprint(messages, command);
    }
    Ok(())
}
