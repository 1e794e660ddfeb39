//! The spec language of multibody models.
pub mod model;
pub use model::*;
