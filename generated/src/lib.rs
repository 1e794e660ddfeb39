//! The generated equations of every model in `model-spec/models/`, produced at build time by
//! `build.rs` (edit a model file and rebuild: it is regenerated). Each model is a module with
//! one type implementing `model_api::Dynamics` and `model_api::GeneratedModel`.
use model_api::Dynamics;

/// Makes one compiled-in model.
pub type Constructor = fn() -> Box<dyn Dynamics + Send + Sync>;

include!(concat!(env!("OUT_DIR"), "/models.rs"));

/// A compiled-in model by name.
pub fn by_name(name: &str) -> Option<Box<dyn Dynamics + Send + Sync>> {
    MODELS.iter().find(|m| m.0 == name).map(|m| (m.2)())
}

/// The spec file a compiled-in model was generated from.
pub fn spec_path(name: &str) -> Option<&'static str> {
    MODELS.iter().find(|m| m.0 == name).map(|m| m.1)
}

/// Names of the compiled-in models, sorted.
pub fn names() -> Vec<&'static str> {
    MODELS.iter().map(|m| m.0).collect()
}
