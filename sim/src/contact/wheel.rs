//! One wheel's full contact evaluation: tread kinematics, Hertz, Kalker coefficients, the chosen
//! tangential law, flange and groove. Model data in, a [`WheelContact`] value out, no allocation.

use super::creep::{self, ContactPatch, CreepForces, CreepModel, Creepage};
use super::fastsim::{FastsimSettings, fastsim};
use super::flange::{
    FlangeContact, FlangeFace, FlangeParameters, GrooveParameters, flange_contact_near,
};
use super::hertz::{ContactEllipse, HertzMethod, RelativeCurvature, contact_ellipse};
use super::kalker::{KalkerCoefficients, kalker_coefficients};
use super::kinematics::{TreadKinematics, WheelState, tread_kinematics};
use super::{ContactError, Material, TREAD_FRICTION};
use crate::track::Track;
use nalgebra::Vector3;

pub use crate::track::Side as WheelSide;

/// What the tread-contact laws need that does not change during a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelRailModel {
    /// Wheel and rail steel (the same for both).
    pub material: Material,
    /// Tread friction coefficient f.
    pub tread_friction: f64,
    pub creep_model: CreepModel,
    pub hertz_method: HertzMethod,
    pub fastsim: FastsimSettings,
}

impl Default for WheelRailModel {
    /// physics.md 5.3: steel, f = 0.3, the saturated law; exact Hertz; FASTSIM 44 x 44 parabolic.
    fn default() -> Self {
        WheelRailModel {
            material: Material::steel(),
            tread_friction: TREAD_FRICTION,
            creep_model: CreepModel::Saturated,
            hertz_method: HertzMethod::Exact,
            fastsim: FastsimSettings::default(),
        }
    }
}

/// A wheel: cylindrical tread, its rail, its flange (and groove, on a grooved rail).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelGeometry {
    /// r0 (m).
    pub rolling_radius: f64,
    pub(crate) side: WheelSide,
    pub(crate) flange: FlangeParameters,
    /// `None` on a rail without a groove.
    pub(crate) groove: Option<GrooveParameters>,
}

impl WheelGeometry {
    /// A study wheel (physics.md 5.2) of the given radius on a grooved rail.
    pub fn study(rolling_radius: f64, side: WheelSide) -> Self {
        WheelGeometry {
            rolling_radius,
            side,
            flange: FlangeParameters::default(),
            groove: Some(GrooveParameters::default()),
        }
    }
}

/// A force and a moment of the rail on the wheel, applied at a point, ground frame: the runtime
/// maps them to generalised forces with the point's Jacobians (`J_v^T F + J_w^T M`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceAtPoint {
    pub(crate) point: Vector3<f64>,
    pub(crate) force: Vector3<f64>,
    pub(crate) moment: Vector3<f64>,
}

/// The tread contact's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreadContact {
    pub(crate) kinematics: TreadKinematics,
    /// The normal load the evaluation was given (N): the contact constraint's multiplier.
    pub(crate) normal_load: f64,
    /// `normal_load <= 0`: the rail would have to pull the wheel down to keep the contact. The
    /// tread carries no forces (`ellipse` is `None`, `forces` and `applied` are zero); the wheel
    /// is unloading or lifting, an event for the vehicle code (release the contact constraint,
    /// or stop and report), not an error.
    pub(crate) unloaded: bool,
    /// `None` when unloaded.
    pub(crate) ellipse: Option<ContactEllipse>,
    pub(crate) coefficients: Option<KalkerCoefficients>,
    /// Tangential forces and spin moment in the contact frame.
    pub(crate) forces: CreepForces,
    /// u = F_R' / (f N) of the linear forces (0 when unloaded).
    pub(crate) u: f64,
    /// The tangential force and spin moment at the contact point, ground frame (the normal force
    /// is the constraint's reaction and is not included).
    pub(crate) applied: ForceAtPoint,
}

/// Everything one evaluation gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelContact {
    pub(crate) tread: TreadContact,
    pub flange: FlangeContact,
    pub(crate) groove: Option<FlangeContact>,
}

impl WheelContact {
    #[cfg(test)]
    /// Tread (tangential + spin), flange and groove loads, ready for `J^T F`; the groove entry is
    /// zero when the rail has no groove.
    pub(crate) fn applied_loads(&self) -> [ForceAtPoint; 3] {
        let at = |c: &FlangeContact| ForceAtPoint {
            point: c.point,
            force: c.force,
            moment: Vector3::zeros(),
        };
        [
            self.tread.applied,
            at(&self.flange),
            self.groove.as_ref().map(at).unwrap_or_default(),
        ]
    }
}

/// The tangential law chosen in `model`, for a patch and a creepage; returns the forces and u.
pub fn tread_forces(
    model: &WheelRailModel,
    patch: &ContactPatch,
    creepage: Creepage,
) -> (CreepForces, f64) {
    match model.creep_model {
        CreepModel::Linear => {
            let f = creep::linear_forces(patch, creepage);
            (f, creep::saturation_measure(patch, &f))
        }
        CreepModel::Saturated => {
            let s = creep::white_garg_dukkipati(patch, creepage);
            (s.forces, s.u)
        }
        CreepModel::ShenHedrickElkins => {
            let s = creep::shen_hedrick_elkins(patch, creepage);
            (s.forces, s.u)
        }
        CreepModel::Fastsim => {
            let linear = creep::linear_forces(patch, creepage);
            (
                fastsim(patch, creepage, &model.fastsim),
                creep::saturation_measure(patch, &linear),
            )
        }
    }
}

/// Build the Hertz/Kalker patch of a cylindrical tread on a circular rail head.
pub fn tread_patch(
    model: &WheelRailModel,
    wheel_radius: f64,
    rail_head_radius: f64,
    normal_load: f64,
) -> Result<ContactPatch, ContactError> {
    if !(wheel_radius.is_finite()
        && wheel_radius > 0.0
        && rail_head_radius.is_finite()
        && rail_head_radius > 0.0)
    {
        return Err(ContactError::InvalidInput(format!(
            "radii must be positive: wheel {wheel_radius} m, rail head {rail_head_radius} m"
        )));
    }
    let curvature = RelativeCurvature::cylindrical_tread(wheel_radius, rail_head_radius);
    let ellipse = contact_ellipse(normal_load, curvature, &model.material, model.hertz_method)?;
    let coefficients = kalker_coefficients(ellipse.a_over_b(), model.material.poisson_ratio)?;
    Ok(ContactPatch {
        ellipse,
        coefficients,
        shear_modulus: model.material.shear_modulus(),
        normal_load,
        friction: model.tread_friction,
    })
}

/// The tread's contact patch at unit load, built once per wheel. For a cylindrical tread on a
/// circular rail head the Hertz shape (m, n, so a/b) and with it the Kalker coefficients depend
/// on the radii and the material only; the semi-axes scale as N^(1/3) (Hertz 1895). So the
/// exact elliptic-integral solve, most of the cost of a wheel evaluation, is done once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreadShape {
    unit_load: ContactPatch,
}

impl TreadShape {
    pub fn new(
        model: &WheelRailModel,
        geometry: &WheelGeometry,
        track: &Track,
    ) -> Result<Self, ContactError> {
        let unit_load = tread_patch(
            model,
            geometry.rolling_radius,
            track.rail_profile.head_radius,
            1.0,
        )?;
        Ok(TreadShape { unit_load })
    }
    /// The patch under `normal_load` (N, > 0).
    pub(crate) fn patch(&self, normal_load: f64) -> ContactPatch {
        let (scale, e) = (normal_load.cbrt(), self.unit_load.ellipse);
        let ellipse = ContactEllipse {
            a: e.a * scale,
            b: e.b * scale,
        };
        ContactPatch {
            ellipse,
            normal_load,
            ..self.unit_load
        }
    }
}

/// Evaluate one wheel: `normal_load` is the tread's normal force (N, the constraint multiplier
/// of the contact; <= 0 means no load and no tread forces, reported as
/// [`TreadContact::unloaded`]). `shape` is this wheel's [`TreadShape`] (for this model, geometry
/// and track). The flange and groove contacts follow from the wheel's pose alone (a wheel lifted
/// past its flange height has none: [`FlangeContact::flange_above_rail`]).
pub fn evaluate_wheel(
    model: &WheelRailModel,
    geometry: &WheelGeometry,
    shape: &TreadShape,
    track: &Track,
    wheel: &WheelState,
    normal_load: f64,
) -> Result<WheelContact, ContactError> {
    if !normal_load.is_finite() {
        return Err(ContactError::InvalidInput(format!(
            "normal load must be finite, got {normal_load}"
        )));
    }
    let kinematics = tread_kinematics(wheel, geometry.rolling_radius, track, geometry.side);
    let mut tread = TreadContact {
        kinematics,
        normal_load,
        unloaded: normal_load <= 0.0,
        ellipse: None,
        coefficients: None,
        forces: CreepForces::default(),
        u: 0.0,
        applied: ForceAtPoint {
            point: kinematics.frame.point,
            ..Default::default()
        },
    };
    if !tread.unloaded {
        let patch = shape.patch(normal_load);
        let (forces, u) = tread_forces(model, &patch, kinematics.creepage);
        let frame = &kinematics.frame;
        tread.ellipse = Some(patch.ellipse);
        tread.coefficients = Some(patch.coefficients);
        tread.forces = forces;
        tread.u = u;
        tread.applied.force = forces.fx * frame.longitudinal + forces.fy * frame.lateral;
        tread.applied.moment = forces.mz * frame.normal;
    }
    let default_groove = GrooveParameters::default();
    let groove_parameters = geometry.groove.as_ref().unwrap_or(&default_groove);
    let s = kinematics.s; // the tread contact's arc length: millimetres from the wheel's
    let flange = flange_contact_near(
        wheel,
        s,
        geometry.rolling_radius,
        track,
        geometry.side,
        FlangeFace::Gauge,
        &geometry.flange,
        groove_parameters,
    );
    let groove = geometry.groove.map(|g| {
        flange_contact_near(
            wheel,
            s,
            geometry.rolling_radius,
            track,
            geometry.side,
            FlangeFace::Groove,
            &geometry.flange,
            &g,
        )
    });
    Ok(WheelContact {
        tread,
        flange,
        groove,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::kinematics::tests::wheel_on_rail;

    #[test]
    fn full_evaluation_in_the_curve() {
        let track = Track::study();
        let s = 40.0;
        let frame = track.frame(s);
        // A right (outer) wheel sliding 0.014 m/s forward and 0.021 m/s left: xi = (2e-3, 3e-3).
        let slip = 0.014 * frame.tangent + 0.021 * frame.lateral;
        let wheel = wheel_on_rail(
            &track,
            WheelSide::Right,
            s,
            0.32,
            0.0,
            7.0,
            slip,
            Vector3::zeros(),
        );
        let geometry = WheelGeometry::study(0.32, WheelSide::Right);
        for creep_model in CreepModel::ALL {
            let model = WheelRailModel {
                creep_model,
                ..Default::default()
            };
            let c = evaluate_wheel(
                &model,
                &geometry,
                &TreadShape::new(&model, &geometry, &track).unwrap(),
                &track,
                &wheel,
                30e3,
            )
            .unwrap();
            // Tread: Hertz ellipse of the 0.64 m wheel on the 0.2 m head at 30 kN
            // (reference/hertz_worked_examples.csv, COMPUTED row: a = 4.2758, b = 3.1267 mm).
            let e = c.tread.ellipse.unwrap();
            assert!((e.a / 4.2758e-3 - 1.0).abs() < 1e-4 && (e.b / 3.1267e-3 - 1.0).abs() < 1e-4);
            // Force opposes the slip, lies in the tangent plane; bounded by f N except linear.
            let f = c.tread.applied.force;
            assert!(f.dot(&slip) < 0.0 && f.dot(&c.tread.kinematics.frame.normal).abs() < 1e-9);
            if creep_model != CreepModel::Linear {
                assert!(f.norm() <= 0.3 * 30e3 * (1.0 + 1e-3));
            }
            // Centred wheel: no flange or groove force.
            assert_eq!(c.flange.normal_force, 0.0);
            assert_eq!(c.groove.unwrap().normal_force, 0.0);
        }
        // Unloaded wheel: no tread forces, no error.
        let c = evaluate_wheel(
            &WheelRailModel::default(),
            &geometry,
            &TreadShape::new(&WheelRailModel::default(), &geometry, &track).unwrap(),
            &track,
            &wheel,
            0.0,
        )
        .unwrap();
        assert!(c.tread.ellipse.is_none() && c.tread.applied.force == Vector3::zeros());
    }

    /// The right (outer) 0.64 m wheel rolling at 7 m/s on its rail in the 50 m arc, with an
    /// extra angular velocity.
    fn outer_wheel(track: &Track, extra_omega: Vector3<f64>) -> WheelState {
        wheel_on_rail(
            track,
            WheelSide::Right,
            40.0,
            0.32,
            0.0,
            7.0,
            Vector3::zeros(),
            extra_omega,
        )
    }

    fn evaluate(model: &WheelRailModel, wheel: &WheelState, load: f64) -> WheelContact {
        let (track, geometry) = (Track::study(), WheelGeometry::study(0.32, WheelSide::Right));
        let shape = TreadShape::new(model, &geometry, &track).unwrap();
        evaluate_wheel(model, &geometry, &shape, &track, wheel, load).unwrap()
    }

    /// A tread multiplier <= 0 is reported, with the load given, and carries no forces; a
    /// positive one is not reported; a NaN is an error.
    #[test]
    fn non_positive_load_is_reported_as_unloaded() {
        let (model, track) = (WheelRailModel::default(), Track::study());
        let w = outer_wheel(&track, Vector3::new(0.0, 0.0, 0.35));
        for (load, unloaded) in [(-500.0, true), (0.0, true), (1e-3, false), (30e3, false)] {
            let c = evaluate(&model, &w, load);
            assert_eq!(c.tread.unloaded, unloaded, "load {load}");
            assert_eq!(c.tread.normal_load, load);
            assert_eq!(c.tread.ellipse.is_none(), unloaded);
            let applied = c.tread.applied;
            assert_eq!(applied.force == Vector3::zeros(), unloaded, "load {load}");
            assert_eq!(applied.moment == Vector3::zeros(), unloaded, "load {load}");
        }
        let geometry = WheelGeometry::study(0.32, WheelSide::Right);
        let shape = TreadShape::new(&model, &geometry, &track).unwrap();
        assert!(evaluate_wheel(&model, &geometry, &shape, &track, &w, f64::NAN).is_err());
    }

    /// The spin moment acts on the wheel against its spin about the contact normal. Pure spin
    /// (the rolling wheel turning at 0.35 rad/s about the vertical, which adds no slip at the
    /// crown): xi_sp = 0.35 / sqrt(7^2 + 0.1^2) 1/m, and linear theory gives
    /// M_z = -c^4 G C33 xi_sp with c^2 = a b of the 30 kN ellipse (hertz_worked_examples.csv:
    /// 4.2758 x 3.1267 mm), applied about the normal (here vertical).
    #[test]
    fn spin_moment_acts_against_the_spin() {
        let model = WheelRailModel {
            creep_model: CreepModel::Linear,
            ..Default::default()
        };
        let track = Track::study();
        let c = evaluate(
            &model,
            &outer_wheel(&track, Vector3::new(0.0, 0.0, 0.35)),
            30e3,
        );
        let spin = 0.35 / 7.0_f64.hypot(0.1);
        let c2 = 4.2758e-3 * 3.1267e-3;
        let shear = Material::steel().shear_modulus();
        let c33 = c.tread.coefficients.unwrap().c33;
        let expected = -c2 * c2 * shear * c33 * spin;
        let moment = c.tread.applied.moment;
        assert!(expected < 0.0);
        assert!(
            (moment - Vector3::new(0.0, 0.0, expected)).norm() < 2e-4 * expected.abs(),
            "{moment} vs {expected} N m about z"
        );
    }

    /// A wheel in flange contact lifted by 30 mm (past its 20 mm flange) and unloaded: every
    /// load is zero and both events are reported.
    #[test]
    fn lifted_wheel_has_no_loads() {
        let track = Track::study();
        let frame = track.frame(40.0);
        let mut w = outer_wheel(&track, Vector3::zeros());
        w.position += -0.004 * frame.lateral + 0.030 * frame.up;
        let c = evaluate(&WheelRailModel::default(), &w, -200.0);
        assert!(c.tread.unloaded && c.flange.flange_above_rail());
        assert!(c.flange.gap < 0.0, "laterally the flange would penetrate");
        for load in c.applied_loads() {
            assert_eq!(
                (load.force, load.moment),
                (Vector3::zeros(), Vector3::zeros())
            );
        }
        // On the rail the same wheel pushes: k_r times 0.5 mm, about 7.5 kN.
        w.position -= 0.030 * frame.up;
        let c = evaluate(&WheelRailModel::default(), &w, 30e3);
        assert!(!c.flange.flange_above_rail());
        assert!(
            (c.flange.normal_force / 7.5e3 - 1.0).abs() < 0.01,
            "{}",
            c.flange.normal_force
        );
    }

    /// Every law reports u = F_R' / (f N) of the linear forces (the saturation measure of
    /// physics.md 3.2), also the linear law and FASTSIM, which do not use it.
    #[test]
    fn every_law_reports_u_of_the_linear_forces() {
        let creepage = Creepage::new(2e-3, 3e-3, 0.05);
        for creep_model in CreepModel::ALL {
            let model = WheelRailModel {
                creep_model,
                ..Default::default()
            };
            let patch = tread_patch(&model, 0.32, 0.2, 30e3).unwrap();
            let linear = creep::linear_forces(&patch, creepage);
            let expected = linear.fx.hypot(linear.fy) / (0.3 * 30e3);
            let (_, u) = tread_forces(&model, &patch, creepage);
            assert!(
                (u / expected - 1.0).abs() < 1e-12,
                "{creep_model:?}: {u} vs {expected}"
            );
        }
    }

    /// Radii that are not positive and finite are errors naming both radii (not the relative
    /// curvature Hertz would complain of), for the wheel and the rail head.
    #[test]
    fn bad_radii_are_errors() {
        let model = WheelRailModel::default();
        for bad in [0.0, -0.32, f64::NAN, f64::INFINITY] {
            for (wheel, rail) in [(bad, 0.2), (0.32, bad)] {
                let error = tread_patch(&model, wheel, rail, 30e3).unwrap_err();
                let expected = format!(
                    "invalid contact input: radii must be positive: wheel {wheel} m, rail head {rail} m"
                );
                assert_eq!(error.to_string(), expected);
            }
        }
        assert!(tread_patch(&model, 0.32, 0.2, 30e3).is_ok());
    }

    /// The loads for the runtime: the tread's at its contact point, the flange's and the
    /// groove's at theirs (the groove entry zero on a rail without one).
    #[test]
    fn applied_loads_act_at_the_contact_points() {
        let track = Track::study();
        let mut w = outer_wheel(&track, Vector3::zeros());
        w.position -= 0.004 * track.frame(40.0).lateral;
        w.velocity += 0.02 * track.frame(40.0).lateral;
        let c = evaluate(&WheelRailModel::default(), &w, 30e3);
        let [tread, flange, groove] = c.applied_loads();
        assert_eq!(tread, c.tread.applied);
        assert_eq!(tread.point, c.tread.kinematics.frame.point);
        assert!(tread.force.norm() > 100.0, "{tread:?}");
        assert!(c.flange.normal_force > 1e3);
        let at = |f: &FlangeContact| ForceAtPoint {
            point: f.point,
            force: f.force,
            moment: Vector3::zeros(),
        };
        assert_eq!(flange, at(&c.flange));
        assert_eq!(groove, at(&c.groove.unwrap()));
        let no_groove = WheelContact { groove: None, ..c };
        assert_eq!(no_groove.applied_loads()[2], ForceAtPoint::default());
    }

    /// Scaling the unit-load patch is the exact Hertz solve at every load (a, b ~ N^(1/3)).
    #[test]
    fn tread_shape_scales_to_the_exact_patch_at_any_load() {
        let (model, track) = (WheelRailModel::default(), Track::study());
        for radius in [0.32, 0.1975] {
            let geometry = WheelGeometry::study(radius, WheelSide::Left);
            let shape = TreadShape::new(&model, &geometry, &track).unwrap();
            for load in [10.0, 3e3, 30e3, 80e3, 2e5] {
                let (scaled, exact) = (
                    shape.patch(load),
                    tread_patch(&model, radius, 0.2, load).unwrap(),
                );
                assert!((scaled.ellipse.a / exact.ellipse.a - 1.0).abs() < 1e-13);
                assert!((scaled.ellipse.b / exact.ellipse.b - 1.0).abs() < 1e-13);
                let (c, k) = (scaled.coefficients, exact.coefficients);
                for (x, y) in [
                    (c.c11, k.c11),
                    (c.c22, k.c22),
                    (c.c23, k.c23),
                    (c.c33, k.c33),
                ] {
                    assert!((x / y - 1.0).abs() < 1e-12, "Kalker coefficient {x} vs {y}");
                }
                assert_eq!(scaled.normal_load, load);
            }
        }
    }
}
