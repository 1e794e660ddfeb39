//! Flange contact (gauge face of the rail head) and groove contact (check face of a grooved
//! rail, on the flange's back), physics.md 3.3. See `docs/contact.md` and `docs/flange_contact.svg`.
//!
//! Geometry (hypothesis 1 of the study): the contact point lies on a fixed circle of the flange,
//! at lateral offset `w` from the running circle (towards the flange) and radius `rho = r0 + h`.
//! The flange is a cone of slope delta (the outward normal of the gauge-side face is
//! `n = cos(delta) r_hat - sin(delta) f_hat`, `f_hat` the axle direction towards the flange,
//! `r_hat` the radial direction). The rail's gauge corner is a line along the track; the surfaces
//! touch where the cone's normal is perpendicular to the rail, `n . t = 0` with `t` the rail
//! tangent **at the contact point's own arc length**, which fixes the angle alpha of the point on
//! the circle (from the lowest point, positive forwards):
//!
//! ```text
//! (e_fwd . t) sin(alpha) + (e_down . t) cos(alpha) = tan(delta) (f_hat . t)
//! ```
//!
//! so that for a level wheel at angle of attack psi, `sin(alpha) = tan(delta) tan(psi)`: the
//! point leads the axle by `rho tan(delta) tan(psi)` (Wickens' classical lead). The back of the
//! flange (groove contact) has the mirrored cone (slope `back_angle`) and the mirrored lead.
//! In a curve `t` turns along the track, so the point and the arc length `s_P` of its foot depend
//! on each other: `s_P = Phi(s)`, the foot of the point found with `t(s)`. One pass at the
//! wheel's arc length, one Newton step `s = s0 + (Phi(s0) - s0) / (1 - Phi')` with
//! `Phi' = -rho kappa (n . l) / (cos(delta) D)` (l the level lateral direction, `D = 1 - kappa
//! (P - r) . l`), and a second pass at that s leave an error of order `(Phi' (s_P - s0))^2`: nm
//! in the 50 m arc, where the tangent at the wheel centre put the point 0.8 mm short.
//!
//! Hypothesis 2: contact exists only beyond a clearance. The gauge face lies at `w - clearance`
//! from the rail's crown, so a centred wheel has exactly the clearance; the gap is the lateral
//! distance (in the track frame at `s_P`) from the contact point to that face.
//!
//! Gap rate: the exact time derivative of the gap under the wheel's rigid motion. The lateral
//! coordinate `lambda` of the point changes at `P' . l_track` (the track frame's own turning
//! drops out at the foot), and `P'` is the velocity of the wheel's material point there plus the
//! motion of the contact point around the circle relative to the material, `rho tau alpha'` (tau
//! the circle's tangent): the point moves around the flange as the wheel's yaw relative to the
//! rail changes (and against the spin, which moves the material along the circle but not the
//! surface of revolution: the two spin terms cancel). alpha' follows from differentiating
//! `n . t(s_P) = 0`:
//!
//! ```text
//! alpha' = -[(omega x n) . t + kappa (n . l) (v . t) / D] / [(tau . t) cos(delta) (1 - Phi')]
//! ```
//!
//! with omega the wheel's angular velocity and v the material velocity at P.
//! Leaving out alpha' halves the rate at 17 mrad and 0.5 rad/s of yaw rate (tested against finite
//! differences of the gap under rigid motion).
//!
//! Flange height: the flange reaches `height` below the running circle. When the wheel is lifted
//! so far that the flange tip (radius `r0 + height`, at the contact's angle) is above the rail's
//! crown, there is no flange or groove contact whatever the gap: `tip_depth <= 0`, reported so
//! that the vehicle code can stop (a wheel lifted past its flange has derailed).
//!
//! Normal force (Garg and Dukkipati 1984): the rail moves laterally, held by a spring k_r and a
//! dash-pot c_r: `F_n = max(0, k_r p + c_r p' min(1, p / p_ramp))` for penetration p > 0, else 0.
//! The ramp keeps the force continuous at first touch (a bare dash-pot would jump to c_r p' there)
//! and the max keeps it from pulling (no adhesion). The force on the wheel is
//! `-F_n n_outward`, inclined by the flange angle.
//!
//! Tangential force: fully developed friction `mu F_n` against the sliding velocity `v_t` of the
//! wheel's material point over the (fixed) rail, in the tangent plane, regularised as
//! `-mu F_n v_t / sqrt(|v_t|^2 + v_eps^2)` ([`FlangeParameters::sliding_regularisation_speed`]):
//! 99.5 % of mu F_n at |v_t| = 10 v_eps, smooth and zero at rest. The rail's own lateral deflection
//! rate is not added to the sliding velocity (it lies almost along the flange normal).

use super::kinematics::WheelState;
use crate::track::{GAUGE_FACE_TO_CROWN, Side, Track, TrackFrame};
use model_api::trig::sin_cos;
use nalgebra::Vector3;

/// Flange slope delta (rad), physics.md 5.2 (77.5 deg).
pub(crate) const FLANGE_ANGLE: f64 = 1.3526;
/// Flange-to-gauge-face play on each side (m), physics.md 5.2.
pub const FLANGE_CLEARANCE: f64 = 0.0035;
/// Flange friction coefficient mu, physics.md 5.3.
pub(crate) const FLANGE_FRICTION: f64 = 0.3;
/// Lateral rail stiffness k_r (N/m) of the rail on its fastenings. No published value was found
/// for a grooved tram rail: Garg and Dukkipati's typical values are not in the stored corpora
/// (reference/typical_parameters.csv: NOT FOUND), and searches of the public corpora for a tram
/// track study's lateral rail stiffness (embedded grooved rail, GENSYS tram models such as
/// Eken and Friberg 2015, Chalmers, whose tables could not be read) gave none (docs/contact.md,
/// "Defaults"). 1.5e7 N/m is of the order used for the lateral rail (flange) stiffness in
/// wheelset flange-contact models (1e7 to 2e7 N/m). A runtime parameter
/// ([`FlangeParameters::rail_stiffness`]); revise when a source is read.
pub(crate) const RAIL_LATERAL_STIFFNESS: f64 = 1.5e7;
/// Lateral rail damping c_r (N s/m). Not found either (see [`RAIL_LATERAL_STIFFNESS`]);
/// 1.0e5 N s/m gives the massless rail a time constant c_r / k_r of 6.7 ms, short against the
/// curving transients. A runtime parameter ([`FlangeParameters::rail_damping`]).
pub(crate) const RAIL_LATERAL_DAMPING: f64 = 1.0e5;
/// Penetration over which the dash-pot is ramped in (m): 0.1 mm, 1.5 kN of spring force.
pub(crate) const DAMPING_RAMP_DEPTH: f64 = 1.0e-4;
/// Sliding-speed regularisation v_eps of the flange friction (m/s). Flange sliding speeds in the
/// study's curve are of order 0.1 m/s (V h / r0 plus the lateral rate), so 1 cm/s keeps the
/// friction fully developed there while staying smooth through zero.
pub(crate) const FLANGE_SLIDING_REGULARISATION: f64 = 0.01;
/// Depth of the flange contact below the rail crown, h (m): the rail head's gauge corner region;
/// an assumed typical value (not in the study).
pub(crate) const FLANGE_CONTACT_DEPTH: f64 = 0.010;
/// Flange height H_f (m), radial from the running circle to the flange tip. The study does not
/// give it; tram wheels have shallow flanges (the BOStrab guidance regulations, SpR 2004, bound
/// the flange height h against the groove depth T of the grooved rail; their limit values were
/// not read): 20 mm is taken as a typical tram flange. A named parameter
/// ([`FlangeParameters::height`]).
pub(crate) const FLANGE_HEIGHT: f64 = 0.020;
/// Groove clearance on the flange's inner (back) side (m). The study leaves it open; the groove
/// width of the EN 14811 grooved rails (59R2 = Ri59N, 60R2 = Ri60N) was not found in the
/// reference (typical_parameters.csv), so this is an estimate: a groove of about 36 to 42 mm
/// minus a tram flange of about 25 mm at the contact height minus the 3.5 mm gauge-side play
/// leaves 8 to 13 mm; the smaller, 8 mm, is taken (groove contact happens earlier).
pub const GROOVE_CLEARANCE: f64 = 0.008;
/// Flange thickness at the contact height (m), the distance from the gauge-side contact circle to
/// the back-side one: an assumed typical tram value.
pub const FLANGE_THICKNESS: f64 = 0.025;

/// The gauge-side (outer) flange contact: geometry, rail support and friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlangeParameters {
    /// Cone slope delta of the flange face (rad).
    pub angle: f64,
    /// Lateral play before contact (m).
    pub(crate) clearance: f64,
    /// w: lateral offset of the contact circle from the running circle, towards the flange (m).
    pub(crate) contact_offset: f64,
    /// h: the contact circle's radius exceeds the rolling radius by this (m).
    pub(crate) contact_depth: f64,
    /// H_f: the flange tip's radius exceeds the rolling radius by this (m); a wheel lifted so
    /// far that the tip is above the rail crown has no flange (or groove) contact.
    pub(crate) height: f64,
    /// k_r, lateral rail stiffness (N/m).
    pub rail_stiffness: f64,
    /// c_r, lateral rail damping (N s/m).
    pub rail_damping: f64,
    pub(crate) damping_ramp_depth: f64,
    pub friction: f64,
    pub(crate) sliding_regularisation_speed: f64,
}

impl Default for FlangeParameters {
    /// The study's flange (physics.md 5.2) with the project's defaults above. `w` puts the
    /// centred flange exactly `clearance` from a gauge face lying `GAUGE_FACE_TO_CROWN` inside
    /// the crown.
    fn default() -> Self {
        FlangeParameters {
            angle: FLANGE_ANGLE,
            clearance: FLANGE_CLEARANCE,
            contact_offset: GAUGE_FACE_TO_CROWN + FLANGE_CLEARANCE,
            contact_depth: FLANGE_CONTACT_DEPTH,
            height: FLANGE_HEIGHT,
            rail_stiffness: RAIL_LATERAL_STIFFNESS,
            rail_damping: RAIL_LATERAL_DAMPING,
            damping_ramp_depth: DAMPING_RAMP_DEPTH,
            friction: FLANGE_FRICTION,
            sliding_regularisation_speed: FLANGE_SLIDING_REGULARISATION,
        }
    }
}

/// The groove (inner, check-face) contact on the flange's back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GrooveParameters {
    /// Cone slope of the flange's back (rad); taken equal to the front (a symmetric flange).
    pub(crate) back_angle: f64,
    pub(crate) clearance: f64,
    /// Lateral offset of the back contact circle from the running circle (m).
    pub(crate) contact_offset: f64,
}

impl Default for GrooveParameters {
    fn default() -> Self {
        GrooveParameters {
            back_angle: FLANGE_ANGLE,
            clearance: GROOVE_CLEARANCE,
            contact_offset: GAUGE_FACE_TO_CROWN + FLANGE_CLEARANCE + FLANGE_THICKNESS,
        }
    }
}

/// Which face of the flange.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FlangeFace {
    /// Gauge side: touches the rail head's gauge face (wheel moving outwards).
    Gauge,
    /// Back: touches the groove's check face (wheel moving inwards).
    Groove,
}

/// One flange (or groove) contact evaluation, ground frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlangeContact {
    pub(crate) face: FlangeFace,
    /// Candidate contact point on the wheel.
    pub(crate) point: Vector3<f64>,
    /// Arc length of the contact point along the track (the foot of `point`).
    pub(crate) s: f64,
    /// Unit normal of the contact, from the rail into the wheel (the direction of the normal force
    /// on the wheel).
    pub(crate) normal: Vector3<f64>,
    /// Lateral gap to the rail face (m); negative = penetration.
    pub(crate) gap: f64,
    /// Time derivative of `gap` under the wheel's motion (m/s).
    pub(crate) gap_rate: f64,
    /// Lead of the contact point ahead of the axle, along the wheel's forward direction (m).
    pub(crate) lead: f64,
    /// How far the flange tip reaches below the rail crown at the contact (m): the flange height
    /// less the wheel's lift there. `<= 0`: the flange is above the rail (wheel lifted past its
    /// flange: derailed), and the contact carries no force whatever the gap.
    pub(crate) tip_depth: f64,
    /// Normal force magnitude (N), >= 0.
    pub normal_force: f64,
    /// Sliding velocity of the wheel over the rail at the point, tangent-plane part (m/s).
    pub(crate) sliding_velocity: Vector3<f64>,
    /// Total force of the rail on the wheel at `point` (normal + friction), N.
    pub(crate) force: Vector3<f64>,
}

impl FlangeContact {
    #[cfg(test)]
    /// The wheel is lifted so far that its flange tip is above the rail's crown
    /// (`tip_depth <= 0`): no flange contact is possible; the wheel has left the rail.
    pub(crate) fn flange_above_rail(&self) -> bool {
        self.tip_depth <= 0.0
    }
}

/// Normal force law of the laterally moving rail (see the module documentation).
pub(crate) fn rail_normal_force(
    penetration: f64,
    penetration_rate: f64,
    parameters: &FlangeParameters,
) -> f64 {
    if penetration <= 0.0 {
        return 0.0;
    }
    let ramp = (penetration / parameters.damping_ramp_depth).min(1.0);
    (parameters.rail_stiffness * penetration + parameters.rail_damping * penetration_rate * ramp)
        .max(0.0)
}

/// Regularised Coulomb friction against `sliding` (tangent-plane velocity).
pub(crate) fn flange_friction(
    normal_force: f64,
    sliding: &Vector3<f64>,
    parameters: &FlangeParameters,
) -> Vector3<f64> {
    let speed = sliding
        .norm()
        .hypot(parameters.sliding_regularisation_speed);
    -(parameters.friction * normal_force / speed) * sliding
}

#[cfg(test)]
/// Evaluate one face of the flange of a wheel of rolling radius `wheel_radius` on the `side` rail.
pub(crate) fn flange_contact(
    wheel: &WheelState,
    wheel_radius: f64,
    track: &Track,
    side: Side,
    face: FlangeFace,
    flange: &FlangeParameters,
    groove: &GrooveParameters,
) -> FlangeContact {
    let s = track.project(&wheel.position).s;
    flange_contact_near(wheel, s, wheel_radius, track, side, face, flange, groove)
}

/// One face's cone: slope, contact circle offset, clearance, and the sign of its lateral slope
/// (+1 for the gauge face, whose normal leans away from the flange side; -1 for the back).
struct Cone {
    angle: f64,
    offset: f64,
    clearance: f64,
    sign: f64,
}

impl Cone {
    fn of(face: FlangeFace, flange: &FlangeParameters, groove: &GrooveParameters) -> Self {
        match face {
            FlangeFace::Gauge => Cone {
                angle: flange.angle,
                offset: flange.contact_offset,
                clearance: flange.clearance,
                sign: 1.0,
            },
            FlangeFace::Groove => Cone {
                angle: groove.back_angle,
                offset: groove.contact_offset,
                clearance: groove.clearance,
                sign: -1.0,
            },
        }
    }
}

/// The wheel plane, spin-free: the centre, the axle direction towards the flange (towards the
/// track centre), and forward and down in the wheel plane.
struct WheelPlane {
    centre: Vector3<f64>,
    towards_flange: Vector3<f64>,
    forward: Vector3<f64>,
    down: Vector3<f64>,
}

impl WheelPlane {
    fn new(wheel: &WheelState, side: Side, frame: &TrackFrame) -> Self {
        let axle = wheel.axle();
        // Towards the track centre from this rail: -side in the track's lateral direction.
        let inwards = -side.sign() * frame.lateral;
        let towards_flange = if axle.dot(&inwards) >= 0.0 {
            axle
        } else {
            -axle
        };
        let forward = axle.cross(&frame.up).normalize();
        let forward = if forward.dot(&frame.tangent) >= 0.0 {
            forward
        } else {
            -forward
        };
        let down = towards_flange.cross(&forward).normalize();
        let down = if down.dot(&frame.up) <= 0.0 {
            down
        } else {
            -down
        };
        WheelPlane {
            centre: wheel.position,
            towards_flange,
            forward,
            down,
        }
    }
}

/// The point of a cone's contact circle (radius `radius`) whose normal is perpendicular to the
/// rail direction `tangent`.
struct CirclePoint {
    point: Vector3<f64>,
    /// r_hat, outwards from the axle.
    radial: Vector3<f64>,
    /// tau = d r_hat / d alpha, the circle's tangent.
    along: Vector3<f64>,
    /// The face's outward normal (from the wheel into the rail).
    outward: Vector3<f64>,
}

fn touching_point(
    plane: &WheelPlane,
    cone: &Cone,
    radius: f64,
    tangent: &Vector3<f64>,
) -> CirclePoint {
    let (sin_d, cos_d) = sin_cos(cone.angle);
    // Solve p sin(alpha) + q cos(alpha) = k (module documentation); the cone's lateral slope
    // enters with the face's sign.
    let (p, q) = (plane.forward.dot(tangent), plane.down.dot(tangent));
    let k = cone.sign * (sin_d / cos_d) * plane.towards_flange.dot(tangent);
    // |sin| clamped below 1: beyond |psi| of about 12 deg the lead formula has no solution.
    let alpha = (k / p.hypot(q)).clamp(-0.99, 0.99).asin() - q.atan2(p);
    let (sin_a, cos_a) = sin_cos(alpha);
    let radial = sin_a * plane.forward + cos_a * plane.down;
    CirclePoint {
        point: plane.centre + cone.offset * plane.towards_flange + radius * radial,
        radial,
        along: cos_a * plane.forward - sin_a * plane.down,
        outward: cos_d * radial - cone.sign * sin_d * plane.towards_flange,
    }
}

/// `z x t`: the level lateral direction, along which the tangent turns (dt/ds = kappa l).
fn level_lateral(frame: &TrackFrame) -> Vector3<f64> {
    Vector3::new(-frame.tangent.y, frame.tangent.x, 0.0)
}

/// `D = 1 - kappa (P - r) . l`: how much the foot of a point moves per metre of the point's
/// motion along the track (`ds = dP . t / D`).
fn foot_stretch(point: &Vector3<f64>, foot: &TrackFrame) -> f64 {
    1.0 - foot.curvature * (point - foot.position).dot(&level_lateral(foot))
}

/// `kappa rho (n . l) / (D cos(delta))` = -Phi' (module documentation): how the foot of the
/// touching point moves with the arc length at which the rail tangent is taken.
fn tangent_feedback(touch: &CirclePoint, foot: &TrackFrame, cone: &Cone, radius: f64) -> f64 {
    foot.curvature * radius * touch.outward.dot(&level_lateral(foot))
        / (foot_stretch(&touch.point, foot) * cone.angle.cos())
}

/// The touching point with the rail tangent at its own arc length, and the track frame at its
/// foot: a pass at `start`, one Newton step on the arc length, a second pass.
fn exact_touch(
    track: &Track,
    plane: &WheelPlane,
    cone: &Cone,
    radius: f64,
    start: TrackFrame,
) -> (CirclePoint, TrackFrame) {
    let first = touching_point(plane, cone, radius, &start.tangent);
    let foot = track.foot_near(&first.point, start);
    let s = start.s + (foot.s - start.s) / (1.0 + tangent_feedback(&first, &foot, cone, radius));
    let frame = track.frame(s);
    let touch = touching_point(plane, cone, radius, &frame.tangent);
    let foot = track.foot_near(&touch.point, frame);
    (touch, foot)
}

/// Velocity of the contact point itself (not of a material point): the velocity `material` of
/// the wheel's material point there plus the point's motion around the circle relative to the material,
/// rho tau alpha' (module documentation). Spin about the axle moves the material along the
/// circle and alpha back by as much, so the full angular velocity serves as well as the spin-free
/// one: the contact point's velocity does not depend on the spin.
fn contact_point_velocity(
    wheel: &WheelState,
    material: &Vector3<f64>,
    touch: &CirclePoint,
    foot: &TrackFrame,
    cone: &Cone,
    radius: f64,
) -> Vector3<f64> {
    let t = &foot.tangent;
    let turning = foot.curvature * touch.outward.dot(&level_lateral(foot));
    let stretch = foot_stretch(&touch.point, foot);
    let alpha_rate = -(wheel.angular_velocity.cross(&touch.outward).dot(t)
        + turning * material.dot(t) / stretch)
        / (touch.along.dot(t)
            * cone.angle.cos()
            * (1.0 + tangent_feedback(touch, foot, cone, radius)));
    material + (radius * alpha_rate) * touch.along
}

/// [`flange_contact`] for a wheel whose arc length along the track is known to within a metre
/// (`s_hint`, e.g. that of its tread contact), which spares the search of the whole track.
#[allow(clippy::too_many_arguments)]
pub(crate) fn flange_contact_near(
    wheel: &WheelState,
    s_hint: f64,
    wheel_radius: f64,
    track: &Track,
    side: Side,
    face: FlangeFace,
    flange: &FlangeParameters,
    groove: &GrooveParameters,
) -> FlangeContact {
    let cone = Cone::of(face, flange, groove);
    let start = track.frame(s_hint);
    let plane = WheelPlane::new(wheel, side, &start);
    let radius = wheel_radius + flange.contact_depth;
    let (touch, foot) = exact_touch(track, &plane, &cone, radius, start);
    // Lateral position of the point from the crown, measured towards the track centre, and its
    // rate (the frame's turning drops out at the foot: module documentation).
    let towards_centre = -side.sign();
    let lambda = towards_centre
        * ((touch.point - foot.position).dot(&foot.lateral) - track.rail_crown_offset(side));
    let velocity = wheel.material_velocity(&touch.point);
    let lambda_rate = towards_centre
        * contact_point_velocity(wheel, &velocity, &touch, &foot, &cone, radius).dot(&foot.lateral);
    // Gauge face at lambda = w - clearance (the flange is inside, towards the centre, of it);
    // check face at lambda = w_back + clearance (the back is outside of it).
    let (gap, gap_rate) = match face {
        FlangeFace::Gauge => (lambda - (cone.offset - cone.clearance), lambda_rate),
        FlangeFace::Groove => ((cone.offset + cone.clearance) - lambda, -lambda_rate),
    };
    let tip = touch.point + (flange.height - flange.contact_depth) * touch.radial;
    let tip_depth = -(tip - foot.position).dot(&foot.up);
    let normal_force = if tip_depth > 0.0 {
        rail_normal_force(-gap, -gap_rate, flange)
    } else {
        0.0
    };
    let normal = -touch.outward;
    let sliding_velocity = velocity - velocity.dot(&normal) * normal;
    let friction = flange_friction(normal_force, &sliding_velocity, flange);
    FlangeContact {
        face,
        point: touch.point,
        s: foot.s,
        normal,
        gap,
        gap_rate,
        lead: (touch.point - wheel.position).dot(&plane.forward),
        tip_depth,
        normal_force,
        sliding_velocity,
        force: normal_force * normal + friction,
    }
}

/// Nadal's limit of Y/Q (Nadal 1908): the flange of angle `flange_angle` (rad, from the
/// horizontal) starts to climb the rail when the friction `friction` at its contact, acting
/// up the flange, can no longer hold the wheel down:
/// `Y/Q = (tan delta - mu) / (1 + mu tan delta)`.
pub fn nadal_limit(flange_angle: f64, friction: f64) -> f64 {
    let t = flange_angle.tan();
    (t - friction) / (1.0 + friction * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    /// Rolling radius of the test wheels (the study's 0.64 m wheel).
    const R0: f64 = 0.32;
    /// Radius of the contact circle, r0 + h.
    const RHO: f64 = R0 + FLANGE_CONTACT_DEPTH;
    /// Arc lengths on the study track: straight, clothoid, 50 m arc.
    const STRAIGHT: f64 = 3.0;
    const CLOTHOID: f64 = 10.0;
    const ARC: f64 = 40.0;

    /// A wheel of radius R0 standing on the `side` rail at arc length `s`, its plane yawed by
    /// `yaw` from the track, rolling at 7 m/s along its heading, moved by `shift` along the
    /// track's lateral direction (negative: to the right) and lifted by `lift`.
    fn wheel(track: &Track, side: Side, s: f64, yaw: f64, shift: f64, lift: f64) -> WheelState {
        let frame = track.frame(s);
        let rotation =
            Rotation3::from_axis_angle(&Vector3::z_axis(), frame.heading + yaw).into_inner();
        let forward = rotation.column(0).into_owned();
        let axle = rotation.column(1).into_owned();
        WheelState {
            position: track.rail_crown(s, side) + (R0 + lift) * frame.up + shift * frame.lateral,
            rotation,
            velocity: 7.0 * forward,
            angular_velocity: (7.0 / R0) * axle,
        }
    }

    /// One face of a wheel's flange, with the default flange and groove parameters.
    fn contact(track: &Track, side: Side, w: &WheelState, face: FlangeFace) -> FlangeContact {
        let (flange, groove) = (FlangeParameters::default(), GrooveParameters::default());
        flange_contact(w, R0, track, side, face, &flange, &groove)
    }

    /// The wheel after `dt` of its rigid motion at constant twist: the centre moved by v dt,
    /// the rotation turned by exp(omega dt).
    fn moved(w: &WheelState, dt: f64) -> WheelState {
        WheelState {
            position: w.position + dt * w.velocity,
            rotation: Rotation3::new(w.angular_velocity * dt).into_inner() * w.rotation,
            ..*w
        }
    }

    /// The exact touching point found independently: bisection on the angle alpha of the point
    /// on the contact circle for `n(alpha) . t(s(alpha)) = 0`, each trial point projected onto
    /// the track by the full search. Returns (lead, gap).
    fn exact_lead_and_gap(
        track: &Track,
        side: Side,
        w: &WheelState,
        face: FlangeFace,
    ) -> (f64, f64) {
        let axle = w.axle();
        let towards_flange =
            if axle.dot(&track.frame(track.project(&w.position).s).lateral) * side.sign() <= 0.0 {
                axle
            } else {
                -axle
            };
        let forward = axle.cross(&Vector3::z()).normalize();
        let forward = if forward.dot(&w.velocity) >= 0.0 {
            forward
        } else {
            -forward
        };
        let down = -Vector3::z();
        let (angle, offset, sign) = match face {
            FlangeFace::Gauge => (FLANGE_ANGLE, GAUGE_FACE_TO_CROWN + FLANGE_CLEARANCE, 1.0),
            FlangeFace::Groove => (
                FLANGE_ANGLE,
                GAUGE_FACE_TO_CROWN + FLANGE_CLEARANCE + FLANGE_THICKNESS,
                -1.0,
            ),
        };
        let point = |alpha: f64| {
            w.position
                + offset * towards_flange
                + RHO * (alpha.sin() * forward + alpha.cos() * down)
        };
        let condition = |alpha: f64| {
            let radial = alpha.sin() * forward + alpha.cos() * down;
            let normal = angle.cos() * radial - sign * angle.sin() * towards_flange;
            normal.dot(&track.frame(track.project(&point(alpha)).s).tangent)
        };
        let (mut lo, mut hi) = (-1.0, 1.0);
        assert!(condition(lo) < 0.0 && condition(hi) > 0.0);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if condition(mid) > 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        let p = point(0.5 * (lo + hi));
        let lambda = -side.sign() * (track.project(&p).lateral - track.rail_crown_offset(side));
        let gap = match face {
            FlangeFace::Gauge => lambda - (offset - FLANGE_CLEARANCE),
            FlangeFace::Groove => offset + GROOVE_CLEARANCE - lambda,
        };
        ((p - w.position).dot(&forward), gap)
    }

    #[test]
    fn zero_force_inside_clearance_and_continuous_at_edge() {
        let track = Track::study();
        let flange = FlangeParameters::default();
        // Right wheel moving right (outwards, -y) by less than, exactly and beyond the play.
        for (shift, expect_contact) in [(0.0, false), (-0.0034, false), (-0.0036, true)] {
            let w = wheel(&track, Side::Right, STRAIGHT, 0.0, shift, 0.0);
            let f = contact(&track, Side::Right, &w, FlangeFace::Gauge);
            assert!(
                (f.gap - (FLANGE_CLEARANCE + shift)).abs() < 1e-9,
                "gap {}",
                f.gap
            );
            assert_eq!(f.normal_force > 0.0, expect_contact, "shift {shift}: {f:?}");
            if expect_contact {
                // 0.1 mm beyond the play, no rate: k_r * 1e-4 = 1.5 kN.
                assert!(
                    (f.normal_force - RAIL_LATERAL_STIFFNESS * 1e-4).abs() < 1e-3 * f.normal_force
                );
            }
        }
        // Continuity at the edge, with the wheel moving outwards at 0.1 m/s: no jump at first
        // touch (a dash-pot acting at once would jump to c v = 1e4 N), and the force grows
        // linearly from zero (the damping ramp keeps it proportional to the penetration).
        let force_at = |penetration: f64| rail_normal_force(penetration, 0.1, &flange);
        assert_eq!(force_at(0.0), 0.0);
        assert!(
            force_at(1e-9) < 1.0,
            "jump at first touch: {} N",
            force_at(1e-9)
        );
        assert!(
            (force_at(2e-9) / force_at(1e-9) - 2.0).abs() < 1e-9,
            "not linear near the edge"
        );
        // Never negative, even when leaving fast.
        assert_eq!(rail_normal_force(1e-5, -10.0, &flange), 0.0);
    }

    /// The normals of a level, unyawed wheel by hand: the rail pushes the gauge face inwards and
    /// up, `(0, sin(delta), cos(delta))` for the right wheel (flange towards +y), and the back
    /// of the flange outwards and up, `(0, -sin(delta), cos(delta))`; mirrored on the left.
    #[test]
    fn normals_of_both_faces_by_hand() {
        let track = Track::study();
        let (sin_d, cos_d) = FLANGE_ANGLE.sin_cos();
        for side in [Side::Right, Side::Left] {
            let w = wheel(&track, side, STRAIGHT, 0.0, 0.0, 0.0);
            let inwards = -side.sign();
            for (face, lateral) in [(FlangeFace::Gauge, 1.0), (FlangeFace::Groove, -1.0)] {
                let n = contact(&track, side, &w, face).normal;
                let expected = Vector3::new(0.0, lateral * inwards * sin_d, cos_d);
                assert!((n - expected).norm() < 1e-12, "{side:?} {face:?}: {n}");
            }
        }
    }

    /// Wickens' lead on straight track, both faces, both sides: the gauge face leads by
    /// `rho tan(delta) tan(psi)` when the wheel is yawed towards its rail; the back of the flange
    /// has the mirrored lead.
    #[test]
    fn lead_follows_angle_of_attack_on_straight_track() {
        let track = Track::study();
        let wickens = RHO * FLANGE_ANGLE.tan();
        for side in [Side::Right, Side::Left] {
            for psi in [-0.02_f64, -0.005, 0.0, 0.01] {
                let w = wheel(&track, side, STRAIGHT, psi, 0.0, 0.0);
                // Right wheel: yawing nose-right (psi < 0) brings the flange's front to the
                // rail; on the left wheel nose-left does.
                let towards_rail = side.sign() * psi;
                for (face, mirror) in [(FlangeFace::Gauge, 1.0), (FlangeFace::Groove, -1.0)] {
                    let f = contact(&track, side, &w, face);
                    let expected = mirror * wickens * towards_rail.tan();
                    assert!(
                        (f.lead - expected).abs() < 1e-9,
                        "{side:?} {face:?} psi {psi}: lead {} vs {expected}",
                        f.lead
                    );
                    // The defining condition: the face's normal is perpendicular to the rail.
                    assert!(f.normal.dot(&track.frame(f.s).tangent).abs() < 1e-12);
                }
            }
        }
    }

    /// In the 50 m arc and the clothoid the rail turns between the axle and the contact point:
    /// the lead and the gap match the exact touching point (found by bisection with the full
    /// projection) to 1 um. For the right (outer) wheel at 17 mrad in the 50 m arc the gauge
    /// face leads by 26.09 mm (issue 14's independent value; the tangent at the wheel centre
    /// gave 25.30 mm): its point lies on the side of the axle where the rail has turned further
    /// from the wheel. The groove point lies on the other side, where the rail has turned
    /// towards the wheel's heading: 24.61 mm, for either sign of the yaw (issue 14 lists -26.09
    /// mm for the groove at the other yaw; that is the gauge face's value there, -26.09 mm).
    #[test]
    fn lead_and_gap_match_the_exact_contact_in_curves() {
        let track = Track::study();
        for s in [ARC, CLOTHOID] {
            for side in [Side::Right, Side::Left] {
                for psi in [-0.017, 0.017, 0.004] {
                    let w = wheel(&track, side, s, psi, -side.sign() * 0.003, 0.0);
                    for face in [FlangeFace::Gauge, FlangeFace::Groove] {
                        let f = contact(&track, side, &w, face);
                        let (lead, gap) = exact_lead_and_gap(&track, side, &w, face);
                        assert!(
                            (f.lead - lead).abs() < 1e-6 && (f.gap - gap).abs() < 1e-6,
                            "s {s} {side:?} {face:?} psi {psi}: lead {} vs {lead}, gap {} vs {gap}",
                            f.lead,
                            f.gap
                        );
                        assert!(f.normal.dot(&track.frame(f.s).tangent).abs() < 1e-7);
                    }
                }
            }
        }
        let right = |psi: f64, face| {
            let w = wheel(&track, Side::Right, ARC, psi, 0.0, 0.0);
            contact(&track, Side::Right, &w, face).lead
        };
        for (lead, expected) in [
            (right(-0.017, FlangeFace::Gauge), 26.09e-3),
            (right(0.017, FlangeFace::Gauge), -26.09e-3),
            (right(0.017, FlangeFace::Groove), 24.61e-3),
            (right(-0.017, FlangeFace::Groove), -24.61e-3),
        ] {
            assert!((lead - expected).abs() < 0.01e-3, "{lead} vs {expected}");
        }
    }

    /// The gap rate is the time derivative of the gap under the wheel's full rigid motion:
    /// yaw rate, roll rate, lateral velocity, spin, rolled wheels, on straight track, in the
    /// clothoid and in the arc (a wheel following the curve and one that does not yaw), on a
    /// canted arc, both faces, both sides, to 1e-6 m/s. Leaving out the contact point's motion around the flange gave 0.013 instead
    /// of 0.026 m/s at 17 mrad and 0.5 rad/s; in the arc 3.6 mm/s too little for a non-yawing
    /// wheel.
    #[test]
    fn gap_rate_is_the_derivative_of_the_gap_under_rigid_motion() {
        let mut canted = Track::study();
        canted.cant = 0.05;
        for (track, roll, s, yaw_rate) in [
            (Track::study(), 0.0, STRAIGHT, 0.5),
            (Track::study(), 0.03, STRAIGHT, -0.3),
            (Track::study(), 0.0, CLOTHOID, 0.1),
            (Track::study(), 0.0, ARC, 7.0 / 50.0),
            (Track::study(), 0.0, ARC, 0.0),
            (Track::study(), -0.03, ARC, 0.1),
            (canted, 0.0, ARC, 7.0 / 50.0),
        ] {
            for side in [Side::Right, Side::Left] {
                for yaw in [0.017, -0.017, 0.005] {
                    let mut w = wheel(&track, side, s, yaw, side.sign() * -0.004, 0.0);
                    let frame = track.frame(s);
                    // Rolled about the track's tangent (the wheel plane leans).
                    w.rotation = Rotation3::new(roll * frame.tangent).into_inner() * w.rotation;
                    w.velocity += 0.05 * frame.lateral - 0.01 * frame.up;
                    w.angular_velocity += yaw_rate * Vector3::z() + 0.2 * frame.tangent;
                    for face in [FlangeFace::Gauge, FlangeFace::Groove] {
                        let gap_at = |dt: f64| contact(&track, side, &moved(&w, dt), face).gap;
                        let dt = 1e-5;
                        let fd = (gap_at(dt) - gap_at(-dt)) / (2.0 * dt);
                        let rate = contact(&track, side, &w, face).gap_rate;
                        assert!(
                            (rate - fd).abs() < 1e-6,
                            "s {s} yaw rate {yaw_rate} {side:?} yaw {yaw} {face:?}: \
                             rate {rate} vs finite difference {fd}"
                        );
                    }
                }
            }
        }
    }

    /// The rail's dash-pot by hand: the right wheel 0.5 mm into its gauge face (beyond the
    /// 0.1 mm ramp), moving outwards at 0.05 m/s: gap rate -0.05 m/s, F_n = k_r 5e-4 + c_r 0.05 =
    /// 7500 + 5000 N; moving inwards, 7500 - 5000 N. Half-way up the ramp (0.05 mm) the dash-pot
    /// counts half: 750 + 2500 N. The groove face, penetrated by inward motion, the same.
    #[test]
    fn rail_damping_by_hand() {
        let track = Track::study();
        let lateral = track.frame(STRAIGHT).lateral;
        for (face, outwards, depth, expected) in [
            (FlangeFace::Gauge, 0.05, 5e-4, 12_500.0),
            (FlangeFace::Gauge, -0.05, 5e-4, 2_500.0),
            (FlangeFace::Gauge, 0.05, 5e-5, 3_250.0),
            (FlangeFace::Groove, -0.05, 5e-4, 12_500.0),
            (FlangeFace::Groove, 0.05, 5e-4, 2_500.0),
        ] {
            // The right wheel: outwards is -y; the groove is reached moving inwards (+y).
            let shift = match face {
                FlangeFace::Gauge => -(FLANGE_CLEARANCE + depth),
                FlangeFace::Groove => GROOVE_CLEARANCE + depth,
            };
            let mut w = wheel(&track, Side::Right, STRAIGHT, 0.0, shift, 0.0);
            w.velocity -= outwards * lateral;
            let f = contact(&track, Side::Right, &w, face);
            let towards_face = if face == FlangeFace::Gauge {
                outwards
            } else {
                -outwards
            };
            assert!((f.gap + depth).abs() < 1e-12, "{face:?}: gap {}", f.gap);
            assert!(
                (f.gap_rate + towards_face).abs() < 1e-12,
                "{face:?}: rate {}",
                f.gap_rate
            );
            assert!(
                (f.normal_force - expected).abs() < 1e-6,
                "{face:?} {outwards} {depth}: {} vs {expected}",
                f.normal_force
            );
        }
    }

    /// Friction by hand for the unyawed right wheel 0.5 mm into its gauge face, moving outwards
    /// at 0.05 m/s: the point lies straight below the contact circle's centre, P - C =
    /// (0, 0.036, -0.33) m, so the material velocity is (7 - 21.875 * 0.33, -0.05, 0) m/s; its
    /// tangent-plane part (normal (0, sin, cos)) is (-0.21875, -0.05 cos^2, 0.05 sin cos), and
    /// the friction is -mu F_n v_t / sqrt(|v_t|^2 + v_eps^2), perpendicular to the normal.
    #[test]
    fn friction_by_hand() {
        let track = Track::study();
        let mut w = wheel(
            &track,
            Side::Right,
            STRAIGHT,
            0.0,
            -(FLANGE_CLEARANCE + 5e-4),
            0.0,
        );
        w.velocity.y -= 0.05;
        let f = contact(&track, Side::Right, &w, FlangeFace::Gauge);
        let (sin_d, cos_d) = FLANGE_ANGLE.sin_cos();
        let offset = GAUGE_FACE_TO_CROWN + FLANGE_CLEARANCE;
        assert!((f.point - (w.position + Vector3::new(0.0, offset, -RHO))).norm() < 1e-12);
        let sliding = Vector3::new(
            7.0 - 7.0 / R0 * RHO,
            -0.05 * cos_d * cos_d,
            0.05 * sin_d * cos_d,
        );
        assert!(
            (f.sliding_velocity - sliding).norm() < 1e-12,
            "{}",
            f.sliding_velocity
        );
        let normal_force = RAIL_LATERAL_STIFFNESS * 5e-4 + RAIL_LATERAL_DAMPING * 0.05;
        let friction = -(FLANGE_FRICTION * normal_force)
            / sliding.norm().hypot(FLANGE_SLIDING_REGULARISATION)
            * sliding;
        let normal = Vector3::new(0.0, sin_d, cos_d);
        let expected = normal_force * normal + friction;
        assert!(
            (f.force - expected).norm() < 1e-9 * expected.norm(),
            "{} vs {expected}",
            f.force
        );
        // And zero friction at zero sliding (smooth regularisation).
        assert_eq!(
            flange_friction(1e4, &Vector3::zeros(), &FlangeParameters::default()),
            Vector3::zeros()
        );
    }

    /// Friction against the sliding of a yawed wheel in the arc: magnitude mu F_n (sliding >>
    /// v_eps), direction against the tangent-plane part of the material velocity computed here
    /// from the twist, perpendicular to the normal.
    #[test]
    fn friction_opposes_sliding_in_the_arc() {
        let track = Track::study();
        let mut w = wheel(&track, Side::Right, ARC, -0.01, -0.004, 0.0);
        w.angular_velocity += (7.0 / 50.0) * Vector3::z();
        let f = contact(&track, Side::Right, &w, FlangeFace::Gauge);
        assert!(f.normal_force > 0.0);
        let velocity = w.velocity + w.angular_velocity.cross(&(f.point - w.position));
        let sliding = velocity - velocity.dot(&f.normal) * f.normal;
        let friction = f.force - f.normal_force * f.normal;
        assert!(friction.dot(&f.normal).abs() < 1e-9 * friction.norm());
        let expected = -(FLANGE_FRICTION * f.normal_force)
            / sliding.norm().hypot(FLANGE_SLIDING_REGULARISATION)
            * sliding;
        assert!((friction - expected).norm() < 1e-9 * expected.norm());
        // Below the rail top the flange point moves backwards (rolling about the tread contact).
        assert!(sliding.dot(&track.frame(ARC).tangent) < 0.0);
    }

    /// The flange height bounds the contact: the unyawed right wheel 0.5 mm into its gauge face
    /// (k_r 5e-4 = 7.5 kN when on the rail) lifted by 15 mm still has its 20 mm flange 5 mm
    /// below the crown and the same force; lifted by 30 mm its tip is 10 mm above the crown:
    /// no force, reported. The groove likewise.
    #[test]
    fn lifted_wheel_has_no_flange_contact() {
        // Also on a canted arc, the wheel rolled with the track plane: depths along its up.
        let mut canted = Track::study();
        canted.cant = 0.05;
        for (track, s) in [(Track::study(), STRAIGHT), (canted, ARC)] {
            for (face, shift) in [
                (FlangeFace::Gauge, -(FLANGE_CLEARANCE + 5e-4)),
                (FlangeFace::Groove, GROOVE_CLEARANCE + 5e-4),
            ] {
                for (lift, depth, force) in [
                    (0.0, 0.020, 7500.0),
                    (0.015, 0.005, 7500.0),
                    (0.030, -0.010, 0.0),
                ] {
                    let mut w = wheel(&track, Side::Right, s, 0.0, shift, lift);
                    // Positive cant turns the track plane by -cant about the tangent (lateral
                    // leans down, up leans left).
                    let cant = Rotation3::new(-track.cant * track.frame(s).tangent);
                    w.rotation = cant.into_inner() * w.rotation;
                    w.velocity = cant * w.velocity;
                    w.angular_velocity = cant * w.angular_velocity;
                    let f = contact(&track, Side::Right, &w, face);
                    assert!(
                        (f.tip_depth - depth).abs() < 1e-12,
                        "{face:?} lift {lift}: {}",
                        f.tip_depth
                    );
                    assert_eq!(f.flange_above_rail(), depth < 0.0);
                    assert!(
                        (f.normal_force - force).abs() < 1e-6,
                        "{face:?} lift {lift}: {}",
                        f.normal_force
                    );
                    assert!(f.gap < 0.0, "still penetrating laterally");
                    if force == 0.0 {
                        assert_eq!(f.force, Vector3::zeros());
                    }
                }
            }
        }
    }
}
