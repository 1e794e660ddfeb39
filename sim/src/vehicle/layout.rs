//! Which coordinates, sensors and parameters of a compiled bogie model play which part in the
//! vehicle: the wheels, the driven track frames, the bodies reported, and what the static load
//! check reads. Names only; the numbers come from the model (its runtime parameters and sensors),
//! so that nothing is written twice.

use crate::track::Side;

/// One wheel: its name in the outputs, its centre sensor (on the spinning body), its rail, the
/// runtime parameter holding its rolling radius and its spin coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelLayout {
    /// `fl`, `fr`, `rl`, `rr`: front/rear, left/right in the direction of travel.
    pub name: &'static str,
    pub(crate) sensor: &'static str,
    pub side: Side,
    pub(crate) radius_parameter: &'static str,
    pub(crate) spin: &'static str,
}

/// A massless frame the runtime drives along the track centre line (parts/track_frame.toml).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrackFrameLayout {
    pub(crate) x: &'static str,
    pub(crate) y: &'static str,
    pub(crate) heading: &'static str,
    /// The runtime parameter giving this frame's arc length ahead of A (`None`: A's own frame).
    pub(crate) ahead_of_a: Option<&'static str>,
}

/// A body reported in bodies.csv, by the sensor at its centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyLayout {
    pub name: &'static str,
    pub(crate) sensor: &'static str,
    /// Spins about its y axis (wheels, wheelsets): its angles are yaw-roll-spin (z-x-y), so the
    /// spin angle may grow without the angles flipping.
    pub(crate) spins: bool,
}

/// The parts of a bogie model the vehicle needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleLayout {
    pub model: &'static str,
    pub description: &'static str,
    pub wheels: [WheelLayout; 4],
    pub(crate) track_frames: [TrackFrameLayout; 2],
    pub(crate) bodies: &'static [BodyLayout],
    /// Static load check (docs/models.md): the bias of the frame's vertical coordinate at rest is
    /// the weight of the frame and everything under it; the bias of the coach's pitch about A,
    /// over the lever from A to B, is the coach's share at B.
    pub(crate) frame_vertical: &'static str,
    pub(crate) coach_pitch: &'static str,
    pub(crate) point_a: &'static str,
    pub(crate) point_b: &'static str,
}

const TRACK_FRAMES: [TrackFrameLayout; 2] = [
    TrackFrameLayout {
        x: "a_track_x",
        y: "a_track_y",
        heading: "a_track_heading",
        ahead_of_a: None,
    },
    TrackFrameLayout {
        x: "bogie_track_x",
        y: "bogie_track_y",
        heading: "bogie_track_heading",
        ahead_of_a: Some("a_to_bogie"),
    },
];

const fn wheel(
    name: &'static str,
    sensor: &'static str,
    side: Side,
    spin: &'static str,
) -> WheelLayout {
    sized_wheel(name, sensor, side, spin, "wheel_radius")
}

const fn sized_wheel(
    name: &'static str,
    sensor: &'static str,
    side: Side,
    spin: &'static str,
    radius_parameter: &'static str,
) -> WheelLayout {
    WheelLayout {
        name,
        sensor,
        side,
        radius_parameter,
        spin,
    }
}

const fn body(name: &'static str, sensor: &'static str, spins: bool) -> BodyLayout {
    BodyLayout {
        name,
        sensor,
        spins,
    }
}

/// BW: two wheelsets, one spin per axle.
pub(crate) const BW: VehicleLayout = VehicleLayout {
    model: "bw",
    description: "bogie on wheelsets",
    wheels: [
        wheel("fl", "front_left_wheel", Side::Left, "front_spin"),
        wheel("fr", "front_right_wheel", Side::Right, "front_spin"),
        wheel("rl", "rear_left_wheel", Side::Left, "rear_spin"),
        wheel("rr", "rear_right_wheel", Side::Right, "rear_spin"),
    ],
    track_frames: TRACK_FRAMES,
    bodies: &[
        body("coach", "coach", false),
        body("frame", "frame", false),
        body("front_wheelset", "front_wheelset", true),
        body("rear_wheelset", "rear_wheelset", true),
    ],
    frame_vertical: "frame_z",
    coach_pitch: "coach_pitch",
    point_a: "point_a",
    point_b: "point_b",
};

/// BI: locked axles, one spin per wheel.
pub(crate) const BI: VehicleLayout = VehicleLayout {
    model: "bi",
    description: "bogie on independent wheels",
    wheels: [
        wheel("fl", "front_left_wheel", Side::Left, "front_left_spin"),
        wheel("fr", "front_right_wheel", Side::Right, "front_right_spin"),
        wheel("rl", "rear_left_wheel", Side::Left, "rear_left_spin"),
        wheel("rr", "rear_right_wheel", Side::Right, "rear_right_spin"),
    ],
    track_frames: TRACK_FRAMES,
    bodies: &[
        body("coach", "coach", false),
        body("frame", "frame", false),
        body("front_axle", "front_axle", false),
        body("rear_axle", "rear_axle", false),
        body("front_left_wheel", "front_left_wheel", true),
        body("front_right_wheel", "front_right_wheel", true),
        body("rear_left_wheel", "rear_left_wheel", true),
        body("rear_right_wheel", "rear_right_wheel", true),
    ],
    frame_vertical: "frame_z",
    coach_pitch: "coach_pitch",
    point_a: "point_a",
    point_b: "point_b",
};

/// BA: the articulated bogie, big front and small rear independent wheels on steered carriers.
pub(crate) const BA: VehicleLayout = VehicleLayout {
    model: "ba",
    description: "articulated bogie",
    wheels: [
        sized_wheel(
            "fl",
            "front_left_wheel",
            Side::Left,
            "front_left_spin",
            "front_wheel_radius",
        ),
        sized_wheel(
            "fr",
            "front_right_wheel",
            Side::Right,
            "front_right_spin",
            "front_wheel_radius",
        ),
        sized_wheel(
            "rl",
            "rear_left_wheel",
            Side::Left,
            "rear_left_spin",
            "rear_wheel_radius",
        ),
        sized_wheel(
            "rr",
            "rear_right_wheel",
            Side::Right,
            "rear_right_spin",
            "rear_wheel_radius",
        ),
    ],
    track_frames: TRACK_FRAMES,
    bodies: &[
        body("coach", "coach", false),
        body("frame", "frame", false),
        body("front_carrier", "front_carrier", false),
        body("rear_carrier", "rear_carrier", false),
        body("front_left_wheel", "front_left_wheel", true),
        body("front_right_wheel", "front_right_wheel", true),
        body("rear_left_wheel", "rear_left_wheel", true),
        body("rear_right_wheel", "rear_right_wheel", true),
        body("front_drawbar", "front_drawbar", false),
        body("rear_drawbar", "rear_drawbar", false),
        body("front_hanger", "front_hanger", false),
        body("rear_hanger", "rear_hanger", false),
        body("front_lever", "front_lever", false),
        body("rear_lever", "rear_lever", false),
    ],
    frame_vertical: "frame_z",
    coach_pitch: "coach_pitch",
    point_a: "point_a",
    point_b: "point_b",
};

/// Every bogie the study compares, in the order `tram run` runs them.
pub(crate) const ALL: &[VehicleLayout] = &[BW, BI, BA];

/// The layout of a compiled-in bogie model.
pub fn layout(model: &str) -> Option<&'static VehicleLayout> {
    ALL.iter().find(|l| l.model == model)
}
