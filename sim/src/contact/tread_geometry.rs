//! Exact geometry of a cylindrical tread on a circular rail head, and the time derivatives of
//! its normal gap: what the tread contact constraint (physics.md 2.2, 4.3) is made of.
//!
//! The tread is the set of points within r0 of the axle line `C + mu a`; the rail head is the
//! set of points within R of its head-centre line `O(s)` (the rail's crown line lowered by R,
//! curved with the track). The gap between two such swept surfaces is the distance between
//! their core lines minus both radii:
//!
//! ```text
//! gap = min_s |w(s)| - r0 - R,    w(s) = (I - a a^T) (O(s) - C)
//! ```
//!
//! exact also in the curve (no locally-straight-rail approximation). The minimum lies where
//! `w . O'(s) = 0` (Newton on s). The normal from the rail into the wheel is `n = -w / |w|`,
//! the wheel's contact point `P = F - r0 n` with `F = C + lambda a` the foot on the axle,
//! `lambda = (O - C) . a`.
//!
//! Derivatives along a motion (C, a) with velocities (v_C, a' = omega x a), the minimum over s
//! being stationary (envelope theorem):
//!
//! ```text
//! gap'  = n . v_F,     v_F = v_C + omega x (lambda a)    (the body point at F; spin drops out)
//! gap'' = n . a_F + |w'_perp|^2 / |w| + w_hat . w'' - (w' . O')^2 / (|w| f_ss)
//! ```
//!
//! with `w'`, `w''` the first and second derivatives of w along the motion at fixed s,
//! `f_ss = |O'|^2 - (a . O')^2 + w . O''` and a_F the acceleration of the body point at F. The
//! three velocity-product terms are [`TreadGeometry::curvature_term`]; for a wheel rolling
//! along a straight rail the second and fourth cancel (each about V^2 / (r0 + R)).

use crate::track::{Side, Track};
use nalgebra::Vector3;

/// Newton on the contact's arc length stops below this step (m).
const ARC_LENGTH_TOLERANCE: f64 = 1e-12;
/// Newton iterations on the arc length; two or three are needed from a projection.
const MAX_ARC_LENGTH_ITERATIONS: usize = 12;

/// The rail's head-centre line at an arc length: the point and its first two derivatives in s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HeadCentreLine {
    pub(crate) point: Vector3<f64>,
    pub(crate) d1: Vector3<f64>,
    pub(crate) d2: Vector3<f64>,
}

/// `O(s) = r(s) + e l(s) + h z` with `l` the level lateral unit vector: `O' = (1 - kappa e) t`,
/// `O'' = -kappa' e t + (1 - kappa e) kappa l` (t' = kappa l, l' = -kappa t).
pub(crate) fn head_centre_line(track: &Track, side: Side, s: f64) -> HeadCentreLine {
    let frame = track.frame(s);
    // Track::rail_head_centre, from the frame already at hand.
    let point = frame.position + track.rail_crown_offset(side) * frame.lateral
        - track.rail_profile.head_radius * frame.up;
    let level_lateral = Vector3::z().cross(&frame.tangent);
    let e = (point - frame.position).dot(&level_lateral);
    let (kappa, kappa_rate) = (frame.curvature, track.curvature_rate(s));
    let stretch = 1.0 - kappa * e;
    HeadCentreLine {
        point,
        d1: stretch * frame.tangent,
        d2: -kappa_rate * e * frame.tangent + stretch * kappa * level_lateral,
    }
}

/// The tread contact of one wheel at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TreadGeometry {
    /// Arc length of the rail point along the track.
    pub(crate) s: f64,
    /// Normal gap (m): 0 in contact, negative when the surfaces overlap.
    pub(crate) gap: f64,
    /// Unit normal from the rail into the wheel.
    pub(crate) normal: Vector3<f64>,
    /// The wheel's contact point.
    pub(crate) point: Vector3<f64>,
    /// The rail's contact point (head surface).
    pub(crate) rail_point: Vector3<f64>,
    /// lambda: the contact's foot on the axle, from the wheel centre along the axle (m).
    pub(crate) axle_offset: f64,
    /// The head-centre line at `s`.
    pub(crate) head: HeadCentreLine,
    /// w = O - F, from the foot on the axle to the head centre.
    pub(crate) w: Vector3<f64>,
    /// The axle direction it was computed for (unit).
    pub(crate) axle: Vector3<f64>,
}

/// The exact contact of a tread of radius `wheel_radius` about the axle line through `centre`
/// along `axle` (unit) on the `side` rail; `s_hint` is an arc length within a metre or so of
/// the contact (the wheel centre's projection).
pub(crate) fn tread_geometry(
    track: &Track,
    side: Side,
    centre: &Vector3<f64>,
    axle: &Vector3<f64>,
    wheel_radius: f64,
    s_hint: f64,
) -> TreadGeometry {
    let perpendicular = |v: Vector3<f64>| v - v.dot(axle) * axle;
    let mut s = s_hint;
    let mut head = head_centre_line(track, side, s);
    for _ in 0..MAX_ARC_LENGTH_ITERATIONS {
        let w = perpendicular(head.point - centre);
        let slope = perpendicular(head.d1).dot(&head.d1) + w.dot(&head.d2);
        let step = -w.dot(&head.d1) / slope;
        if !step.is_finite() {
            break;
        }
        s += step;
        head = head_centre_line(track, side, s);
        if step.abs() < ARC_LENGTH_TOLERANCE {
            break;
        }
    }
    let axle_offset = (head.point - centre).dot(axle);
    let foot = centre + axle_offset * axle;
    let w = head.point - foot;
    let distance = w.norm();
    let normal = -w / distance;
    let head_radius = track.rail_profile.head_radius;
    TreadGeometry {
        s,
        gap: distance - wheel_radius - head_radius,
        normal,
        point: foot - wheel_radius * normal,
        rail_point: head.point + head_radius * normal,
        axle_offset,
        head,
        w,
        axle: *axle,
    }
}

impl TreadGeometry {
    /// `r = lambda a`: the foot on the axle relative to the wheel centre.
    pub(crate) fn foot_offset(&self) -> Vector3<f64> {
        self.axle_offset * self.axle
    }

    /// d(gap)/dt = n . v_F for a wheel moving with centre velocity `velocity` and angular
    /// velocity `omega` (the rail is fixed).
    pub(crate) fn gap_rate(&self, velocity: &Vector3<f64>, omega: &Vector3<f64>) -> f64 {
        self.normal
            .dot(&(velocity + omega.cross(&self.foot_offset())))
    }

    /// The velocity-product part of d2(gap)/dt2 beyond `n . a_F` (module documentation):
    /// `gap'' = n . a_F + curvature_term`.
    pub(crate) fn curvature_term(&self, velocity: &Vector3<f64>, omega: &Vector3<f64>) -> f64 {
        let a = &self.axle;
        let a_rate = omega.cross(a);
        // d = O - C at fixed s, moving at -v_C; w = d - (a . d) a.
        let d = self.w + self.foot_offset();
        let g_rate = a_rate.dot(&d) - a.dot(velocity);
        let w1 = -velocity - g_rate * a - self.axle_offset * a_rate;
        let w2 = 2.0 * a_rate.dot(velocity) * a - 2.0 * g_rate * a_rate;
        let distance = self.w.norm();
        let w_hat = self.w / distance;
        let across = w1.norm_squared() - w_hat.dot(&w1).powi(2);
        let o1 = &self.head.d1;
        let f_ss = o1.norm_squared() - a.dot(o1).powi(2) + self.w.dot(&self.head.d2);
        across / distance + w_hat.dot(&w2) - w1.dot(o1).powi(2) / (distance * f_ss)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    /// A wheel pose near the `side` rail at arc length s: yawed, rolled, shifted, lifted.
    fn pose(
        track: &Track,
        side: Side,
        s: f64,
        yaw: f64,
        roll: f64,
        shift: f64,
        lift: f64,
    ) -> (Vector3<f64>, Rotation3<f64>) {
        let frame = track.frame(s);
        let rotation = Rotation3::from_axis_angle(&Vector3::z_axis(), frame.heading + yaw)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), roll);
        let centre =
            track.rail_crown(s, side) + (0.32 + lift) * Vector3::z() + shift * frame.lateral;
        (centre, rotation)
    }

    /// Brute force: the smallest distance between the tread circle's points and the rail head,
    /// sampled densely around the wheel and along the axle.
    fn brute_force_gap(
        track: &Track,
        side: Side,
        centre: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        s_hint: f64,
    ) -> f64 {
        let axle = rotation * Vector3::y();
        let mut best = f64::INFINITY;
        for i in -200..=200 {
            let angle = i as f64 * 2e-4; // +-0.04 rad around the lowest point
            for j in -60..=60 {
                let along = j as f64 * 1e-3; // +-60 mm along the axle
                let radial = Rotation3::from_axis_angle(&Unit::new_normalize(axle), angle)
                    * (rotation * -Vector3::z());
                let p = centre + along * axle + 0.32 * radial;
                // Distance of p from the head surface: distance to the head-centre line minus R.
                let mut s = s_hint;
                for _ in 0..6 {
                    let h = head_centre_line(track, side, s);
                    s += (p - h.point).dot(&h.d1) / h.d1.norm_squared();
                }
                let h = head_centre_line(track, side, s);
                best = best.min((p - h.point).norm() - track.rail_profile.head_radius);
            }
        }
        best
    }

    /// The head-centre line and its derivatives: the track's own rail head centre, and central
    /// differences of it, on the straight, in the transition and in the arc, both rails.
    #[test]
    fn head_centre_line_and_its_derivatives() {
        let track = Track::study();
        for side in [Side::Left, Side::Right] {
            for s in [3.0, 9.0, 12.5, 40.0] {
                let h = head_centre_line(&track, side, s);
                assert!((h.point - track.rail_head_centre(s, side)).norm() < 1e-12);
                let d = 1e-4;
                let (a, b) = (
                    track.rail_head_centre(s + d, side),
                    track.rail_head_centre(s - d, side),
                );
                let d1 = (a - b) / (2.0 * d);
                let d2 = (a - 2.0 * h.point + b) / (d * d);
                assert!((h.d1 - d1).norm() < 1e-8, "{side:?} s {s}: O'");
                assert!((h.d2 - d2).norm() < 1e-5, "{side:?} s {s}: O''");
            }
        }
    }

    #[test]
    fn gap_is_the_distance_between_the_surfaces() {
        let track = Track::study();
        for (side, s, yaw, roll, shift, lift) in [
            (Side::Left, 3.0, 0.0, 0.0, 0.0, 0.0),
            (Side::Right, 3.0, 0.02, 0.003, -0.004, 1e-3),
            (Side::Right, 10.0, -0.03, -0.002, 0.006, -2e-4),
            (Side::Left, 40.0, 0.035, 0.004, 0.003, 5e-4),
            (Side::Right, 40.0, 0.035, 0.004, -0.005, 5e-4),
        ] {
            let (centre, rotation) = pose(&track, side, s, yaw, roll, shift, lift);
            let g = tread_geometry(&track, side, &centre, &(rotation * Vector3::y()), 0.32, s);
            let brute = brute_force_gap(&track, side, &centre, &rotation, s);
            // Sampling steps of 0.2 mrad around the wheel and 1 mm along the axle miss the
            // minimum by at most (0.5 mm)^2 / (2 R) = 6e-7 m (the head's curvature 1/R dominates).
            assert!(
                (g.gap - brute).abs() < 1e-6 && g.gap <= brute + 1e-12,
                "{side:?} s {s}: {} vs {brute}",
                g.gap
            );
            // The contact points are a gap apart along the normal, on both surfaces.
            assert!(((g.point - g.rail_point) - g.gap * g.normal).norm() < 1e-12);
            assert!(
                ((g.point - centre).norm_squared() - g.axle_offset.powi(2) - 0.32 * 0.32).abs()
                    < 1e-12
            );
            assert!(g.normal.dot(&(rotation * Vector3::y())).abs() < 1e-12);
        }
        // A centred, level wheel on straight track touches the crown, gap zero.
        let (centre, rotation) = pose(&track, Side::Left, 3.0, 0.0, 0.0, 0.0, 0.0);
        let g = tread_geometry(
            &track,
            Side::Left,
            &centre,
            &(rotation * Vector3::y()),
            0.32,
            3.0,
        );
        assert!(
            g.gap.abs() < 1e-14 && (g.point - track.rail_crown(3.0, Side::Left)).norm() < 1e-12
        );
    }

    /// gap' and gap'' against finite differences of the gap along a rigid motion with
    /// translation, yaw, roll and spin rates, in the straight, the transition and the arc.
    #[test]
    fn derivatives_match_finite_differences_of_the_gap() {
        let track = Track::study();
        for (side, s) in [
            (Side::Left, 3.0),
            (Side::Right, 10.5),
            (Side::Left, 40.0),
            (Side::Right, 40.0),
        ] {
            let (c0, r0) = pose(&track, side, s, 0.03, 0.002, 0.004, 3e-4);
            let frame = track.frame(s);
            let v0 = 7.0 * frame.tangent + 0.05 * frame.lateral - 0.02 * Vector3::z();
            let acc = Vector3::new(0.3, -1.1, 0.4);
            let omega = Vector3::new(0.1, 0.0, 0.35) + 21.0 * (r0 * Vector3::y());
            let alpha = Vector3::new(-0.5, 2.0, 0.7);
            // Motion: C(t) = c0 + v0 t + acc t^2 / 2, R(t) = exp([omega t + alpha t^2 / 2]) R0.
            let at = |t: f64| {
                let rot = Rotation3::new(omega * t + 0.5 * alpha * t * t) * r0;
                let c = c0 + v0 * t + 0.5 * acc * t * t;
                tread_geometry(&track, side, &c, &(rot * Vector3::y()), 0.32, s).gap
            };
            let g = tread_geometry(&track, side, &c0, &(r0 * Vector3::y()), 0.32, s);
            // Central differences: truncation h^2 V^3 / (6 rho^2) ~ 1e-7 m/s for the rate,
            // h^2 V^4 / (12 rho^3) ~ 6e-7 m/s^2 for the second derivative (rho = r0 + R).
            let h = 2e-5;
            let rate_fd = (at(h) - at(-h)) / (2.0 * h);
            assert!(
                (g.gap_rate(&v0, &omega) - rate_fd).abs() < 1e-6,
                "{side:?} s {s}: rate {} vs {rate_fd}",
                g.gap_rate(&v0, &omega)
            );
            // a_F of the body point at F under this motion: acc + alpha' x r + omega x (omega x r),
            // with the angular acceleration of exp([omega t + alpha t^2/2]) at t = 0 being alpha.
            let r = g.foot_offset();
            let a_f = acc + alpha.cross(&r) + omega.cross(&omega.cross(&r));
            let second = g.normal.dot(&a_f) + g.curvature_term(&v0, &omega);
            let second_fd = (at(h) - 2.0 * at(0.0) + at(-h)) / (h * h);
            assert!(
                (second - second_fd).abs() < 1e-5,
                "{side:?} s {s}: gap'' {second} vs {second_fd}"
            );
        }
    }

    /// A wheel rolling along its rail without lateral motion keeps its gap: gap'' = 0 also in
    /// the arc (the terms of about V^2 / (r0 + R) = 94 m/s^2 cancel to rounding).
    #[test]
    fn rolling_along_the_rail_keeps_the_gap() {
        let track = Track::study();
        let s = 40.0;
        let frame = track.frame(s);
        let (centre, rotation) = pose(&track, Side::Right, s, 0.0, 0.0, 0.0, 0.0);
        let g = tread_geometry(
            &track,
            Side::Right,
            &centre,
            &(rotation * Vector3::y()),
            0.32,
            s,
        );
        // Centre on a circle about the curve's centre: v = V t, rotating at V kappa_c about z.
        let radius = 1.0 / frame.curvature - (centre - frame.position).dot(&frame.lateral);
        let speed = 7.0;
        let v = speed * frame.tangent;
        let (yaw_rate, spin) = (speed / radius, speed / 0.32);
        let axle = rotation * Vector3::y();
        let omega = yaw_rate * Vector3::z() + spin * axle;
        // The spin axis turns with the yaw: alpha = spin * yaw_rate (z x a).
        let alpha = spin * yaw_rate * Vector3::z().cross(&axle);
        let a_c = (speed * speed / radius) * frame.lateral;
        let r = g.foot_offset();
        let a_f = a_c + alpha.cross(&r) + omega.cross(&omega.cross(&r));
        assert!(g.gap_rate(&v, &omega).abs() < 1e-12);
        assert!((g.normal.dot(&a_f) + g.curvature_term(&v, &omega)).abs() < 1e-10);
    }
}
