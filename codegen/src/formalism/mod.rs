//! The multibody formalism, generic over the scalar type (numeric `f64` or symbolic `Sym`).
pub mod constraints;
pub mod dynamics;
pub mod energy;
pub mod forces;
pub mod kinematics;
pub mod mechanism;
pub mod real;
pub mod spatial;
pub mod sensors;

pub use dynamics::JointValues;
pub use mechanism::Mechanism;
pub use real::Real;
