//! Sending a blueprint together with view properties the Rust builder has no method for
//! (a time series' `TimeAxis` and `VisibleTimeRanges`). They go into the blueprint's own
//! store at `view/<view id>/<ArchetypeName>`, where the Python SDK's
//! `TimeSeriesView(axis_x=…, time_ranges=…)` logs them, before the blueprint is activated.

use rerun::blueprint::{Blueprint, BlueprintActivation, ContainerLike};
use rerun::log::LogMsg;
use rerun::{
    Archetype, AsComponents, EntityPath, RecordingStream, RecordingStreamBuilder, SerializedComponentBatch,
};

/// The timeline the viewer reads a blueprint store on (the SDK logs its blueprints at 0).
const BLUEPRINT_TIMELINE: &str = "blueprint";

/// Property archetypes of views, by the view's blueprint path.
#[derive(Default)]
pub struct ViewProperties {
    entries: Vec<(EntityPath, Vec<SerializedComponentBatch>)>,
}

impl ViewProperties {
    /// Gives the view at `view` (see [`view_path`]) the property `archetype`.
    pub fn add<A: Archetype + AsComponents>(&mut self, view: &EntityPath, archetype: &A) {
        let path = view.join(&EntityPath::from_single_string(A::name().short_name()));
        self.entries.push((path, archetype.as_serialized_batches()));
    }

    /// The blueprint paths the properties are logged at, in order.
    pub fn paths(&self) -> impl Iterator<Item = &EntityPath> {
        self.entries.iter().map(|(path, _)| path)
    }
}

/// Why a blueprint could not be sent.
#[derive(Debug, thiserror::Error)]
pub enum BlueprintError {
    #[error("{0}")]
    Sdk(#[from] rerun::RecordingStreamError),
    #[error("the blueprint produced no blueprint store")]
    NoStore,
}

/// The blueprint path of a view (a container has none of the properties sent here).
pub fn view_path(item: &ContainerLike) -> Option<EntityPath> {
    match item {
        ContainerLike::View(view) => Some(view.blueprint_path()),
        _ => None,
    }
}

/// Sends `blueprint` and `properties` to `rec` as one blueprint, activated once all of it is
/// there. The builder's messages are captured in memory first: that is the only way to learn
/// the id of the store it creates, which the properties must share.
pub fn send(
    rec: &RecordingStream,
    blueprint: &Blueprint,
    properties: &ViewProperties,
    activation: BlueprintActivation,
) -> Result<(), BlueprintError> {
    let application_id =
        rec.store_info().map_or_else(|| "descent".into(), |info| info.application_id().clone());
    let (capture, captured) = RecordingStreamBuilder::new(application_id).send_properties(false).memory()?;
    blueprint.send(&capture, activation)?;
    let mut messages = Vec::new();
    let mut activate = None;
    for message in captured.take() {
        match message {
            LogMsg::BlueprintActivationCommand(command) => activate = Some(command),
            message if message.store_id().kind() == rerun::StoreKind::Blueprint => messages.push(message),
            // The capturing stream's own recording.
            _ => {}
        }
    }
    let activate = activate.ok_or(BlueprintError::NoStore)?;
    messages.extend(property_messages(&activate.blueprint_id, properties)?);
    rec.send_blueprint(messages, activate);
    Ok(())
}

/// The properties as chunks of the blueprint store `store`.
fn property_messages(
    store: &rerun::StoreId,
    properties: &ViewProperties,
) -> Result<Vec<LogMsg>, BlueprintError> {
    let (stream, storage) = RecordingStreamBuilder::from_store_id(store).send_properties(false).memory()?;
    stream.set_time_sequence(BLUEPRINT_TIMELINE, 0);
    for (path, batches) in &properties.entries {
        stream.log_serialized_batches(path.clone(), false, batches.iter().cloned())?;
    }
    // The store's info is in the captured blueprint already; only its data is added.
    Ok(storage.take().into_iter().filter(|m| matches!(m, LogMsg::ArrowMsg(..))).collect())
}
