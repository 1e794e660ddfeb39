//! The multibody formalism, generic over the scalar type (numeric `f64` or symbolic `Sym`).
pub mod articulated;
pub mod constraints;
pub mod dynamics;
pub mod energy;
pub mod forces;
pub mod kinematics;
pub mod mechanism;
pub mod real;
pub mod sensors;
pub mod spatial;

pub use dynamics::JointValues;
pub use mechanism::Mechanism;
pub use real::Real;
