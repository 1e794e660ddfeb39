//! Tangential tread forces from the creepages: Kalker's linear theory and its saturation
//! (physics.md 3.2).
//!
//! Sign convention (Kalker): the creepages are those of the wheel relative to the rail, the
//! forces are those of the rail on the wheel, so they oppose the creepage:
//!
//! ```text
//! F_x = -c^2 G C11 xi_x
//! F_y = -c^2 G C22 xi_y - c^3 G C23 xi_sp
//! M_z = -c^3 G C32 xi_y - c^4 G C33 xi_sp,   C32 = -C23,   c = sqrt(a b)
//! ```
//!
//! (c^3 in the spin moment's lateral term: the study's c^2 is dimensionally wrong.)

use super::hertz::ContactEllipse;
use super::kalker::KalkerCoefficients;

/// Creepages of the wheel relative to the rail (physics.md 3.1): longitudinal and lateral
/// (dimensionless) and spin (1/m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Creepage {
    pub longitudinal: f64,
    pub lateral: f64,
    pub spin: f64,
}

impl Creepage {
    pub fn new(longitudinal: f64, lateral: f64, spin: f64) -> Self {
        Creepage {
            longitudinal,
            lateral,
            spin,
        }
    }
}

/// Tangential forces (N) and spin moment (N m) of the rail on the wheel, in the contact frame
/// (x rolling direction, y lateral, z the contact normal).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CreepForces {
    pub fx: f64,
    pub fy: f64,
    pub mz: f64,
}

impl CreepForces {
    pub(crate) fn tangential_magnitude(&self) -> f64 {
        self.fx.hypot(self.fy)
    }
}

/// Which tangential model to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CreepModel {
    /// Kalker's linear theory, unbounded.
    Linear,
    /// White et al. (1978) / Garg and Dukkipati (1984) saturation with the angle rule.
    #[default]
    Saturated,
    /// Shen, Hedrick and Elkins (1983): both components scaled by F_R / F_R'.
    ShenHedrickElkins,
    /// Kalker's simplified theory (FASTSIM) on a grid over the ellipse.
    Fastsim,
}

impl CreepModel {
    #[cfg(test)]
    /// Every law, for tests and comparisons that run them all.
    pub(crate) const ALL: [CreepModel; 4] = [
        CreepModel::Linear,
        CreepModel::Saturated,
        CreepModel::ShenHedrickElkins,
        CreepModel::Fastsim,
    ];
}

/// Everything the force laws need besides the creepage: the ellipse, the coefficients, the
/// shear modulus, the normal load and the friction coefficient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPatch {
    pub ellipse: ContactEllipse,
    pub coefficients: KalkerCoefficients,
    /// G (Pa).
    pub(crate) shear_modulus: f64,
    /// N (N), positive.
    pub(crate) normal_load: f64,
    /// f, the tread friction coefficient.
    pub(crate) friction: f64,
}

/// Result of a saturated law: the forces and the saturation measure `u = F_R' / (f N)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SaturatedForces {
    pub(crate) forces: CreepForces,
    /// Linear resultant over the friction limit, u = F_R' / (f N).
    pub(crate) u: f64,
    /// F_R / F_R', the factor that scales the linear resultant (1 at u = 0).
    pub(crate) reduction: f64,
}

/// Kalker's linear theory (Kalker 1967, 1990; physics.md 3.2).
pub(crate) fn linear_forces(patch: &ContactPatch, creepage: Creepage) -> CreepForces {
    let c = patch.ellipse.c();
    let g = patch.shear_modulus;
    let KalkerCoefficients { c11, c22, c23, c33 } = patch.coefficients;
    let c2g = c * c * g;
    let c3g = c2g * c;
    CreepForces {
        fx: -c2g * c11 * creepage.longitudinal,
        fy: -c2g * c22 * creepage.lateral - c3g * c23 * creepage.spin,
        // -c^3 G C32 xi_y with C32 = -C23.
        mz: c3g * c23 * creepage.lateral - c3g * c * c33 * creepage.spin,
    }
}

/// The saturation curve of White et al. / Garg and Dukkipati: `F_R / (f N)` as a function of
/// `u = F_R' / (f N)`: `u - u^2/3 + u^3/27 = 1 - (1 - u/3)^3` for `u <= 3`, 1 beyond. Its value
/// and slope are continuous at u = 3 (slope 0 there), and it never exceeds 1.
pub(crate) fn saturation_ratio(u: f64) -> f64 {
    if u >= 3.0 {
        1.0
    } else {
        u - u * u / 3.0 + u * u * u / 27.0
    }
}

/// `F_R / F_R'` as a function of u: `1 - u/3 + u^2/27` (exactly 1 at u = 0, the linear limit),
/// `1/u` beyond u = 3.
fn reduction_factor(u: f64) -> f64 {
    if u >= 3.0 {
        1.0 / u
    } else {
        1.0 - u / 3.0 + u * u / 27.0
    }
}

/// u = F_R' / (f N) of the linear forces (infinite without friction or load).
pub(crate) fn saturation_measure(patch: &ContactPatch, linear: &CreepForces) -> f64 {
    let limit = patch.friction * patch.normal_load;
    if limit > 0.0 {
        linear.tangential_magnitude() / limit
    } else {
        f64::INFINITY
    }
}

/// Shen-Hedrick-Elkins (1983): both tangential components scaled by `F_R / F_R'`, the spin
/// moment scaled by the same factor (so that it stays bounded at large spin; the same choice
/// as the reference's `she_Mz` column).
pub(crate) fn shen_hedrick_elkins(patch: &ContactPatch, creepage: Creepage) -> SaturatedForces {
    let linear = linear_forces(patch, creepage);
    let u = saturation_measure(patch, &linear);
    let reduction = if u.is_finite() {
        reduction_factor(u)
    } else {
        0.0
    };
    SaturatedForces {
        forces: CreepForces {
            fx: linear.fx * reduction,
            fy: linear.fy * reduction,
            mz: linear.mz * reduction,
        },
        u,
        reduction,
    }
}

/// White et al. (1978) in the form of Garg and Dukkipati (1984), physics.md 3.2: magnitude
/// `F_R = f N (u - u^2/3 + u^3/27)` (`f N` for u > 3) and direction theta (`F_x = F_R sin theta`,
/// `F_y = F_R cos theta`) going linearly in u from theta_1 (the linear-theory force) at u = 0 to
/// theta_2 at u = 3, constant beyond.
///
/// theta_2: the study's "direction of the creepage" `atan2(xi_x, xi_y)` points along the slip;
/// the force opposes it, so the force angle used is `atan2(-xi_x, -xi_y_eq)`. The spin enters as
/// the lateral creepage that gives the same linear lateral force,
/// `xi_y_eq = xi_y + c (C23 / C22) xi_sp`, so that theta_2 stays defined (and continuous) for
/// pure spin; with no spin this is exactly the study's rule. The angle is interpolated along the
/// shorter arc between theta_1 and theta_2 (they lie in the same quadrant), so the force opposes
/// the slip in all four quadrants. At u = 0 (no creepage) the forces are zero.
///
/// The spin moment is scaled by `F_R / F_R'` (the same factor as the resultant), a choice: the
/// study keeps it linear, which is unbounded at large spin.
pub(crate) fn white_garg_dukkipati(patch: &ContactPatch, creepage: Creepage) -> SaturatedForces {
    let linear = linear_forces(patch, creepage);
    let u = saturation_measure(patch, &linear);
    if !u.is_finite() {
        return SaturatedForces {
            forces: CreepForces::default(),
            u,
            reduction: 0.0,
        };
    }
    // (at u = 0 the general path gives zero forces and keeps the linear spin moment, which
    // F_x = F_y = 0 does not rule out)
    let resultant = patch.friction * patch.normal_load * saturation_ratio(u);
    let reduction = reduction_factor(u);
    let theta_linear = linear.fx.atan2(linear.fy);
    let k = &patch.coefficients;
    let lateral_equivalent = creepage.lateral + patch.ellipse.c() * (k.c23 / k.c22) * creepage.spin;
    let theta_full_slip = (-creepage.longitudinal).atan2(-lateral_equivalent);
    // The two angles lie in the same quadrant: F_x = -c^2 G C11 xi_x has the sign of -xi_x, and
    // F_y = -c^2 G C22 xi_y_eq that of -xi_y_eq (the spin folding makes them proportional), with
    // the same signed zeros. So the difference is below pi/2 and needs no unwrapping: the
    // straight interpolation is the shorter arc, in every quadrant.
    let delta = theta_full_slip - theta_linear;
    let theta = theta_linear + (u / 3.0).min(1.0) * delta;
    let (sin, cos) = model_api::trig::sin_cos(theta);
    SaturatedForces {
        forces: CreepForces {
            fx: resultant * sin,
            fy: resultant * cos,
            mz: linear.mz * reduction,
        },
        u,
        reduction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::kalker::kalker_coefficients;
    use proptest::prelude::*;

    /// A patch in SI units from the CONTACT-unit rows of creep_force_test_vectors.csv
    /// (a, b mm; N; G N/mm^2).
    fn patch_mm(
        a_mm: f64,
        b_mm: f64,
        load: f64,
        g_mm: f64,
        nu: f64,
        friction: f64,
    ) -> ContactPatch {
        let ellipse = ContactEllipse {
            a: a_mm * 1e-3,
            b: b_mm * 1e-3,
        };
        ContactPatch {
            ellipse,
            coefficients: kalker_coefficients(ellipse.a_over_b(), nu).unwrap(),
            shear_modulus: g_mm * 1e6,
            normal_load: load,
            friction,
        }
    }

    /// Creepages from CONTACT units (spin rad/mm -> rad/m).
    fn creep_mm(xi: f64, eta: f64, phi_per_mm: f64) -> Creepage {
        Creepage::new(xi, eta, phi_per_mm * 1e3)
    }

    struct Vector {
        a: f64,
        b: f64,
        n: f64,
        mu: f64,
        xi: f64,
        eta: f64,
        phi: f64,
        she: [f64; 3],
        lin: [f64; 3],
    }

    /// Rows of reference/creep_force_test_vectors.csv (distinct inputs; she_* and lin_* columns,
    /// Mz in N mm). G = 82000 N/mm^2, nu = 0.28 throughout.
    fn vectors() -> Vec<Vector> {
        let row = |a, b, n, mu, xi, eta, phi, she: [f64; 3], lin: [f64; 3]| Vector {
            a,
            b,
            n,
            mu,
            xi,
            eta,
            phi,
            she,
            lin,
        };
        vec![
            row(
                8.0,
                4.0,
                82000.0,
                0.3,
                0.0,
                -0.000625,
                0.000625,
                [0.0, -13082.0, -52804.0],
                [0.0, -16493.0, -66573.0],
            ),
            row(
                4.25,
                7.0,
                42080.0,
                0.3,
                0.001,
                0.0,
                0.0004,
                [-6925.6, -4143.7, -36164.0],
                [-9365.0, -5603.2, -48902.0],
            ),
            row(
                6.304,
                12.61,
                106700.0,
                0.33,
                1e-5,
                0.0,
                0.0,
                [-242.8, 0.0, 0.0],
                [-243.36, 0.0, 0.0],
            ),
            row(
                6.304,
                12.61,
                106700.0,
                0.33,
                0.0004,
                0.0,
                0.0,
                [-8865.0, 0.0, 0.0],
                [-9734.5, 0.0, 0.0],
            ),
            row(
                6.304,
                12.61,
                106700.0,
                0.33,
                0.0016,
                0.0,
                0.0,
                [-26348.0, 0.0, 0.0],
                [-38938.0, 0.0, 0.0],
            ),
            row(
                6.304,
                12.61,
                106700.0,
                0.33,
                0.0028,
                0.0,
                0.0,
                [-33637.0, 0.0, 0.0],
                [-68142.0, 0.0, 0.0],
            ),
            row(
                6.304,
                12.61,
                106700.0,
                0.33,
                0.004,
                0.0,
                0.0,
                [-35194.0, 0.0, 0.0],
                [-97345.0, 0.0, 0.0],
            ),
            row(
                6.304,
                12.61,
                106700.0,
                0.33,
                0.1,
                0.0,
                0.0,
                [-35211.0, 0.0, 0.0],
                [-2.4336e6, 0.0, 0.0],
            ),
            row(
                7.257,
                5.155,
                90000.0,
                0.3,
                0.002,
                0.003,
                0.0001,
                [-14212.0, -21366.0, 49565.0],
                [-28380.0, -42666.0, 98974.0],
            ),
            row(
                7.257,
                5.155,
                90000.0,
                0.3,
                0.03,
                0.02,
                0.001,
                [-22152.0, -15437.0, 32423.0],
                [-4.257e5, -2.9666e5, 6.2309e5],
            ),
            row(
                7.257,
                5.155,
                45000.0,
                0.3,
                0.003,
                0.002,
                0.0001,
                [-11076.0, -7718.5, 16211.0],
                [-42570.0, -29666.0, 62309.0],
            ),
        ]
    }

    /// Compare with 5 printed significant digits (plus an absolute floor for printed zeros).
    fn assert_close(got: f64, expected: f64, what: &str) {
        let tol = 2e-4 * expected.abs() + 0.05;
        assert!((got - expected).abs() <= tol, "{what}: {got} vs {expected}");
    }

    #[test]
    fn linear_forces_match_reference_vectors() {
        for v in vectors() {
            let patch = patch_mm(v.a, v.b, v.n, 82000.0, 0.28, v.mu);
            let f = linear_forces(&patch, creep_mm(v.xi, v.eta, v.phi));
            assert_close(f.fx, v.lin[0], "lin Fx");
            assert_close(f.fy, v.lin[1], "lin Fy");
            assert_close(f.mz * 1e3, v.lin[2], "lin Mz (N mm)");
        }
    }

    #[test]
    fn shen_hedrick_elkins_matches_reference_vectors() {
        for v in vectors() {
            let patch = patch_mm(v.a, v.b, v.n, 82000.0, 0.28, v.mu);
            let f = shen_hedrick_elkins(&patch, creep_mm(v.xi, v.eta, v.phi)).forces;
            assert_close(f.fx, v.she[0], "she Fx");
            assert_close(f.fy, v.she[1], "she Fy");
            assert_close(f.mz * 1e3, v.she[2], "she Mz (N mm)");
        }
    }

    #[test]
    fn saturated_full_slip_and_small_creepage_match_contact() {
        // Published CONTACT exact results (tractcurv, mu = 0.33, N = 106.7 kN): the saturated
        // model is an approximation, expected to agree in the linear limit and at full slip.
        let patch = patch_mm(6.304, 12.61, 106700.0, 82000.0, 0.28, 0.33);
        let small = white_garg_dukkipati(&patch, Creepage::new(1e-5, 0.0, 0.0)).forces;
        assert!((small.fx / -247.0 - 1.0).abs() < 0.02, "{}", small.fx); // CONTACT -247 N
        let full = white_garg_dukkipati(&patch, Creepage::new(0.01, 0.0, 0.0)).forces;
        assert!((full.fx / -35210.0 - 1.0).abs() < 1e-3, "{}", full.fx); // CONTACT -35210 N
    }

    #[test]
    fn saturation_continuous_at_u_equal_3() {
        let below = saturation_ratio(3.0 - 1e-9);
        let above = saturation_ratio(3.0 + 1e-9);
        assert!((below - 1.0).abs() < 1e-12 && above == 1.0);
        // Slope 1 - 2u/3 + u^2/9 vanishes at 3 as well.
        let slope = (saturation_ratio(3.0) - saturation_ratio(3.0 - 1e-4)) / 1e-4;
        assert!(slope.abs() < 1e-4);
        // Force direction continuous across u = 3 as well.
        let patch = patch_mm(7.257, 5.155, 90000.0, 82000.0, 0.28, 0.3);
        let direction = Creepage::new(0.002, 0.003, 0.0);
        let u_of = |s: f64| {
            white_garg_dukkipati(
                &patch,
                Creepage::new(direction.longitudinal * s, direction.lateral * s, 0.0),
            )
        };
        let u1 = u_of(1.0).u;
        let (lo, hi) = (u_of(3.0 / u1 * (1.0 - 1e-9)), u_of(3.0 / u1 * (1.0 + 1e-9)));
        assert!(
            (lo.forces.fx - hi.forces.fx).abs() < 1e-3
                && (lo.forces.fy - hi.forces.fy).abs() < 1e-3
        );
    }

    #[test]
    fn force_opposes_creepage_in_all_quadrants() {
        let patch = patch_mm(7.257, 5.155, 90000.0, 82000.0, 0.28, 0.3);
        for scale in [1e-5, 1e-3, 1e-2, 0.1] {
            for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
                let creepage = Creepage::new(sx * scale, 0.7 * sy * scale, 0.0);
                for f in [
                    white_garg_dukkipati(&patch, creepage),
                    shen_hedrick_elkins(&patch, creepage),
                ] {
                    assert!(
                        f.forces.fx * sx < 0.0 && f.forces.fy * sy < 0.0,
                        "{creepage:?}: {f:?}"
                    );
                }
                // At full slip the force is along -creepage exactly.
                if scale >= 0.1 {
                    let f = white_garg_dukkipati(&patch, creepage).forces;
                    let cross = f.fx * creepage.lateral - f.fy * creepage.longitudinal;
                    assert!(cross.abs() < 1e-9 * f.tangential_magnitude() * scale);
                }
            }
        }
    }

    /// A patch with round numbers (a = 6 mm, b = 4 mm, G = 8e10 Pa, C11..C33 = 4, 3.5, 1.5, 1,
    /// N = 50 kN, f = 0.3), so that the reference values below are a hand calculation.
    fn round_patch() -> ContactPatch {
        ContactPatch {
            ellipse: ContactEllipse { a: 6e-3, b: 4e-3 },
            coefficients: KalkerCoefficients {
                c11: 4.0,
                c22: 3.5,
                c23: 1.5,
                c33: 1.0,
            },
            shear_modulus: 8e10,
            normal_load: 50e3,
            friction: 0.3,
        }
    }

    /// Reference values of the saturated law (physics.md 3.2) between u = 0 and u = 3 and
    /// beyond, computed separately (double precision, from the formulas of physics.md 3.2 and
    /// the spin folding of docs/contact.md) for `round_patch`: c^2 G = 1.92e6 N,
    /// c^3 G = 9405.99 N m, f N = 15 kN.
    /// - (1e-3, 2e-3, 0): linear (-7680, -13440) N, u = 1.03197, F_R = 10765.29 N, theta_1 =
    ///   atan2(F_x, F_y) = -2.622447, theta_2 = atan2(-xi_x, -xi_y) = -2.677945, theta =
    ///   theta_1 + (u/3)(theta_2 - theta_1) = -2.641537. (u/3)^2 would give F_x = -5279.6 N,
    ///   sqrt(u/3) -5034.1 N: the angle rule is seen to 2 %.
    /// - (3e-3, -4e-3, 1/m): u = 1.75618, M_z = -102.516 N m linear, scaled by
    ///   F_R/F_R' = 1 - u/3 + u^2/27 to -54.2142 N m.
    /// - (5e-3, 2e-3, 3/m): u = 4.514 > 3, full slip along -(xi_x, xi_y + c (C23/C22) xi_sp) =
    ///   -(5e-3, 8.2985e-3): theta = -2.599333; without the spin folded in it would be
    ///   atan2(-5, -2) = -1.951.
    #[test]
    fn saturated_law_matches_hand_values_between_and_beyond_u_3() {
        let patch = round_patch();
        let cases = [
            (
                (1e-3, 2e-3, 0.0),
                1.0319689917822146,
                [-5161.678191369054, -9447.149013877866],
            ),
            (
                (3e-3, -4e-3, 1.0),
                1.7561808120339417,
                [-11945.809073383834, 7167.212070815209],
            ),
            (
                (5e-3, 2e-3, 3.0),
                4.5139480981913955,
                [-7741.087380528256, -12848.17365103018],
            ),
        ];
        let moments = [19.624385924033156, -54.21417292486708, -24.37375790989274];
        for ((creepage, u, [fx, fy]), mz) in cases.into_iter().zip(moments) {
            let s = white_garg_dukkipati(&patch, Creepage::new(creepage.0, creepage.1, creepage.2));
            let close = |got: f64, expected: f64| (got - expected).abs() <= 1e-9 * expected.abs();
            assert!(close(s.u, u), "{creepage:?}: u {} vs {u}", s.u);
            assert!(
                close(s.forces.fx, fx),
                "{creepage:?}: F_x {} vs {fx}",
                s.forces.fx
            );
            assert!(
                close(s.forces.fy, fy),
                "{creepage:?}: F_y {} vs {fy}",
                s.forces.fy
            );
            assert!(
                close(s.forces.mz, mz),
                "{creepage:?}: M_z {} vs {mz}",
                s.forces.mz
            );
        }
    }

    /// Without friction there is no tangential force: u is infinite (the saturated limit), also
    /// at zero creepage, and both saturated laws give zero forces.
    #[test]
    fn zero_friction_gives_no_tangential_force() {
        let patch = ContactPatch {
            friction: 0.0,
            ..round_patch()
        };
        for creepage in [Creepage::default(), Creepage::new(1e-3, -2e-3, 0.5)] {
            for s in [
                white_garg_dukkipati(&patch, creepage),
                shen_hedrick_elkins(&patch, creepage),
            ] {
                assert_eq!(s.u, f64::INFINITY, "{creepage:?}");
                assert_eq!(s.forces, CreepForces::default(), "{creepage:?}");
            }
        }
    }

    proptest! {
        #[test]
        fn saturated_force_bounded_by_friction(
            xi in -0.2f64..0.2, eta in -0.2f64..0.2, spin in -20.0f64..20.0,
            load in 1.0f64..2e5, friction in 0.05f64..0.6, a_over_b in 0.2f64..5.0,
        ) {
            let b = 4e-3;
            let ellipse = ContactEllipse { a: a_over_b * b, b };
            let patch = ContactPatch {
                ellipse, coefficients: kalker_coefficients(a_over_b, 0.3).unwrap(),
                shear_modulus: 8.1e10, normal_load: load, friction,
            };
            let creepage = Creepage::new(xi, eta, spin);
            let limit = friction * load * (1.0 + 1e-12);
            for f in [white_garg_dukkipati(&patch, creepage), shen_hedrick_elkins(&patch, creepage)] {
                prop_assert!(f.forces.tangential_magnitude() <= limit);
            }
        }

        #[test]
        fn saturated_force_is_odd(
            xi in -0.05f64..0.05, eta in -0.05f64..0.05, spin in -5.0f64..5.0,
        ) {
            let patch = patch_mm(7.257, 5.155, 90000.0, 82000.0, 0.28, 0.3);
            let plus = white_garg_dukkipati(&patch, Creepage::new(xi, eta, spin)).forces;
            let minus = white_garg_dukkipati(&patch, Creepage::new(-xi, -eta, -spin)).forces;
            let scale = 1e-9 * (1.0 + plus.tangential_magnitude());
            prop_assert!((plus.fx + minus.fx).abs() <= scale);
            prop_assert!((plus.fy + minus.fy).abs() <= scale);
            prop_assert!((plus.mz + minus.mz).abs() <= 1e-9 * (1.0 + plus.mz.abs()));
        }
    }
}
