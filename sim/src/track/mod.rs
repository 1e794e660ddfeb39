//! Track geometry: a centre line made of straight, transition (clothoid) and circular segments,
//! with gauge, rail profile and cant.
//!
//! Frame: x forward, y left, z up (ground); heading measured from x towards y; curvature positive
//! for a left-hand curve. The centre line lies in the plane z = 0; the rails' crowns lie at
//! `±(gauge/2 + gauge face to crown)` from it, in the track plane (tilted by the cant about the
//! centre line; the cant is 0 in the study).
//!
//! Positions in a clothoid are integrated with 8-point Gauss-Legendre quadrature per panel, the
//! panels short enough (at most 0.1 rad of heading change) that the error is at rounding level.
//! Beyond the ends the track continues as its first or last segment does (a straight before the
//! start, the last segment's curvature after the end), so callers near the ends need no special
//! case.

mod index;

use index::SegmentIndex;
use model_api::trig::sin_cos;
use nalgebra::{Vector2, Vector3};

/// Standard gauge (m), physics.md 5.1.
pub const STANDARD_GAUGE: f64 = 1.435;
/// Rail head transverse radius (m), physics.md 5.2.
pub(crate) const STUDY_RAIL_HEAD_RADIUS: f64 = 0.2;
/// Lateral distance from the rail's gauge face (where the gauge is measured) to the crown of its
/// head (m). Chosen so that the crowns lie 1.500 m apart, the contact base `2 b0 = 1.5 m`
/// commonly used for standard-gauge wheelset models; the study does not give it.
pub const GAUGE_FACE_TO_CROWN: f64 = 0.0325;
/// The study's straight before the transition (m), physics.md 5.3.
pub(crate) const STUDY_STRAIGHT_LENGTH: f64 = 7.0;
/// The study's transition (m): about 1 s at 7 m/s (physics.md 5.2).
pub(crate) const STUDY_TRANSITION_LENGTH: f64 = 7.0;
/// The study's curve radius (m), left-hand.
pub(crate) const STUDY_CURVE_RADIUS: f64 = 50.0;
/// Length of the study's circular arc (m): at least 8 s at 7 m/s (56 m) from the start, plus the
/// coach's length and margin: 100 m (16 s of running in the arc alone).
pub(crate) const STUDY_ARC_LENGTH: f64 = 100.0;

/// The cross-section of a rail head: a circle of radius `head_radius` whose top is the crown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RailProfile {
    /// Transverse radius of the head (m).
    pub(crate) head_radius: f64,
    /// Lateral distance from the gauge face to the crown (m).
    pub(crate) gauge_face_to_crown: f64,
}

impl RailProfile {
    /// The study's rail head (physics.md 5.2).
    pub(crate) fn study() -> Self {
        RailProfile {
            head_radius: STUDY_RAIL_HEAD_RADIUS,
            gauge_face_to_crown: GAUGE_FACE_TO_CROWN,
        }
    }
}

/// Left or right, looking in the direction of increasing arc length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// +1 on the left, -1 on the right (the sign of the lateral offset y).
    pub(crate) fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// The kind of a segment; curvatures positive to the left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SegmentKind {
    Straight,
    /// Curvature linear in arc length from `start_curvature` to `end_curvature` (1/m).
    Transition {
        start_curvature: f64,
        end_curvature: f64,
    },
    /// Constant curvature (1/m): `1/radius` to the left, `-1/radius` to the right.
    Arc {
        curvature: f64,
    },
}

/// One segment of the centre line, with its start pose (filled in by the builder).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segment {
    pub(crate) kind: SegmentKind,
    pub(crate) length: f64,
    /// Arc length at the segment's start.
    pub(crate) start_s: f64,
    pub(crate) start_position: Vector2<f64>,
    pub(crate) start_heading: f64,
}

impl Segment {
    fn curvature_at(&self, sigma: f64) -> f64 {
        match self.kind {
            SegmentKind::Straight => 0.0,
            SegmentKind::Arc { curvature } => curvature,
            SegmentKind::Transition {
                start_curvature,
                end_curvature,
            } => start_curvature + (end_curvature - start_curvature) * sigma / self.length,
        }
    }

    fn heading_at(&self, sigma: f64) -> f64 {
        match self.kind {
            SegmentKind::Straight => self.start_heading,
            SegmentKind::Arc { curvature } => self.start_heading + curvature * sigma,
            SegmentKind::Transition {
                start_curvature,
                end_curvature,
            } => {
                self.start_heading
                    + start_curvature * sigma
                    + 0.5 * (end_curvature - start_curvature) * sigma * sigma / self.length
            }
        }
    }

    /// Past the end of a final transition the track continues at its end curvature: that arc
    /// (unbounded), starting where the transition ends. Other segments continue as themselves.
    fn continuation(&self) -> Option<Segment> {
        match self.kind {
            SegmentKind::Transition { end_curvature, .. } => Some(Segment {
                kind: SegmentKind::Arc {
                    curvature: end_curvature,
                },
                length: f64::INFINITY,
                start_s: self.start_s + self.length,
                start_position: self.position_at(self.length),
                start_heading: self.heading_at(self.length),
            }),
            _ => None,
        }
    }

    /// Position, heading and its sine and cosine at `sigma`, with as few trigonometric
    /// evaluations as the segment needs (one on a straight, two on an arc): the track frame is
    /// evaluated tens of times per right-hand side of a vehicle.
    fn pose_at(&self, sigma: f64) -> (Vector2<f64>, f64, f64, f64) {
        let theta0 = self.start_heading;
        match self.kind {
            SegmentKind::Arc { curvature } if curvature.abs() >= 1e-12 => {
                let theta = theta0 + curvature * sigma;
                let ((sin0, cos0), (sin, cos)) = (sin_cos(theta0), sin_cos(theta));
                let p = self.start_position + Vector2::new(sin - sin0, cos0 - cos) / curvature;
                (p, theta, sin, cos)
            }
            SegmentKind::Straight | SegmentKind::Arc { .. } => {
                let (sin0, cos0) = sin_cos(theta0);
                let p = self.start_position + sigma * Vector2::new(cos0, sin0);
                (p, theta0, sin0, cos0)
            }
            SegmentKind::Transition { .. } => {
                let heading = self.heading_at(sigma);
                let (sin, cos) = sin_cos(heading);
                (
                    self.start_position + self.integrate_tangent(sigma),
                    heading,
                    sin,
                    cos,
                )
            }
        }
    }

    /// Position at `sigma` from the segment's start (sigma may lie outside [0, length]).
    fn position_at(&self, sigma: f64) -> Vector2<f64> {
        let theta0 = self.start_heading;
        match self.kind {
            SegmentKind::Straight => {
                self.start_position + sigma * Vector2::new(theta0.cos(), theta0.sin())
            }
            SegmentKind::Arc { curvature } if curvature.abs() < 1e-12 => {
                self.start_position + sigma * Vector2::new(theta0.cos(), theta0.sin())
            }
            SegmentKind::Arc { curvature } => {
                let theta = theta0 + curvature * sigma;
                self.start_position
                    + Vector2::new(theta.sin() - theta0.sin(), theta0.cos() - theta.cos())
                        / curvature
            }
            SegmentKind::Transition { .. } => self.start_position + self.integrate_tangent(sigma),
        }
    }

    /// Integral of (cos theta, sin theta) from `from` to `sigma` within a quarter of a metre or
    /// so, given the sine and cosine of the heading at `sigma`: 4-point Gauss-Legendre on the
    /// heading's offsets from there (under 0.1 rad). On a piece of length h the rule's error is
    /// h^9 (4!)^4 / (9 (8!)^3) times the integrand's 8th derivative: for h <= 0.25 m and radii
    /// above 2.5 m below 1e-20 m.
    fn tangent_integral_near(&self, from: f64, sigma: f64, sin: f64, cos: f64) -> Vector2<f64> {
        let (h, heading) = (sigma - from, self.heading_at(sigma));
        let mut piece = Vector2::zeros();
        for (node, weight) in GAUSS_LEGENDRE_4 {
            let u = from + 0.5 * h * (node + 1.0);
            let (sin_d, cos_d) = small_sin_cos(self.heading_at(u) - heading);
            piece += weight * Vector2::new(cos_d, sin_d);
        }
        0.5 * h * Vector2::new(cos * piece.x - sin * piece.y, sin * piece.x + cos * piece.y)
    }

    /// Integral of (cos theta, sin theta) from 0 to sigma, Gauss-Legendre per panel.
    fn integrate_tangent(&self, sigma: f64) -> Vector2<f64> {
        // Heading change rate bound over [0, sigma] sets the panel count (<= 0.1 rad per panel).
        let max_curvature = self
            .curvature_at(0.0)
            .abs()
            .max(self.curvature_at(sigma).abs());
        let panels = ((max_curvature * sigma.abs() / 0.1).ceil() as usize).clamp(1, 10_000);
        let h = sigma / panels as f64;
        let mut sum = Vector2::zeros();
        for p in 0..panels {
            // One sine and cosine per panel, at its centre; each node's tangent is that one
            // turned by the node's small heading offset (|delta| <= 0.1 rad).
            let centre = (p as f64 + 0.5) * h;
            let theta_c = self.heading_at(centre);
            let (sin_c, cos_c) = theta_c.sin_cos();
            let mut panel = Vector2::zeros();
            for (node, weight) in GAUSS_LEGENDRE_8 {
                let (sin_d, cos_d) =
                    small_sin_cos(self.heading_at(centre + 0.5 * h * node) - theta_c);
                panel += weight * Vector2::new(cos_d, sin_d);
            }
            let turned = Vector2::new(
                cos_c * panel.x - sin_c * panel.y,
                sin_c * panel.x + cos_c * panel.y,
            );
            sum += 0.5 * h * turned;
        }
        sum
    }
}

/// Arc length between a transition's knots (m): [`Track::frame`] integrates over at most half
/// of it, where the heading turns by less than 0.1 rad for any radius above 2.5 m.
pub(crate) const KNOT_SPACING: f64 = 0.5;

/// A transition's knots: (sigma, position from its start) every [`KNOT_SPACING`] and at its
/// end; none for other segments.
fn transition_knots(seg: &Segment) -> Vec<(f64, Vector2<f64>)> {
    if !matches!(seg.kind, SegmentKind::Transition { .. }) {
        return Vec::new();
    }
    let n = (seg.length / KNOT_SPACING).ceil() as usize;
    (0..=n)
        .map(|k| {
            let sigma = (k as f64 * KNOT_SPACING).min(seg.length);
            (sigma, seg.integrate_tangent(sigma))
        })
        .collect()
}

/// How far past the track's end a point may project (m): the last segment is continued this far
/// (a continued arc would otherwise close into a phantom circle that passes near the start).
pub(crate) const PROJECTION_END_EXTENSION: f64 = 20.0;

/// sin and cos of a small angle (|x| <= 0.1) by their Taylor series to x^9 and x^10: the first
/// omitted terms are below 3e-20 there, under a double's rounding of the result.
fn small_sin_cos(x: f64) -> (f64, f64) {
    let x2 = x * x;
    let sin = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))));
    let cos = 1.0
        - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0 * (1.0 - x2 / 90.0))));
    (sin, cos)
}

/// 8-point Gauss-Legendre nodes and weights on [-1, 1].
const GAUSS_LEGENDRE_8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// 4-point Gauss-Legendre nodes and weights on [-1, 1].
const GAUSS_LEGENDRE_4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_85),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_85),
];

/// The track's frame at an arc length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackFrame {
    pub(crate) s: f64,
    /// Centre-line point (m), ground frame.
    pub position: Vector3<f64>,
    /// Unit tangent (direction of increasing s).
    pub tangent: Vector3<f64>,
    /// Unit lateral vector, to the left, in the (canted) track plane.
    pub lateral: Vector3<f64>,
    /// Unit track-plane normal (up, tilted by the cant).
    pub up: Vector3<f64>,
    pub heading: f64,
    /// 1/m, positive to the left.
    pub(crate) curvature: f64,
}

/// Where a point lies relative to the track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackCoordinates {
    /// Arc length of the foot of the perpendicular.
    pub s: f64,
    /// Offset along the track's lateral vector (m, positive left).
    pub lateral: f64,
    /// Offset along the track's up vector (m).
    pub(crate) vertical: f64,
}

/// A track: centre line, gauge, rail profile, cant. Immutable once built.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    segments: Vec<Segment>,
    /// The segments by arc length, for the full projection (built with the track).
    index: SegmentIndex,
    /// Per segment, for transitions: positions every [`KNOT_SPACING`] along it (built with the
    /// track), from which [`Track::frame`] integrates only the last piece.
    knots: Vec<Vec<(f64, Vector2<f64>)>>,
    /// Gauge between the gauge faces (m).
    pub(crate) gauge: f64,
    pub(crate) rail_profile: RailProfile,
    /// Cant angle (rad), positive raising the right rail (the outer rail of a left curve). The
    /// study's track has none.
    pub(crate) cant: f64,
}

/// Builds a [`Track`] from the start pose, segment by segment.
#[derive(Debug, Clone)]
pub(crate) struct TrackBuilder {
    track: Track,
    end_position: Vector2<f64>,
    end_heading: f64,
    end_curvature: f64,
    /// The first bad segment, reported by [`TrackBuilder::try_build`].
    error: Option<TrackError>,
}

/// Why a track could not be built.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TrackError {
    /// A segment's length or radius outside its range, or bad gauge or rail profile.
    InvalidInput(String),
}

impl std::fmt::Display for TrackError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            TrackError::InvalidInput(m) => write!(f, "invalid track: {m}"),
        }
    }
}

impl std::error::Error for TrackError {}

impl TrackBuilder {
    fn push(mut self, kind: SegmentKind, length: f64) -> Self {
        let index = self.track.segments.len();
        let curvatures = match kind {
            SegmentKind::Straight => [0.0, 0.0],
            SegmentKind::Arc { curvature } => [curvature, curvature],
            SegmentKind::Transition {
                start_curvature,
                end_curvature,
            } => [start_curvature, end_curvature],
        };
        let problem = if !(length.is_finite() && length > 0.0) {
            Some(format!(
                "segment {index}: length must be positive, got {length} m"
            ))
        } else if !curvatures.iter().all(|k| k.is_finite()) {
            Some(format!(
                "segment {index}: radius must be positive (curvature {curvatures:?} 1/m)"
            ))
        } else {
            None
        };
        if self.error.is_some() || problem.is_some() {
            self.error = self.error.or(problem.map(TrackError::InvalidInput));
            return self;
        }
        let start_s = self.track.length();
        let segment = Segment {
            kind,
            length,
            start_s,
            start_position: self.end_position,
            start_heading: self.end_heading,
        };
        self.end_position = segment.position_at(length);
        self.end_heading = segment.heading_at(length);
        self.end_curvature = segment.curvature_at(length);
        self.track.segments.push(segment);
        self
    }

    pub(crate) fn straight(self, length: f64) -> Self {
        self.push(SegmentKind::Straight, length)
    }

    /// A clothoid from the current end curvature to `radius` on `side` (`radius = INFINITY` for
    /// a transition back to straight).
    pub(crate) fn transition(self, length: f64, radius: f64, side: Side) -> Self {
        let start_curvature = self.end_curvature;
        let end_curvature = side.sign() / radius;
        self.push(
            SegmentKind::Transition {
                start_curvature,
                end_curvature,
            },
            length,
        )
    }

    pub(crate) fn arc(self, length: f64, radius: f64, side: Side) -> Self {
        self.push(
            SegmentKind::Arc {
                curvature: side.sign() / radius,
            },
            length,
        )
    }

    /// The track, or the first problem: a segment's length not positive and finite, a radius
    /// not positive (`f64::INFINITY` is a straight end), no segment, a gauge or rail head radius
    /// not positive and finite.
    pub(crate) fn try_build(self) -> Result<Track, TrackError> {
        if let Some(error) = self.error {
            return Err(error);
        }
        let mut track = self.track;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if track.segments.is_empty() {
            return Err(TrackError::InvalidInput(
                "a track needs at least one segment".into(),
            ));
        }
        if !(positive(track.gauge) && positive(track.rail_profile.head_radius)) {
            return Err(TrackError::InvalidInput(format!(
                "gauge {} m and rail head radius {} m must be positive",
                track.gauge, track.rail_profile.head_radius
            )));
        }
        track.index = SegmentIndex::new(&track.segments);
        track.knots = track.segments.iter().map(transition_knots).collect();
        Ok(track)
    }

    /// [`TrackBuilder::try_build`] for tracks made from constants: panics with the problem's
    /// description (build tracks from user input with `try_build`).
    pub(crate) fn build(self) -> Track {
        self.try_build().unwrap_or_else(|e| panic!("{e}"))
    }
}

impl Track {
    /// Start a track at the origin heading along x.
    pub(crate) fn builder(gauge: f64, rail_profile: RailProfile) -> TrackBuilder {
        TrackBuilder {
            track: Track {
                segments: Vec::new(),
                index: SegmentIndex::default(),
                knots: Vec::new(),
                gauge,
                rail_profile,
                cant: 0.0,
            },
            end_position: Vector2::zeros(),
            end_heading: 0.0,
            end_curvature: 0.0,
            error: None,
        }
    }

    /// The study's track (physics.md 5.2): 7 m straight, 7 m clothoid to 1/50 m, then a left
    /// arc of radius 50 m and length [`STUDY_ARC_LENGTH`]; standard gauge, rail head radius
    /// 0.2 m, no cant.
    pub fn study() -> Track {
        Track::builder(STANDARD_GAUGE, RailProfile::study())
            .straight(STUDY_STRAIGHT_LENGTH)
            .transition(STUDY_TRANSITION_LENGTH, STUDY_CURVE_RADIUS, Side::Left)
            .arc(STUDY_ARC_LENGTH, STUDY_CURVE_RADIUS, Side::Left)
            .build()
    }

    /// A synthetic line for tests and benchmarks: `sections` x 4 segments of 120 m in all, a 60 m
    /// straight, a 10 m clothoid into a 40 m arc of 50 to 500 m radius (turning alternately left
    /// and right), a 10 m clothoid back to straight. Standard gauge, the study's rail head.
    pub fn synthetic_line(sections: usize) -> Track {
        let mut builder = Track::builder(STANDARD_GAUGE, RailProfile::study());
        for k in 0..sections {
            let radius = 50.0 + 45.0 * (k % 11) as f64;
            let side = if k % 2 == 0 { Side::Left } else { Side::Right };
            builder = builder
                .straight(60.0)
                .transition(10.0, radius, side)
                .arc(40.0, radius, side)
                .transition(10.0, f64::INFINITY, side);
        }
        builder.build()
    }

    pub(crate) fn segments(&self) -> &[Segment] {
        &self.segments
    }

    pub(crate) fn length(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.start_s + s.length)
    }

    /// The index of the segment that holds `s` (the first one before the start, the last after
    /// the end).
    pub(crate) fn segment_index(&self, s: f64) -> usize {
        let index = self
            .segments
            .partition_point(|seg| seg.start_s + seg.length <= s);
        index.min(self.segments.len() - 1)
    }

    fn segment_at(&self, s: f64) -> &Segment {
        &self.segments[self.segment_index(s)]
    }

    /// A segment evaluated beyond the track's start continues as a straight.
    fn local(&self, s: f64) -> (Segment, f64) {
        let first = &self.segments[0];
        if s < 0.0 {
            let straight = Segment {
                kind: SegmentKind::Straight,
                ..*first
            };
            return (straight, s);
        }
        let seg = self.segment_at(s);
        let sigma = s - seg.start_s;
        if sigma > seg.length
            && let Some(end) = seg.continuation()
        {
            return (end, sigma - seg.length);
        }
        (*seg, sigma)
    }

    pub fn position(&self, s: f64) -> Vector3<f64> {
        let (seg, sigma) = self.local(s);
        let p = seg.position_at(sigma);
        Vector3::new(p.x, p.y, 0.0)
    }

    pub fn heading(&self, s: f64) -> f64 {
        let (seg, sigma) = self.local(s);
        seg.heading_at(sigma)
    }

    pub(crate) fn curvature(&self, s: f64) -> f64 {
        let (seg, sigma) = self.local(s);
        seg.curvature_at(sigma)
    }

    /// d(curvature)/ds (1/m^2): constant in a transition, zero elsewhere (a jump at the ends of
    /// a transition). With the speed V it gives the heading's angular acceleration V^2 dk/ds.
    pub(crate) fn curvature_rate(&self, s: f64) -> f64 {
        let (seg, _) = self.local(s);
        match seg.kind {
            SegmentKind::Transition {
                start_curvature,
                end_curvature,
            } => (end_curvature - start_curvature) / seg.length,
            _ => 0.0,
        }
    }

    /// Position, heading and its sine and cosine at `s` (on `seg` at `sigma`, from
    /// [`Track::local`]): [`Segment::pose_at`], but inside a transition from its nearest knot.
    fn pose(&self, s: f64, seg: &Segment, sigma: f64) -> (Vector2<f64>, f64, f64, f64) {
        if matches!(seg.kind, SegmentKind::Transition { .. })
            && s >= 0.0
            && (0.0..=seg.length).contains(&sigma)
        {
            let knots = &self.knots[self.segment_index(s)];
            let k = ((sigma / KNOT_SPACING).round() as usize).min(knots.len() - 1);
            let heading = seg.heading_at(sigma);
            let (sin, cos) = sin_cos(heading);
            let (sigma_k, p_k) = knots[k];
            let p = seg.start_position + p_k + seg.tangent_integral_near(sigma_k, sigma, sin, cos);
            return (p, heading, sin, cos);
        }
        seg.pose_at(sigma)
    }

    /// Position, heading, curvature and the track's unit vectors at `s`.
    pub fn frame(&self, s: f64) -> TrackFrame {
        let (seg, sigma) = self.local(s);
        let (p, heading, sin_h, cos_h) = self.pose(s, &seg, sigma);
        let tangent = Vector3::new(cos_h, sin_h, 0.0);
        let level_lateral = Vector3::new(-sin_h, cos_h, 0.0);
        // Cant: rotate lateral and up about the tangent; positive cant raises the right rail.
        let (sin_c, cos_c) = if self.cant == 0.0 {
            (0.0, 1.0)
        } else {
            self.cant.sin_cos()
        };
        let lateral = cos_c * level_lateral - sin_c * Vector3::z();
        let up = sin_c * level_lateral + cos_c * Vector3::z();
        TrackFrame {
            s,
            position: Vector3::new(p.x, p.y, 0.0),
            tangent,
            lateral,
            up,
            heading,
            curvature: seg.curvature_at(sigma),
        }
    }

    /// Lateral offset of a rail's crown from the centre line (m, signed: positive left).
    pub(crate) fn rail_crown_offset(&self, side: Side) -> f64 {
        side.sign() * (0.5 * self.gauge + self.rail_profile.gauge_face_to_crown)
    }

    /// The crown (top of the head) of a rail at `s`, ground frame.
    pub fn rail_crown(&self, s: f64, side: Side) -> Vector3<f64> {
        let frame = self.frame(s);
        frame.position + self.rail_crown_offset(side) * frame.lateral
    }

    #[cfg(test)]
    /// The centre of a rail's head circle at `s` (one head radius below the crown).
    pub(crate) fn rail_head_centre(&self, s: f64, side: Side) -> Vector3<f64> {
        let frame = self.frame(s);
        frame.position + self.rail_crown_offset(side) * frame.lateral
            - self.rail_profile.head_radius * frame.up
    }

    /// Projection of a point onto the centre line: the arc length of the foot of the
    /// perpendicular, and the lateral and vertical offsets in the track frame there.
    ///
    /// Projection of a point near a known one (within a metre or so, with `s_hint` its arc
    /// length): see [`Track::foot_near`]. Where the full [`Track::project`] searches the whole
    /// line, this costs two or three frame evaluations; used for contact points beside a wheel.
    pub fn project_near(&self, point: &Vector3<f64>, s_hint: f64) -> TrackCoordinates {
        coordinates(point, &self.foot_near(point, self.frame(s_hint)))
    }

    /// The track frame at the foot of the perpendicular from `point`, by Newton's method on the
    /// foot condition `(p - r(s)) . t(s) = 0` from the frame `start` near it (within a metre or
    /// so). The condition's slope in s is `-(1 - kappa (p - r) . l)`, with `l = z x t` the level
    /// lateral direction (dt/ds = kappa l; the cant tilts the track's lateral vector, not t).
    /// Converges to rounding in one to three steps.
    pub(crate) fn foot_near(&self, point: &Vector3<f64>, start: TrackFrame) -> TrackFrame {
        let mut frame = start;
        for _ in 0..4 {
            let d = point - frame.position;
            let level_lateral = Vector3::new(-frame.tangent.y, frame.tangent.x, 0.0);
            let step = d.dot(&frame.tangent) / (1.0 - frame.curvature * d.dot(&level_lateral));
            if step.abs() < 1e-12 {
                break;
            }
            frame = self.frame(frame.s + step);
        }
        frame
    }

    /// The nearest foot on the whole line: the straight before the start in closed form, every
    /// other piece through the line's index (`index.rs`: a tree of bounding circles over the
    /// segments in arc-length order, so a point beside the line solves one or two pieces, not
    /// every segment). Each piece is solved on its own (closed form for straights and arcs,
    /// safeguarded Newton for transitions) and the nearest foot wins, so the result does not
    /// depend on a starting guess and stays correct in tight curves (the only requirement is
    /// that the point lies closer to the centre line than the radius of curvature, 50 m in the
    /// study).
    pub fn project(&self, point: &Vector3<f64>) -> TrackCoordinates {
        let planar = Vector2::new(point.x, point.y);
        let first = &self.segments[0];
        let tangent = Vector2::new(first.start_heading.cos(), first.start_heading.sin());
        let before = (planar - first.start_position).dot(&tangent).min(0.0);
        let on_ray = first.start_position + before * tangent;
        let (_, s) = self
            .index
            .nearest(&planar, ((on_ray - planar).norm(), first.start_s + before));
        coordinates(point, &self.frame(s))
    }
}

/// A point's track coordinates in the frame at its foot.
fn coordinates(point: &Vector3<f64>, frame: &TrackFrame) -> TrackCoordinates {
    let d = point - frame.position;
    TrackCoordinates {
        s: frame.s,
        lateral: d.dot(&frame.lateral),
        vertical: d.dot(&frame.up),
    }
}

/// Foot of the perpendicular from `point` on the piece `[lower, upper]` of a segment's
/// parameter, clamped to it. The index's pieces are short and turn by less than
/// [`index::PIECE_TURN`], so one closed form or one bracketed root serves each.
fn foot_on_segment(seg: &Segment, point: &Vector2<f64>, lower: f64, upper: f64) -> f64 {
    match seg.kind {
        SegmentKind::Straight | SegmentKind::Arc { .. } => foot_on_circle(seg, point, lower, upper),
        SegmentKind::Transition { .. } => foot_on_clothoid(seg, point, lower, upper),
    }
}

/// Straights and arcs in closed form, from the middle of the piece: the distance along the
/// tangent, or on a circle the point's angle about the centre over the curvature (the piece
/// turns by less than half a turn, so the angle needs no unwrapping).
fn foot_on_circle(seg: &Segment, point: &Vector2<f64>, lower: f64, upper: f64) -> f64 {
    let middle = 0.5 * (lower + upper);
    let heading = seg.heading_at(middle);
    let tangent = Vector2::new(heading.cos(), heading.sin());
    let offset = point - seg.position_at(middle);
    let curvature = seg.curvature_at(middle);
    let advance = if curvature.abs() < 1e-12 {
        offset.dot(&tangent)
    } else {
        // From the centre (1/kappa along the left normal) to the middle, and to the point.
        let to_middle = Vector2::new(tangent.y, -tangent.x) / curvature;
        let to_point = offset + to_middle;
        let cross = to_middle.x * to_point.y - to_middle.y * to_point.x;
        cross.atan2(to_middle.dot(&to_point)) / curvature
    };
    (middle + advance).clamp(lower, upper)
}

/// Clothoids: Newton on f(sigma) = (p - r(sigma)) . t(sigma), whose slope is
/// f' = -1 + kappa (p - r) . n, safeguarded by bisection on the piece (f falls through the foot
/// for points nearer than the radius of curvature).
fn foot_on_clothoid(seg: &Segment, point: &Vector2<f64>, lower: f64, upper: f64) -> f64 {
    clothoid_foot(seg, point, lower, upper).0
}

/// [`foot_on_clothoid`] with the count of its iterations.
fn clothoid_foot(seg: &Segment, point: &Vector2<f64>, lower: f64, upper: f64) -> (f64, usize) {
    let f = |sigma: f64| {
        let theta = seg.heading_at(sigma);
        (point - seg.position_at(sigma)).dot(&Vector2::new(theta.cos(), theta.sin()))
    };
    let (mut lo, mut hi) = (lower, upper);
    let (f_lo, f_hi) = (f(lo), f(hi));
    if f_lo <= 0.0 {
        return (lo, 0);
    }
    if f_hi >= 0.0 {
        return (hi, 0);
    }
    let mut sigma = (lo + f_lo).clamp(lo, hi);
    for iteration in 1..=60 {
        let value = f(sigma);
        if value == 0.0 {
            return (sigma, iteration); // exactly the foot (e.g. a point made by `frame(s)`)
        }
        if value > 0.0 {
            lo = sigma;
        } else {
            hi = sigma;
        }
        let theta = seg.heading_at(sigma);
        let offset = point - seg.position_at(sigma);
        let slope =
            -1.0 + seg.curvature_at(sigma) * offset.dot(&Vector2::new(-theta.sin(), theta.cos()));
        let mut next = sigma - value / slope;
        if !(lo..=hi).contains(&next) || slope >= 0.0 {
            next = 0.5 * (lo + hi);
        }
        if (next - sigma).abs() < 1e-13 * (1.0 + sigma.abs()) {
            return (next, iteration);
        }
        sigma = next;
    }
    (sigma, 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Newton finds the foot on a clothoid in a few steps (the bisection is only its safeguard):
    /// points up to 2 m either side of the study's transition, along all of it, whose foot is
    /// known (they lie on the normal there) converge to it to 1e-9 m in at most 4 iterations.
    #[test]
    fn clothoid_foot_is_found_by_newton_in_a_few_steps() {
        let track = Track::study();
        let seg = track.segments()[1];
        assert!(matches!(seg.kind, SegmentKind::Transition { .. }));
        let mut most = 0;
        for along in [0.2, 1.0, 2.5, 3.5, 5.0, 6.8] {
            for offset in [-2.0, -0.75, -0.01, 0.01, 0.75, 2.0] {
                let theta = seg.heading_at(along);
                let normal = Vector2::new(-theta.sin(), theta.cos());
                let point = seg.position_at(along) + offset * normal;
                let (foot, iterations) = clothoid_foot(&seg, &point, 0.0, seg.length);
                assert!((foot - along).abs() < 1e-9, "{along} {offset}: {foot}");
                most = most.max(iterations);
            }
        }
        assert!(most <= 4, "{most} iterations");
    }

    /// The frames inside a transition (from its knots) against the positions integrated from
    /// its start, the study's and a tight one of 10 m radius, every 7 cm.
    #[test]
    fn frames_from_the_knots_match_the_integrated_positions() {
        for radius in [50.0, 10.0] {
            let track = Track::builder(STANDARD_GAUGE, RailProfile::study())
                .straight(5.0)
                .transition(7.3, radius, Side::Left)
                .arc(5.0, radius, Side::Left)
                .build();
            let seg = track.segments()[1];
            for i in 0..=105 {
                let sigma = 7.3 * f64::from(i) / 105.0;
                let frame = track.frame(5.0 + sigma);
                let integrated = seg.start_position + seg.integrate_tangent(sigma);
                let error = (frame.position.xy() - integrated).norm();
                assert!(error < 1e-14, "R {radius} sigma {sigma}: {error:e}");
                assert!((frame.heading - seg.heading_at(sigma)).abs() < 1e-15);
            }
        }
    }

    /// The series against the library's sine and cosine over the range the panels use.
    #[test]
    fn small_sin_cos_is_exact_to_rounding() {
        for i in -100..=100 {
            let x = 0.1 * f64::from(i) / 100.0;
            let (sin, cos) = small_sin_cos(x);
            assert!((sin - x.sin()).abs() <= 2e-17, "sin {x}");
            assert!((cos - x.cos()).abs() <= 2.3e-16, "cos {x}");
        }
    }

    #[test]
    fn study_track_layout() {
        let track = Track::study();
        assert_eq!(track.segments().len(), 3);
        assert!((track.length() - 114.0).abs() < 1e-12);
        // Curvature 0 on the straight, half-way up the transition, 1/50 in the arc.
        assert_eq!(track.curvature(3.0), 0.0);
        assert!((track.curvature(10.5) - 0.01).abs() < 1e-15);
        assert!((track.curvature(50.0) - 0.02).abs() < 1e-15);
        // Heading at the end of the clothoid: L kappa / 2 = 7 / 100 rad.
        assert!((track.heading(14.0) - 0.07).abs() < 1e-14);
        // In the arc: heading grows by s / R.
        assert!((track.heading(64.0) - (0.07 + 1.0)).abs() < 1e-13);
    }

    /// dk/ds against a central difference of the curvature inside each segment.
    #[test]
    fn curvature_rate_is_the_derivative_of_the_curvature() {
        let track = Track::study();
        for s in [-2.0, 3.0, 8.0, 10.5, 13.9, 20.0, 150.0] {
            let h = 1e-3;
            let fd = (track.curvature(s + h) - track.curvature(s - h)) / (2.0 * h);
            assert!((track.curvature_rate(s) - fd).abs() < 1e-12, "s = {s}");
        }
        assert!((track.curvature_rate(10.0) - 0.02 / 7.0).abs() < 1e-15);
    }

    /// Heading of a test line by hand, piecewise: (length, start curvature, end curvature) of
    /// each segment, the curvature linear in between (physics of a clothoid, not the code's).
    fn heading_by_hand(pieces: &[(f64, f64, f64)], s: f64) -> f64 {
        let (mut start, mut heading) = (0.0, 0.0);
        for &(length, k0, k1) in pieces {
            let sigma = (s - start).clamp(0.0, length);
            heading += k0 * sigma + 0.5 * (k1 - k0) * sigma * sigma / length;
            start += length;
        }
        heading
    }

    /// A line with a clothoid between two curvatures of opposite sign and one back to straight,
    /// against the hand formulas: curvature linear in s, its rate (k1 - k0)/L, the heading
    /// (k0 + k1) L / 2 per clothoid, and the positions by Simpson's rule (1 mm steps) on the
    /// heading by hand.
    #[test]
    fn clothoids_between_curvatures_by_hand() {
        let track = Track::builder(STANDARD_GAUGE, RailProfile::study())
            .straight(5.0)
            .transition(10.0, 50.0, Side::Left)
            .arc(10.0, 50.0, Side::Left)
            .transition(20.0, 100.0, Side::Right)
            .transition(10.0, f64::INFINITY, Side::Right)
            .arc(10.0, f64::INFINITY, Side::Left)
            .build();
        let pieces = [
            (5.0, 0.0, 0.0),
            (10.0, 0.0, 0.02),
            (10.0, 0.02, 0.02),
            (20.0, 0.02, -0.01),
            (10.0, -0.01, 0.0),
            (10.0, 0.0, 0.0),
        ];
        assert!((track.curvature(35.0) - 0.005).abs() < 1e-15);
        assert!((track.curvature_rate(35.0) + 0.0015).abs() < 1e-15);
        assert!((track.curvature_rate(50.0) - 0.001).abs() < 1e-15);
        // 0.1 + 0.2 + (0.02 - 0.01) 20 / 2 - 0.01 10 / 2 = 0.35 rad.
        assert!((track.heading(65.0) - 0.35).abs() < 1e-14);
        let steps = 65_000;
        let h = 65.0 / steps as f64;
        let (mut x, mut y) = (0.0, 0.0);
        for k in 0..=steps {
            let weight = if k == 0 || k == steps {
                1.0
            } else {
                2.0 + 2.0 * (k % 2) as f64
            };
            let heading = heading_by_hand(&pieces, k as f64 * h);
            x += weight * heading.cos() * h / 3.0;
            y += weight * heading.sin() * h / 3.0;
            if k % 5_000 == 0 {
                let s = k as f64 * h;
                assert!((track.heading(s) - heading).abs() < 1e-13, "heading at {s}");
                assert!((track.curvature(s + 1e-6) - track.curvature(s - 1e-6)).abs() < 1e-7);
            }
        }
        let end = track.position(65.0);
        assert!(
            (end.x - x).abs() < 1e-9 && (end.y - y).abs() < 1e-9,
            "{end} vs ({x}, {y})"
        );
        // The straight arc of infinite radius ends 10 m along the final heading.
        let before = track.position(55.0);
        let along = Vector3::new(0.35_f64.cos(), 0.35_f64.sin(), 0.0);
        assert!((end - before - 10.0 * along).norm() < 1e-12);
    }

    /// A long, tight clothoid (100 m from straight to a 20 m radius: 2.5 rad of heading, 25
    /// quadrature panels) against the Fresnel series.
    #[test]
    fn long_tight_clothoid_against_fresnel_series() {
        let (radius, length) = (20.0, 100.0);
        let track = Track::builder(STANDARD_GAUGE, RailProfile::study())
            .transition(length, radius, Side::Left)
            .build();
        for sigma in [30.0, 70.0, 100.0] {
            // x = sum_k (-1)^k sigma u^(2k) / ((4k+1) (2k)!), y likewise with odd powers, where
            // u = sigma^2 / (2 R L) is the heading at sigma.
            let u: f64 = sigma * sigma / (2.0 * radius * length);
            let (mut x, mut y, mut term) = (0.0, 0.0, sigma);
            for k in 0..40 {
                let value = term / (2 * k + 1) as f64;
                match k % 4 {
                    0 => x += value,
                    1 => y += value,
                    2 => x -= value,
                    _ => y -= value,
                }
                term *= u / (k + 1) as f64;
            }
            let p = track.position(sigma);
            assert!(
                (p.x - x).abs() < 1e-9 && (p.y - y).abs() < 1e-9,
                "{sigma}: {p} vs ({x}, {y})"
            );
            assert!((track.heading(sigma) - u).abs() < 1e-14);
        }
    }

    /// Before its start a track goes on as a straight along its start heading, whatever its
    /// first segment; the projection follows.
    #[test]
    fn before_the_start_the_track_is_straight() {
        let track = Track::builder(STANDARD_GAUGE, RailProfile::study())
            .arc(30.0, 50.0, Side::Left)
            .build();
        let frame = track.frame(-2.0);
        assert!((frame.position - Vector3::new(-2.0, 0.0, 0.0)).norm() < 1e-15);
        assert_eq!((frame.heading, frame.curvature), (0.0, 0.0));
        let found = track.project(&Vector3::new(-2.0, 0.5, 0.1));
        assert!((found.s + 2.0).abs() < 1e-12 && (found.lateral - 0.5).abs() < 1e-12);
        assert!(
            (track.position(10.0)
                - Vector3::new(50.0 * 0.2_f64.sin(), 50.0 * (1.0 - 0.2_f64.cos()), 0.0))
            .norm()
                < 1e-12
        );
    }

    /// Cant tilts the track plane about the tangent: positive cant raises the right rail by
    /// (crown offset) sin(cant) and lowers the left one; up leans towards the left.
    #[test]
    fn cant_raises_the_right_rail() {
        let mut track = Track::study();
        track.cant = 0.1;
        let offset = 0.5 * STANDARD_GAUGE + GAUGE_FACE_TO_CROWN;
        for s in [3.0, 40.0] {
            let frame = track.frame(s);
            let level = Vector3::new(-frame.heading.sin(), frame.heading.cos(), 0.0);
            let (right, left) = (
                track.rail_crown(s, Side::Right),
                track.rail_crown(s, Side::Left),
            );
            assert!((right.z - offset * 0.1_f64.sin()).abs() < 1e-15);
            assert!((left.z + offset * 0.1_f64.sin()).abs() < 1e-15);
            assert!(
                (frame.up - (0.1_f64.sin() * level + 0.1_f64.cos() * Vector3::z())).norm() < 1e-15
            );
            assert!(
                frame.lateral.dot(&frame.up).abs() < 1e-15
                    && frame.tangent.dot(&frame.up).abs() < 1e-15
            );
        }
    }

    #[test]
    fn clothoid_position_against_fresnel_series() {
        // A clothoid from the origin (kappa = sigma / (R L)): x = sum (-1)^n t^(4n+1)/((4n+1)(2n)! ...)
        // in the form x(sigma) = int cos(sigma^2 / (2 A^2)), A^2 = R L; series in u = sigma^2/(2A^2).
        let track = Track::study();
        let a2 = STUDY_CURVE_RADIUS * STUDY_TRANSITION_LENGTH;
        let sigma = STUDY_TRANSITION_LENGTH;
        let (mut x, mut y) = (0.0, 0.0);
        let mut term_factorial = 1.0; // k!
        for k in 0..20 {
            if k > 0 {
                term_factorial *= k as f64;
            }
            let power = (sigma * sigma / (2.0 * a2)).powi(k);
            let value = sigma * power / (term_factorial * (2 * k + 1) as f64);
            match k % 4 {
                0 => x += value,
                1 => y += value,
                2 => x -= value,
                _ => y -= value,
            }
        }
        let p = track.position(STUDY_STRAIGHT_LENGTH + sigma);
        assert!(
            (p.x - (STUDY_STRAIGHT_LENGTH + x)).abs() < 1e-12,
            "{} vs {}",
            p.x,
            STUDY_STRAIGHT_LENGTH + x
        );
        assert!((p.y - y).abs() < 1e-12, "{} vs {y}", p.y);
        // Sanity: y = L^2 / (6 R) to leading order = 0.1633 m.
        assert!((y - 49.0 / 300.0).abs() < 1e-4);
    }

    #[test]
    fn continuity_across_joints() {
        let track = Track::study();
        for joint in [
            STUDY_STRAIGHT_LENGTH,
            STUDY_STRAIGHT_LENGTH + STUDY_TRANSITION_LENGTH,
        ] {
            let eps = 1e-9;
            let (before, after) = (track.frame(joint - eps), track.frame(joint + eps));
            assert!((before.position - after.position).norm() < 2.0 * eps + 1e-12);
            assert!((before.heading - after.heading).abs() < 1e-10);
            // Curvature of a clothoid track is continuous by construction: the jump is only the
            // slope times 2 eps.
            assert!((before.curvature - after.curvature).abs() < 1e-10);
            // The segment's own end and the next segment's start agree.
            let segs = track.segments();
            let i = segs
                .iter()
                .position(|s| (s.start_s - joint).abs() < 1e-12)
                .unwrap();
            let end = segs[i - 1].position_at(segs[i - 1].length);
            assert!((end - segs[i].start_position).norm() < 1e-13);
        }
    }

    #[test]
    fn projection_round_trip() {
        let track = Track::study();
        // Through the straight, the clothoid and the 50 m arc, on and off the centre line,
        // beyond the rails (±0.75 m) and further out.
        for &s in &[
            -2.0, 0.0, 3.3, 6.99, 7.0, 9.1, 13.999, 14.0, 20.0, 57.3, 100.0, 113.9,
        ] {
            for &offset in &[-2.0, -0.75, -0.01, 0.0, 0.3, 0.75, 2.5] {
                let frame = track.frame(s);
                let point = frame.position + offset * frame.lateral + 0.4 * frame.up;
                let found = track.project(&point);
                assert!(
                    (found.s - s).abs() < 1e-9,
                    "s {s} offset {offset}: got s {}",
                    found.s
                );
                assert!(
                    (found.lateral - offset).abs() < 1e-9,
                    "s {s}: lateral {}",
                    found.lateral
                );
                assert!((found.vertical - 0.4).abs() < 1e-12);
            }
        }
    }

    /// The synthetic line's layout: 120 m sections, the arc of section k of radius 50 + 45 (k mod
    /// 11) m turning left for even k, so each section turns the heading by +-50/R (two half
    /// clothoids and the 40 m arc).
    #[test]
    fn synthetic_line_layout() {
        let track = Track::synthetic_line(13);
        assert_eq!(track.segments().len(), 52);
        assert!((track.length() - 1560.0).abs() < 1e-12);
        let mut heading = 0.0;
        for k in 0..13 {
            let radius = 50.0 + 45.0 * (k % 11) as f64;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            assert!((track.curvature(120.0 * k as f64 + 90.0) - sign / radius).abs() < 1e-15);
            heading += sign * 50.0 / radius;
            assert!(
                (track.heading(120.0 * (k + 1) as f64) - heading).abs() < 1e-12,
                "section {k}"
            );
        }
    }

    /// The nearest point of the centre line by brute force: samples every 0.5 m from 5 m
    /// before the start to the end of the projection's reach, then the foot condition solved
    /// from the nearest sample. Independent of the segment index.
    pub(super) fn nearest_by_sampling(track: &Track, point: &Vector3<f64>) -> (f64, f64) {
        let end = track.length() + PROJECTION_END_EXTENSION;
        let samples = ((end + 5.0) / 0.5) as usize;
        let distance = |s: f64| (track.position(s).xy() - point.xy()).norm();
        let nearest = (0..=samples)
            .map(|k| -5.0 + 0.5 * k as f64)
            .min_by(|a, b| distance(*a).total_cmp(&distance(*b)))
            .unwrap();
        let s = track.project_near(point, nearest).s.clamp(-5.0, end);
        (s, distance(s))
    }

    /// The indexed projection finds the nearest point of a 200-segment line, in straights,
    /// clothoids and arcs, near and far (3 m) from the line, and past both ends.
    #[test]
    fn projection_on_a_long_line_is_the_nearest_point() {
        let track = Track::synthetic_line(50);
        assert_eq!(track.segments().len(), 200);
        let end = track.length();
        for s in [
            -3.0,
            0.5,
            59.9,
            65.0,
            90.0,
            3010.0,
            3075.0,
            5999.0,
            end - 1.0,
            end + 12.0,
        ] {
            for offset in [-3.0, -0.75, 0.0, 0.4, 3.0] {
                let frame = track.frame(s);
                let point = frame.position + offset * frame.lateral + 0.3 * frame.up;
                let found = track.project(&point);
                let (s_best, distance) = nearest_by_sampling(&track, &point);
                assert!(
                    (found.s - s).abs() < 1e-9,
                    "s {s} offset {offset}: {}",
                    found.s
                );
                assert!(
                    (found.s - s_best).abs() < 1e-8,
                    "s {s}: {} vs {s_best}",
                    found.s
                );
                assert!((found.lateral.abs() - distance).abs() < 1e-9);
            }
        }
    }

    /// An arc of 6 m radius turning 4.2 rad (more than half a turn): the index cuts it into
    /// pieces of less than 0.5 rad, and the projection round trip holds on both sides of it.
    #[test]
    fn projection_on_an_arc_longer_than_half_a_turn() {
        let track = Track::builder(STANDARD_GAUGE, RailProfile::study())
            .straight(10.0)
            .arc(25.0, 6.0, Side::Right)
            .straight(10.0)
            .build();
        for s in [9.0, 12.0, 20.0, 27.5, 34.9, 40.0] {
            for offset in [-1.0, 0.0, 1.0] {
                let frame = track.frame(s);
                let found = track.project(&(frame.position + offset * frame.lateral));
                assert!(
                    (found.s - s).abs() < 1e-9,
                    "s {s} offset {offset}: {}",
                    found.s
                );
                assert!((found.lateral - offset).abs() < 1e-9);
            }
        }
    }

    /// Past the end of a line that ends in a clothoid the projection follows the continuation
    /// that `frame` uses (the end curvature), so the round trip holds there too.
    #[test]
    fn projection_past_a_final_transition() {
        let track = Track::builder(STANDARD_GAUGE, RailProfile::study())
            .straight(10.0)
            .transition(10.0, 50.0, Side::Left)
            .build();
        for s in [20.0, 25.0, 35.0] {
            let frame = track.frame(s);
            let point = frame.position - 0.75 * frame.lateral;
            let found = track.project(&point);
            assert!((found.s - s).abs() < 1e-9 && (found.lateral + 0.75).abs() < 1e-9);
        }
        assert!((track.curvature(30.0) - 0.02).abs() < 1e-15);
    }

    /// The local projection with a canted track: the Newton slope uses the level lateral
    /// direction (the tangent turns in the ground plane), and the foot is the same.
    #[test]
    fn projection_near_a_hint_on_a_canted_curve() {
        let mut track = Track::study();
        track.cant = 0.1;
        for s in [10.0, 40.0] {
            let frame = track.frame(s);
            let point = frame.position - 0.8 * frame.lateral + 0.5 * frame.up;
            let near = track.project_near(&point, s + 0.9);
            assert!((near.s - s).abs() < 1e-10, "{}", near.s);
            assert!((near.lateral + 0.8).abs() < 1e-10 && (near.vertical - 0.5).abs() < 1e-10);
        }
    }

    /// Bad segments and profiles are errors naming the first problem, not panics.
    #[test]
    fn bad_track_input_is_an_error() {
        let builder = || Track::builder(STANDARD_GAUGE, RailProfile::study());
        let cases = [
            (
                builder().straight(-1.0).arc(10.0, 50.0, Side::Left),
                "segment 0: length",
            ),
            (
                builder().straight(0.0),
                "segment 0: length must be positive, got 0 m",
            ),
            (
                builder().straight(5.0).arc(10.0, 0.0, Side::Left),
                "segment 1: radius",
            ),
            (
                builder()
                    .straight(5.0)
                    .transition(f64::NAN, 50.0, Side::Left),
                "segment 1: length",
            ),
            (builder(), "at least one segment"),
            (
                Track::builder(0.0, RailProfile::study()).straight(5.0),
                "gauge 0 m",
            ),
        ];
        for (b, expected) in cases {
            let message = b.try_build().unwrap_err().to_string();
            assert!(message.starts_with("invalid track: "), "{message}");
            assert!(message.contains(expected), "{message}");
        }
        assert_eq!(builder().straight(7.0).try_build().unwrap().length(), 7.0);
    }

    #[test]
    fn rails_lie_at_the_gauge() {
        let track = Track::study();
        for s in [1.0, 10.0, 60.0] {
            let (left, right) = (
                track.rail_crown(s, Side::Left),
                track.rail_crown(s, Side::Right),
            );
            let crowns = 0.5 * STANDARD_GAUGE + GAUGE_FACE_TO_CROWN;
            assert!(((left - right).norm() - 2.0 * crowns).abs() < 1e-12);
            assert!((track.project(&left).lateral - crowns).abs() < 1e-9);
            let centre = track.rail_head_centre(s, Side::Right);
            assert!(((right - centre).norm() - STUDY_RAIL_HEAD_RADIUS).abs() < 1e-12);
        }
    }
}

#[cfg(test)]
mod proptests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Round trip at random (s, offset, height), including past the ends; the point is
        /// rebuilt from its track coordinates and the offset is orthogonal to the tangent.
        #[test]
        fn projection_rebuilds_the_point(s in -5.0f64..130.0, offset in -3.0f64..3.0, z in -1.0f64..1.0) {
            let track = Track::study();
            let start = track.frame(s);
            let point = start.position + offset * start.lateral + z * start.up;
            let c = track.project(&point);
            prop_assert!((c.s - s).abs() < 1e-8 && (c.lateral - offset).abs() < 1e-8);
            let frame = track.frame(c.s);
            let rebuilt = frame.position + c.lateral * frame.lateral + c.vertical * frame.up;
            prop_assert!((rebuilt - point).norm() < 1e-9);
            prop_assert!((point - frame.position).dot(&frame.tangent).abs() < 1e-9);
        }

        /// From a hint within a metre, the local projection finds what the full search finds,
        /// through the straight, the clothoid and the 50 m arc.
        #[test]
        fn projection_near_a_hint_agrees_with_the_full_search(s in 0.0f64..110.0, offset in -1.0f64..1.0, z in -0.5f64..0.5, miss in -1.0f64..1.0) {
            let track = Track::study();
            let start = track.frame(s);
            let point = start.position + offset * start.lateral + z * start.up;
            let (near, full) = (track.project_near(&point, s + miss), track.project(&point));
            prop_assert!((near.s - full.s).abs() < 1e-10, "s {} vs {}", near.s, full.s);
            prop_assert!((near.lateral - full.lateral).abs() < 1e-10);
            prop_assert!((near.vertical - full.vertical).abs() < 1e-10);
        }
    }
}

#[cfg(test)]
mod index_proptests {
    use super::Track;
    use super::tests::nearest_by_sampling;
    use proptest::prelude::*;

    proptest! {
        // Each case samples the whole line: a few dozen cases keep the test short.
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// On a 120-segment line the indexed projection finds the brute-force nearest point.
        #[test]
        fn indexed_projection_is_the_nearest_point(s in -5.0f64..3620.0, offset in -3.0f64..3.0) {
            let track = Track::synthetic_line(30);
            let frame = track.frame(s);
            let point = frame.position + offset * frame.lateral;
            let found = track.project(&point);
            let (s_best, distance) = nearest_by_sampling(&track, &point);
            prop_assert!((found.s - s_best).abs() < 1e-8, "{} vs {}", found.s, s_best);
            prop_assert!((found.lateral.abs() - distance).abs() < 1e-9);
        }
    }
}
