//! Wheel-rail contact (physics.md section 3): the Hertz ellipse, Kalker's coefficients, the
//! tangential force laws (linear, saturated, Shen-Hedrick-Elkins, FASTSIM), flange and groove
//! contact, and the kinematics that turn a wheel's pose and twist into creepages and forces in
//! the ground frame.
//!
//! Model data (materials, wheel geometry, flange parameters, tables) is immutable and lives in
//! [`WheelRailModel`]; one evaluation ([`evaluate_wheel`]) returns a [`WheelContact`] by value and
//! allocates nothing. See `docs/contact.md` for the models, choices and defaults.

pub(crate) mod creep;
pub(crate) mod fastsim;
pub mod flange;
pub(crate) mod gap_bound;
pub(crate) mod hertz;
pub(crate) mod kalker;
pub mod kinematics;
pub(crate) mod tread_geometry;
mod wheel;

pub use creep::{ContactPatch, CreepForces, CreepModel, Creepage, SaturatedForces};
pub use fastsim::{FastsimSettings, TractionBound};
pub use flange::{FlangeContact, FlangeParameters};
pub(crate) use flange::{FlangeFace, GrooveParameters};
pub use hertz::{ContactEllipse, HertzMethod};
pub use kalker::KalkerCoefficients;
pub use kinematics::{ContactFrame, TreadKinematics, WheelState};
pub use wheel::{
    ForceAtPoint, TreadContact, TreadShape, WheelContact, WheelGeometry, WheelRailModel, WheelSide,
    evaluate_wheel, tread_forces, tread_patch,
};

use std::fmt;

/// Steel (physics.md 5.3): Young's modulus (Pa).
pub const STEEL_YOUNG_MODULUS: f64 = 2.1e11;
/// Steel (physics.md 5.3): Poisson's ratio.
pub const STEEL_POISSON_RATIO: f64 = 0.3;
/// Tread friction coefficient f, dry rail (physics.md 5.3; reference/typical_parameters.csv).
pub const TREAD_FRICTION: f64 = 0.3;

/// Elastic constants of a body (isotropic, linear).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// E (Pa).
    pub(crate) young_modulus: f64,
    /// nu.
    pub(crate) poisson_ratio: f64,
}

impl Material {
    pub fn new(young_modulus: f64, poisson_ratio: f64) -> Result<Self, ContactError> {
        if !(young_modulus.is_finite() && young_modulus > 0.0) {
            return Err(ContactError::InvalidInput(format!(
                "Young's modulus must be positive, got {young_modulus} Pa"
            )));
        }
        if !(poisson_ratio.is_finite() && (0.0..0.5).contains(&poisson_ratio)) {
            return Err(ContactError::InvalidInput(format!(
                "Poisson's ratio must lie in [0, 0.5), got {poisson_ratio}"
            )));
        }
        Ok(Material {
            young_modulus,
            poisson_ratio,
        })
    }

    /// Steel with the project's defaults (physics.md 5.3: E = 2.1e11 Pa, nu = 0.3).
    pub(crate) fn steel() -> Self {
        Material {
            young_modulus: STEEL_YOUNG_MODULUS,
            poisson_ratio: STEEL_POISSON_RATIO,
        }
    }

    /// G = E / (2 (1 + nu)); for the defaults 8.08e10 Pa (physics.md 5.3 rounds to 8.1e10). It is
    /// computed, not a separate constant, so E, nu and G cannot disagree.
    pub(crate) fn shear_modulus(&self) -> f64 {
        self.young_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// (1 - nu^2) / E, this body's share of 1/E* in Hertz's formulas.
    pub(crate) fn compliance(&self) -> f64 {
        (1.0 - self.poisson_ratio * self.poisson_ratio) / self.young_modulus
    }
}

/// Why a contact evaluation failed. Never a panic: bad numbers come back as values.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactError {
    /// An input outside its physical range (negative load, zero radius, NaN).
    InvalidInput(String),
    /// A tabulated quantity requested outside its table (Kalker's a/b or nu, Hertz's theta).
    OutOfTable(String),
}

impl fmt::Display for ContactError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            ContactError::InvalidInput(m) => write!(f, "invalid contact input: {m}"),
            ContactError::OutOfTable(m) => write!(f, "outside the table: {m}"),
        }
    }
}

impl std::error::Error for ContactError {}

#[cfg(test)]
mod tests {
    use super::*;

    /// physics.md 5.3 by hand: G = E / (2 (1 + nu)) = 2.1e11 / 2.6 = 8.0769e10 Pa (the spec
    /// rounds to 8.1e10), and Hertz's share (1 - nu^2) / E = 0.91 / 2.1e11.
    #[test]
    fn steel_constants_by_hand() {
        let steel = Material::steel();
        assert!((steel.shear_modulus() - 80_769_230_769.230_77).abs() < 1e-3);
        assert!((steel.compliance() - 0.91 / 2.1e11).abs() < 1e-27);
        assert_eq!(Material::new(2.1e11, 0.3), Ok(steel));
    }

    /// Bad constants are errors that name the value.
    #[test]
    fn bad_material_is_an_error_naming_the_value() {
        for (e, nu, shown) in [
            (-1.0, 0.3, "-1 Pa"),
            (2.1e11, 0.5, "0.5"),
            (f64::NAN, 0.3, "NaN"),
        ] {
            let message = Material::new(e, nu).unwrap_err().to_string();
            assert!(message.starts_with("invalid contact input: "), "{message}");
            assert!(message.contains(shown), "{message}");
        }
        let table = ContactError::OutOfTable("a/b = 11".into()).to_string();
        assert_eq!(table, "outside the table: a/b = 11");
    }

    /// The embedded copies must equal the shared reference. CI has it beside the repository, a
    /// developer's machine at the same relative place; a copy of the tree elsewhere (a mutation
    /// testing run) names it with `TRAM_SHARED_REFERENCE`. Missing is a failure, not a skip.
    #[test]
    fn embedded_tables_match_shared_reference() {
        let shared = std::env::var("TRAM_SHARED_REFERENCE").unwrap_or_else(|_| {
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/reference/").to_string()
        });
        for (name, embedded) in [
            (
                "kalker_coefficients.csv",
                include_str!("data/kalker_coefficients.csv"),
            ),
            (
                "hertz_coefficients.csv",
                include_str!("data/hertz_coefficients.csv"),
            ),
        ] {
            let path = std::path::Path::new(&shared).join(name);
            let reference = std::fs::read_to_string(&path).unwrap_or_else(|e| {
                panic!(
                    "{} not readable ({e}); set TRAM_SHARED_REFERENCE to shared/reference",
                    path.display()
                )
            });
            assert_eq!(reference, embedded, "{name} differs from shared/reference");
        }
    }
}
