//! A lower bound of a flange face's gap near a pose where it was evaluated exactly. Most faces
//! are millimetres from their rail most of the time (the groove faces always, the gauge faces
//! of all but the curve's outer leading wheel); their exact geometry (the touch point on the
//! rail, two track frames and a foot search, a fifth of a vehicle evaluation for eight faces)
//! is needed only where the gap may be closing. Away from that the bound stands for the gap:
//! positive, so no force, and a lower bound, so an event function that changes sign where the
//! exact one does (it is exact again before it reaches [`SKIP_MARGIN`]).
//!
//! The gap depends on the wheel's pose relative to the track, not on its spin (the wheel is a
//! body of revolution): on the centre's offsets and the axle's direction in the track frame at
//! the tread contact's arc length, and on the track's curvature there. Its change is bounded
//! by a rigid motion's largest displacement of the face's points (within [`FACE_REACH`] of the
//! centre), measured laterally; see [`GapReference::lower_bound`].

use super::flange::FlangeContact;
use super::kinematics::WheelState;
use crate::track::TrackFrame;
use nalgebra::Vector3;

/// A face is evaluated exactly when its bound is below this (m): a millimetre, a few times
/// what the bound loses over one integration step of the study.
pub(crate) const SKIP_MARGIN: f64 = 1e-3;
/// The face's points lie within this of the wheel centre (m): the study's 0.32 m wheels with
/// 0.02 m flanges, the contact circle within 0.1 m of the centre plane, rounded up.
pub(crate) const FACE_REACH: f64 = 0.5;
/// The contact point's lead ahead of the axle and the tread contact's offset from the centre
/// stay within this (m): a change of curvature dk bends the rail there by at most
/// `LEAD_REACH^2 / 2 * dk` laterally.
pub(crate) const LEAD_REACH: f64 = 0.3;

/// A wheel's pose relative to the track: its centre's offsets (tangent, lateral, up) and its
/// axle in the track frame, and the track's curvature there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PoseOnTrack {
    centre: Vector3<f64>,
    axle: Vector3<f64>,
    curvature: f64,
}

impl PoseOnTrack {
    /// `wheel` in the track frame `frame` (at an arc length near the wheel's).
    pub(crate) fn new(wheel: &WheelState, frame: &TrackFrame) -> Self {
        let in_frame = |v: Vector3<f64>| {
            Vector3::new(
                v.dot(&frame.tangent),
                v.dot(&frame.lateral),
                v.dot(&frame.up),
            )
        };
        PoseOnTrack {
            centre: in_frame(wheel.position - frame.position),
            axle: in_frame(wheel.rotation.column(1).into_owned()),
            curvature: frame.curvature,
        }
    }
}

/// A face's exact evaluation at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GapReference {
    pub(crate) pose: PoseOnTrack,
    pub(crate) contact: FlangeContact,
}

impl GapReference {
    /// The face at `now` without its exact geometry, if the bound there is above
    /// [`SKIP_MARGIN`]: the reference's evaluation with the bound for its gap (its force was
    /// zero, the gap then being larger still; the other fields are the reference's).
    pub(crate) fn contact_at(&self, now: &PoseOnTrack) -> Option<FlangeContact> {
        let bound = self.lower_bound(now);
        (bound > SKIP_MARGIN).then_some(FlangeContact {
            gap: bound,
            ..self.contact
        })
    }

    /// A lower bound of the face's gap at `now`: the reference gap less the most the face can
    /// have moved towards the rail. The centre's lateral and vertical moves count fully (the
    /// gap is lateral; a vertical move shifts the inclined flange by at most its cotangent, below
    /// one); a move along the track by at most a tenth (the rail's turning over it, below
    /// 0.02 rad per metre in the study's 50 m curve, at the face's reach); a turn of the axle by
    /// the face's reach; a change of curvature by the rail's bend over the lead.
    pub(crate) fn lower_bound(&self, now: &PoseOnTrack) -> f64 {
        let moved = now.centre - self.pose.centre;
        let change = moved.y.abs()
            + moved.z.abs()
            + 0.1 * moved.x.abs()
            + FACE_REACH * (now.axle - self.pose.axle).norm()
            + 0.5 * LEAD_REACH * LEAD_REACH * (now.curvature - self.pose.curvature).abs();
        self.contact.gap - change
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::flange::flange_contact_near;
    use crate::contact::{FlangeFace, FlangeParameters, GrooveParameters};
    use crate::track::{Side, Track};
    use nalgebra::Rotation3;

    /// A study wheel (r = 0.32 m) at arc length s on the `side` rail, yawed, rolled, shifted
    /// laterally and lifted, spun by `spin`.
    fn wheel(track: &Track, side: Side, s: f64, pose: [f64; 5]) -> WheelState {
        let [yaw, roll, shift, lift, spin] = pose;
        let frame = track.frame(s);
        let rotation = (Rotation3::from_axis_angle(&Vector3::z_axis(), frame.heading + yaw)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), roll)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), spin))
        .into_inner();
        WheelState {
            position: track.rail_crown(s, side) + (0.32 + lift) * frame.up + shift * frame.lateral,
            rotation,
            velocity: 7.0 * frame.tangent,
            angular_velocity: Vector3::zeros(),
        }
    }

    /// Against the exact gaps of both faces of both wheels of an axle, at poses around centred
    /// ones on the straight, in the transition and in the arc: the bound from any pose is never
    /// above the exact gap at any other pose within a few millimetres and milliradians (the
    /// moves of one integration step and more), and loses at most three times what the gap
    /// changed by plus what the moves' size allows.
    #[test]
    fn the_bound_is_below_the_exact_gap_at_nearby_poses() {
        let track = Track::study();
        let (flange, groove) = (FlangeParameters::default(), GrooveParameters::default());
        let mut state = 99u64;
        let mut random = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut checked, mut skipped) = (0, 0);
        for s in [3.0, 10.0, 14.0, 40.0] {
            for side in [Side::Left, Side::Right] {
                for face in [FlangeFace::Gauge, FlangeFace::Groove] {
                    let exact = |w: &WheelState, s_hint: f64| {
                        let c = flange_contact_near(
                            w, s_hint, 0.32, &track, side, face, &flange, &groove,
                        );
                        (c, PoseOnTrack::new(w, &track.frame(s_hint)))
                    };
                    for _ in 0..50 {
                        let base = [
                            0.01 * random(),
                            0.002 * random(),
                            0.004 * random(),
                            0.0005 * random(),
                            3.0 * random(),
                        ];
                        let moved = [
                            base[0] + 0.005 * random(),
                            base[1] + 0.002 * random(),
                            base[2] + 0.003 * random(),
                            base[3] + 0.0005 * random(),
                            base[4] + 3.0 * random(),
                        ];
                        let ds = 0.05 * random();
                        let (c0, pose0) = exact(&wheel(&track, side, s, base), s);
                        let (c1, pose1) = exact(&wheel(&track, side, s + ds, moved), s + ds);
                        let (gap0, gap1) = (c0.gap, c1.gap);
                        let reference = GapReference {
                            pose: pose0,
                            contact: c0,
                        };
                        let bound = reference.lower_bound(&pose1);
                        // Where the bound stands for the face, the exact force is zero.
                        if let Some(c) = reference.contact_at(&pose1) {
                            assert_eq!((c.gap, c1.normal_force), (bound, 0.0));
                            skipped += 1;
                        }
                        assert!(
                            bound <= gap1 + 1e-12,
                            "s {s} {side:?} {face:?}: bound {bound} above the gap {gap1} \
                             (from {gap0}, poses {base:?} -> {moved:?}, ds {ds})"
                        );
                        assert!(
                            gap1 - bound < 3.0 * (gap1 - gap0).abs() + 0.02,
                            "{gap0} -> {gap1}: bound {bound}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 800);
        assert!(skipped > 100, "{skipped} of {checked} bounded");
    }

    /// The spin does not enter (the wheel is a body of revolution): a spun wheel's bound from
    /// the unspun one's reference is the reference gap itself.
    #[test]
    fn the_spin_leaves_the_pose_on_track_unchanged() {
        let track = Track::study();
        let frame = track.frame(20.0);
        let spun = |spin| wheel(&track, Side::Right, 20.0, [0.01, 0.001, 0.002, 0.0, spin]);
        let at = |spin| PoseOnTrack::new(&spun(spin), &frame);
        let (flange, groove) = (FlangeParameters::default(), GrooveParameters::default());
        let contact = flange_contact_near(
            &spun(0.0),
            20.0,
            0.32,
            &track,
            Side::Right,
            FlangeFace::Gauge,
            &flange,
            &groove,
        );
        let gap = contact.gap;
        assert!(gap > 2e-3, "{gap}");
        let reference = GapReference {
            pose: at(0.0),
            contact,
        };
        assert!((reference.lower_bound(&at(2.5)) - gap).abs() < 1e-15);
        // A lateral move of 1 mm loses exactly 1 mm; one that leaves less than the margin
        // needs the exact geometry.
        let mut moved = at(0.0);
        moved.centre.y += 1e-3;
        assert!((reference.lower_bound(&moved) - (gap - 1e-3)).abs() < 1e-15);
        moved.centre.y += gap - 1e-3 - SKIP_MARGIN;
        assert_eq!(reference.contact_at(&moved), None);
        // Exactly at the margin the face is evaluated (2 mm less 1 mm is 1 mm in floating point).
        let mut centred = at(0.0);
        centred.centre = Vector3::zeros();
        let at_margin = GapReference {
            pose: centred,
            contact: FlangeContact {
                gap: 2.0 * SKIP_MARGIN,
                ..contact
            },
        };
        let mut moved = centred;
        moved.centre.y = SKIP_MARGIN;
        assert_eq!(at_margin.lower_bound(&moved), SKIP_MARGIN);
        assert_eq!(at_margin.contact_at(&moved), None);
        // Each kind of move loses what the bound's comment says: along the track a tenth, a
        // turn of the axle the face's reach, a change of curvature the rail's bend over the lead.
        let loss = |change: &dyn Fn(&mut PoseOnTrack)| {
            let mut p = centred;
            change(&mut p);
            2.0 * SKIP_MARGIN - at_margin.lower_bound(&p)
        };
        assert!((loss(&|p| p.centre.x = 0.01) - 1e-3).abs() < 1e-15);
        assert!((loss(&|p| p.centre.z = -2e-3) - 2e-3).abs() < 1e-15);
        let turned = |p: &mut PoseOnTrack| p.axle += Vector3::new(0.0, 0.0, 1e-3);
        assert!((loss(&turned) - FACE_REACH * 1e-3).abs() < 1e-15);
        let bent = |p: &mut PoseOnTrack| p.curvature += 0.02;
        assert!((loss(&bent) - 0.5 * LEAD_REACH * LEAD_REACH * 0.02).abs() < 1e-15);
    }
}
