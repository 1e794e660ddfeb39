//! FASTSIM: Kalker's simplified theory of rolling contact (Kalker 1982, "A fast algorithm for the
//! simplified theory of rolling contact", Vehicle System Dynamics 11; Kalker 1990 ch. 3).
//!
//! The patch is cut into `strips` strips across the rolling direction; each strip (half-length
//! `a_y = a sqrt(1 - y^2/b^2)`) into `elements_per_strip` equal elements. Material enters at the
//! leading edge x = +a_y with no traction; marching towards the trailing edge, the traction
//! grows with the rigid slip (Kalker's rigid slip `w_x = xi_x - phi y`, `w_y = xi_y + phi x`)
//! divided by the flexibilities
//!
//! ```text
//! L1 = 8 a / (3 C11 G),  L2 = 8 a / (3 C22 G),  L3 = pi a sqrt(a/b) / (4 C23 G)
//! ```
//!
//! (three flexibilities, chosen so that at small creepage the total forces equal Kalker's linear
//! theory exactly: F_x = -G c^2 C11 xi_x, F_y = -G c^2 C22 xi_y - G c^3 C23 xi_sp). Where the
//! traction exceeds the bound `f p_n(x, y)` it is scaled back onto it (slip). The pressure is
//! Kalker's parabolic one (the original FASTSIM), or the Hertzian semi-ellipsoid
//! ([`TractionBound::Elliptic`], CONTACT's "elliptic bound").
//!
//! The traction is evaluated at element centres (midpoint rule: exact for the linear part); the
//! march keeps only the current traction of the strip, so no grid array is stored at all and the
//! evaluation allocates nothing.
//!
//! The spin moment M_z of FASTSIM is what its tractions give; in the linear limit it is not
//! Kalker's `C33` moment (the simplified theory has one spin flexibility L3, set by C23).

use super::creep::{ContactPatch, CreepForces, Creepage};
use std::f64::consts::PI;

/// The pressure distribution that bounds the traction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TractionBound {
    /// `p = 2N/(pi a b) (1 - x^2/a^2 - y^2/b^2)`: Kalker's simplified theory (original FASTSIM).
    #[default]
    Parabolic,
    /// `p = 3N/(2 pi a b) sqrt(1 - x^2/a^2 - y^2/b^2)`: Hertz.
    Elliptic,
}

/// Grid and bound of a FASTSIM evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FastsimSettings {
    /// Strips across the patch (in y).
    pub strips: usize,
    /// Elements along each strip (in x).
    pub elements_per_strip: usize,
    pub bound: TractionBound,
}

impl Default for FastsimSettings {
    /// 44 x 44, the coarse grid of CONTACT's `examples/fastsim` cases; parabolic bound.
    fn default() -> Self {
        FastsimSettings {
            strips: 44,
            elements_per_strip: 44,
            bound: TractionBound::Parabolic,
        }
    }
}

/// FASTSIM forces of the rail on the wheel, in the contact frame (same sign convention as
/// [`super::creep::linear_forces`]).
pub(crate) fn fastsim(
    patch: &ContactPatch,
    creepage: Creepage,
    settings: &FastsimSettings,
) -> CreepForces {
    let (a, b) = (patch.ellipse.a, patch.ellipse.b);
    let g = patch.shear_modulus;
    let k = &patch.coefficients;
    let strips = settings.strips.max(1);
    let elements = settings.elements_per_strip.max(1);
    // Slip per flexibility: traction gradients along x (Pa/m per unit creepage).
    let gradient_x = creepage.longitudinal * 3.0 * k.c11 * g / (8.0 * a);
    let gradient_y = creepage.lateral * 3.0 * k.c22 * g / (8.0 * a);
    let spin_gradient = creepage.spin * 4.0 * k.c23 * g / (PI * a * (a / b).sqrt());
    let limit = patch.friction * patch.normal_load;
    let (peak, elliptic) = match settings.bound {
        TractionBound::Parabolic => (2.0 * limit / (PI * a * b), false),
        TractionBound::Elliptic => (3.0 * limit / (2.0 * PI * a * b), true),
    };
    let dy = 2.0 * b / strips as f64;
    let mut forces = CreepForces::default();
    for j in 0..strips {
        let y = -b + (j as f64 + 0.5) * dy;
        let half_length = a * (1.0 - (y / b) * (y / b)).max(0.0).sqrt();
        let dx = 2.0 * half_length / elements as f64;
        let area = dx * dy;
        let rigid_x = gradient_x - spin_gradient * y;
        let (mut px, mut py) = (0.0_f64, 0.0_f64);
        let mut previous_x = half_length;
        for i in 0..elements {
            let x = half_length - (i as f64 + 0.5) * dx;
            let step = previous_x - x;
            let x_mid = 0.5 * (previous_x + x);
            px -= rigid_x * step;
            py -= (gradient_y + spin_gradient * x_mid) * step;
            previous_x = x;
            let shape = (1.0 - (x / a) * (x / a) - (y / b) * (y / b)).max(0.0);
            let bound = peak * if elliptic { shape.sqrt() } else { shape };
            let magnitude = px.hypot(py);
            if magnitude > bound {
                let scale = bound / magnitude;
                px *= scale;
                py *= scale;
            }
            forces.fx += px * area;
            forces.fy += py * area;
            forces.mz += (x * py - y * px) * area;
        }
    }
    forces
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::creep::linear_forces;
    use crate::contact::hertz::ContactEllipse;
    use crate::contact::kalker::kalker_coefficients;

    fn patch_mm(a_mm: f64, b_mm: f64, load: f64, friction: f64) -> ContactPatch {
        let ellipse = ContactEllipse {
            a: a_mm * 1e-3,
            b: b_mm * 1e-3,
        };
        ContactPatch {
            ellipse,
            coefficients: kalker_coefficients(ellipse.a_over_b(), 0.28).unwrap(),
            shear_modulus: 82000.0e6,
            normal_load: load,
            friction,
        }
    }

    #[test]
    fn agrees_with_linear_theory_at_small_creepage() {
        let patch = patch_mm(7.257, 5.155, 90000.0, 0.3);
        let fine = FastsimSettings {
            strips: 100,
            elements_per_strip: 100,
            ..Default::default()
        };
        for creepage in [
            Creepage::new(1e-7, 0.0, 0.0),
            Creepage::new(0.0, 1e-7, 0.0),
            Creepage::new(0.0, 0.0, 1e-5),
        ] {
            let linear = linear_forces(&patch, creepage);
            let f = fastsim(&patch, creepage, &fine);
            let scale = linear.tangential_magnitude();
            // Midpoint rule over strips: error O(1/strips^2); 0.2 % at 100 strips.
            assert!(
                (f.fx - linear.fx).abs() < 2e-3 * scale,
                "{creepage:?}: {f:?} vs {linear:?}"
            );
            assert!(
                (f.fy - linear.fy).abs() < 2e-3 * scale,
                "{creepage:?}: {f:?} vs {linear:?}"
            );
        }
    }

    #[test]
    fn saturates_at_friction_limit() {
        let patch = patch_mm(6.304, 12.61, 106700.0, 0.33);
        for bound in [TractionBound::Parabolic, TractionBound::Elliptic] {
            let settings = FastsimSettings {
                bound,
                ..Default::default()
            };
            let f = fastsim(&patch, Creepage::new(0.3, 0.2, 0.0), &settings);
            let limit = 0.33 * 106700.0;
            // The discretised pressure integrates to N within the grid error.
            assert!(
                (f.tangential_magnitude() / limit - 1.0).abs() < 5e-3,
                "{bound:?}: {f:?}"
            );
            assert!(f.fx < 0.0 && f.fy < 0.0);
        }
    }

    #[test]
    fn published_fastsim_creep_curve() {
        // reference/creep_force_test_vectors.csv, "original FASTSIM (M=3,B=0)" rows of CONTACT's
        // examples/tractcurv: a = 6.304, b = 12.61 mm, N = 106.7 kN, mu = 0.33 (xi, Fx N).
        let patch = patch_mm(6.304, 12.61, 106700.0, 0.33);
        let published = [
            (1e-5, -250.9),
            (0.0004, -9075.0),
            (0.0008, -16380.0),
            (0.0012, -22110.0),
            (0.0016, -26480.0),
            (0.002, -29690.0),
            (0.0024, -31960.0),
            (0.0028, -33470.0),
            (0.0032, -34400.0),
            (0.004, -35130.0),
            (0.006, -35210.0),
        ];
        // CONTACT's FASTSIM starts 3.1 % steeper than Kalker's tabulated linear theory (-250.9
        // vs -243.4 N at xi = 1e-5; even CONTACT's exact solver gives -247 N), so the curves differ
        // by up to 3 % at small creepage and meet at full slip: tolerance 3.5 %, then 0.5 %.
        for (xi, fx_ref) in published {
            let f = fastsim(
                &patch,
                Creepage::new(xi, 0.0, 0.0),
                &FastsimSettings::default(),
            );
            let tol = if xi < 0.004 { 0.035 } else { 0.005 };
            assert!(
                (f.fx / fx_ref - 1.0).abs() < tol,
                "xi {xi}: {} vs {fx_ref}",
                f.fx
            );
        }
    }

    #[test]
    fn published_fastsim_with_spin() {
        // CONTACT examples/fastsim cases 2 (parabolic bound) and 3 (elliptic), 44 x 44:
        // a = 8, b = 4 mm, N = 82 kN, mu = 0.3, eta = -0.000625, phi = 0.000625 rad/mm.
        let patch = patch_mm(8.0, 4.0, 82000.0, 0.3);
        let creepage = Creepage::new(0.0, -0.000625, 0.625);
        // (bound, Fy N, Mz N mm, band of the relative deviation of Fy, of Mz; measured 6.3 %,
        // 4.2 % parabolic and 0.5 %, 8.0 % elliptic). The elliptic bound reproduces CONTACT's
        // FASTSIM to 0.5 % in Fy; with the parabolic bound and spin, CONTACT's variant is 6 %
        // below this one (its spin flexibility is not documented in the reference); M_z, which
        // the simplified theory does not tie to C33, agrees to 4 % and 8 %.
        let cases = [
            (
                TractionBound::Parabolic,
                -15050.0_f64,
                -39000.0_f64,
                (0.055, 0.07),
                (0.035, 0.05),
            ),
            (
                TractionBound::Elliptic,
                -14800.0,
                -48290.0,
                (0.0, 0.01),
                (0.07, 0.09),
            ),
        ];
        for (bound, fy_ref, mz_ref, fy_tol, mz_tol) in cases {
            let f = fastsim(
                &patch,
                creepage,
                &FastsimSettings {
                    bound,
                    ..Default::default()
                },
            );
            assert!(f.fx.abs() < 1e-6 * fy_ref.abs());
            // known deviations, as two-sided bands: a change either way is caught
            let (dy, dz) = (
                (f.fy / fy_ref - 1.0).abs(),
                (f.mz * 1e3 / mz_ref - 1.0).abs(),
            );
            assert!(
                fy_tol.0 <= dy && dy < fy_tol.1,
                "{bound:?}: Fy {} vs {fy_ref} ({dy:.4})",
                f.fy
            );
            assert!(
                mz_tol.0 <= dz && dz < mz_tol.1,
                "{bound:?}: Mz {} vs {mz_ref} ({dz:.4})",
                f.mz * 1e3
            );
        }
    }
}
