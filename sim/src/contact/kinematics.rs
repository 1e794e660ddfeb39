//! Contact kinematics of a cylindrical tread on a circular rail head (physics.md 3.1): contact
//! point and frame, normal gap, creepages from the material velocity of the wheel at the contact.
//!
//! Geometry: the tread is a cylinder of radius r0 about the axle (wheel frame y); the rail head
//! is a tube of radius R_r about its head-centre line, one head radius below the crown and
//! curved with the track. The contact point and normal are the exact ones of these two
//! surfaces ([`super::tread_geometry`]), also in curves.
//!
//! Creepages (physics.md 3.1): `xi_x = v_P . e1 / v_ref`, `xi_y = v_P . e2 / v_ref`,
//! `xi_sp = (omega . n) / v_ref` with `v_P = v_C + omega x (P - C)` the velocity of the wheel's
//! material point at the contact (the rail is fixed and does not turn). `v_ref` is the pure
//! rolling velocity `v_wr = (omega x (C - P)) . e1` regularised as
//! `sqrt(v_wr^2 + v_reg^2)` with [`CREEPAGE_REGULARISATION_SPEED`]: at 7 m/s the creepages change
//! by 1e-4 relative, at standstill they stay finite (slip velocity / v_reg).

use super::creep::Creepage;
use super::tread_geometry::{TreadGeometry, tread_geometry};
use crate::track::{Side, Track};
use nalgebra::{Matrix3, Vector3};

/// v_reg of the creepage denominator (m/s): see the module documentation.
pub const CREEPAGE_REGULARISATION_SPEED: f64 = 0.1;

/// A wheel's pose and twist, all in the ground frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelState {
    /// Wheel centre (m).
    pub(crate) position: Vector3<f64>,
    /// Columns: the wheel frame's axes in the ground frame; column 1 (y) is the axle.
    pub(crate) rotation: Matrix3<f64>,
    /// Velocity of the wheel centre (m/s).
    pub(crate) velocity: Vector3<f64>,
    /// Angular velocity (rad/s).
    pub angular_velocity: Vector3<f64>,
}

impl WheelState {
    /// From plain arrays, as a model's sensor gives them (model-api `SensorKinematics`):
    /// `rotation` row-major, its columns the wheel axes in the ground frame.
    pub fn from_arrays(
        position: [f64; 3],
        rotation: [f64; 9],
        velocity: [f64; 3],
        angular_velocity: [f64; 3],
    ) -> Self {
        WheelState {
            position: Vector3::from(position),
            rotation: Matrix3::from_row_slice(&rotation),
            velocity: Vector3::from(velocity),
            angular_velocity: Vector3::from(angular_velocity),
        }
    }
    pub(crate) fn axle(&self) -> Vector3<f64> {
        self.rotation.column(1).into_owned()
    }
    /// Velocity of the wheel's material point at `point`.
    pub(crate) fn material_velocity(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity.cross(&(point - self.position))
    }
}

/// Contact frame: `longitudinal` (rolling direction), `lateral`, `normal` (from the rail into the
/// wheel), right-handed, and the contact point on the wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactFrame {
    pub point: Vector3<f64>,
    pub(crate) longitudinal: Vector3<f64>,
    pub(crate) lateral: Vector3<f64>,
    pub(crate) normal: Vector3<f64>,
}

/// Kinematics of the tread contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreadKinematics {
    pub frame: ContactFrame,
    /// Point on the rail head opposite the wheel's contact point.
    pub(crate) rail_point: Vector3<f64>,
    /// Arc length of the contact along the track.
    pub(crate) s: f64,
    /// Normal distance between the surfaces (m); 0 in contact, negative if they overlap.
    pub(crate) normal_gap: f64,
    /// Pure rolling velocity v_wr (m/s), signed along the rolling direction before the frame is
    /// turned to roll forwards (so it is >= 0).
    pub rolling_speed: f64,
    /// Velocity of the wheel's material point at the contact (m/s, ground frame).
    pub slip_velocity: Vector3<f64>,
    /// omega_1n - omega_2n (rad/s).
    pub(crate) normal_angular_velocity: f64,
    pub(crate) creepage: Creepage,
}

/// Tread contact kinematics of a wheel of rolling radius `wheel_radius` on the `side` rail.
pub(crate) fn tread_kinematics(
    wheel: &WheelState,
    wheel_radius: f64,
    track: &Track,
    side: Side,
) -> TreadKinematics {
    let s_hint = track.project(&wheel.position).s;
    let geometry = tread_geometry(
        track,
        side,
        &wheel.position,
        &wheel.axle().normalize(),
        wheel_radius,
        s_hint,
    );
    tread_kinematics_at(wheel, &geometry)
}

/// [`tread_kinematics`] from an already computed contact geometry (the constraint's).
pub(crate) fn tread_kinematics_at(wheel: &WheelState, geometry: &TreadGeometry) -> TreadKinematics {
    let (point, normal) = (geometry.point, geometry.normal);
    let mut longitudinal = geometry.axle.cross(&normal).normalize();
    let mut rolling_speed = wheel
        .angular_velocity
        .cross(&(wheel.position - point))
        .dot(&longitudinal);
    // Roll forwards in the contact frame: turn it half about the normal when rolling backwards.
    if rolling_speed < 0.0 {
        longitudinal = -longitudinal;
        rolling_speed = -rolling_speed;
    }
    let lateral = normal.cross(&longitudinal);
    let slip_velocity = wheel.material_velocity(&point);
    let normal_angular_velocity = wheel.angular_velocity.dot(&normal);
    let reference = rolling_speed.hypot(CREEPAGE_REGULARISATION_SPEED);
    TreadKinematics {
        frame: ContactFrame {
            point,
            longitudinal,
            lateral,
            normal,
        },
        rail_point: geometry.rail_point,
        s: geometry.s,
        normal_gap: geometry.gap,
        rolling_speed,
        slip_velocity,
        normal_angular_velocity,
        creepage: Creepage::new(
            slip_velocity.dot(&longitudinal) / reference,
            slip_velocity.dot(&lateral) / reference,
            normal_angular_velocity / reference,
        ),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::track::Track;
    use nalgebra::Rotation3;

    /// A wheel of radius r0 resting on the `side` rail of `track` at arc length s, yawed by `yaw`
    /// relative to the track and rolling at `speed` with extra slip velocity `slip` (ground) and
    /// extra angular velocity `extra_omega`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn wheel_on_rail(
        track: &Track,
        side: Side,
        s: f64,
        r0: f64,
        yaw: f64,
        speed: f64,
        slip: Vector3<f64>,
        extra_omega: Vector3<f64>,
    ) -> WheelState {
        let frame = track.frame(s);
        let crown = track.rail_crown(s, side);
        let rotation =
            Rotation3::from_axis_angle(&Vector3::z_axis(), frame.heading + yaw).into_inner();
        let forward = rotation.column(0).into_owned();
        let axle = rotation.column(1).into_owned();
        let centre = crown + r0 * Vector3::z();
        // Pure rolling: v_C + omega x (P - C) = 0 with P - C = -r0 z gives omega = (speed / r0) y.
        let omega = (speed / r0) * axle + extra_omega;
        WheelState {
            position: centre,
            rotation,
            velocity: speed * forward + slip,
            angular_velocity: omega,
        }
    }

    #[test]
    fn pure_rolling_has_zero_creepage() {
        let track = Track::study();
        for s in [3.0, 10.0, 40.0] {
            for side in [Side::Left, Side::Right] {
                let w = wheel_on_rail(
                    &track,
                    side,
                    s,
                    0.32,
                    0.0,
                    7.0,
                    Vector3::zeros(),
                    Vector3::zeros(),
                );
                let k = tread_kinematics(&w, 0.32, &track, side);
                assert!(k.normal_gap.abs() < 1e-9, "gap {}", k.normal_gap);
                assert!(k.creepage.longitudinal.abs() < 1e-12 && k.creepage.lateral.abs() < 1e-12);
                assert!((k.rolling_speed - 7.0).abs() < 1e-12);
                // The contact lies on the rail's crown.
                assert!((k.frame.point - track.rail_crown(k.s, side)).norm() < 1e-9);
            }
        }
    }

    #[test]
    fn creepages_from_slip_velocity() {
        let track = Track::study();
        let s = 40.0;
        let frame = track.frame(s);
        // 7 m/s forward; the centre slides 0.014 m/s forward and 0.021 m/s left over the rail:
        // xi_x = 0.014 / 7 = 2e-3, xi_y = 0.021 / 7 = 3e-3 (regularisation 1e-4 relative).
        let slip = 0.014 * frame.tangent + 0.021 * frame.lateral;
        let omega = Vector3::new(0.0, 0.0, 0.35); // yaw rate: spin 0.35 / 7 = 0.05 1/m
        let w = wheel_on_rail(&track, Side::Right, s, 0.32, 0.0, 7.0, slip, omega);
        let k = tread_kinematics(&w, 0.32, &track, Side::Right);
        let scale = 7.0 / 7.0_f64.hypot(CREEPAGE_REGULARISATION_SPEED);
        assert!((k.creepage.longitudinal - 2e-3 * scale).abs() < 1e-12);
        assert!((k.creepage.lateral - 3e-3 * scale).abs() < 1e-12);
        assert!((k.creepage.spin - 0.05 * scale).abs() < 1e-12);
    }

    #[test]
    fn yawed_wheel_lateral_creepage_is_minus_sin_yaw() {
        // A wheel running along the track with its plane yawed by psi: its material point at
        // the contact slides laterally (in its own frame) at -V sin(psi): xi_y = -sin(psi) ... the
        // classical angle-of-attack creepage (here exact, not linearised).
        let track = Track::study();
        let psi = 0.01_f64;
        let s = 2.0;
        let frame = track.frame(s);
        let r0 = 0.32;
        let mut w = wheel_on_rail(
            &track,
            Side::Left,
            s,
            r0,
            psi,
            7.0,
            Vector3::zeros(),
            Vector3::zeros(),
        );
        // The centre moves along the track, not along the wheel's heading.
        w.velocity = 7.0 * frame.tangent;
        // Spin about the axle so that the longitudinal creepage vanishes: omega r0 = V cos psi.
        w.angular_velocity = (7.0 * psi.cos() / r0) * w.axle();
        let k = tread_kinematics(&w, r0, &track, Side::Left);
        let v = 7.0 * psi.cos();
        let reference = v.hypot(CREEPAGE_REGULARISATION_SPEED);
        assert!(k.creepage.longitudinal.abs() < 1e-9);
        assert!(
            (k.creepage.lateral - (-7.0 * psi.sin() / reference)).abs() < 1e-9,
            "{:?}",
            k.creepage
        );
    }
}
