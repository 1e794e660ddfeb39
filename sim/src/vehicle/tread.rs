//! The tread contact constraints (physics.md 2.2): one row per wheel, the normal gap of its
//! cylindrical tread on its rail head, `Phi_i = gap_i(q, t) = 0`. The tread normal forces are
//! the multipliers: the row's reaction on the wheel is `-lambda_i n_i` at the contact point, so
//! `N_i = -lambda_i` (docs/constraints.md).
//!
//! Rows from the wheel sensors and [`tread_geometry`]: with F the contact's foot on the axle
//! (`r = F - C = lambda a`), `Phi_q = n^T J_F = n^T J_v + (r x n)^T J_w`,
//! `Phi_t = n . v_F - Phi_q q'` (the driven track frames' share), and
//! `gamma = -(n . abias_F + curvature_term)` with `abias_F = abias_C + alpha_0 x r + w x (w x r)`
//! the body point's acceleration at q'' = 0.

use super::drive::TrackDrive;
use crate::constraints::{ConstraintContext, ConstraintRows, Level, RuntimeConstraint};
use crate::contact::tread_geometry::{TreadGeometry, tread_geometry};
use crate::track::{Side, Track};
use model_api::SensorKinematics;
use nalgebra::{Matrix3, Vector3};

/// What a tread row needs of one wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreadWheel {
    /// Index of the wheel-centre sensor (on the spinning body; its y axis is the axle).
    pub sensor: usize,
    pub(crate) side: Side,
    /// Rolling radius r0 (m).
    pub(crate) radius: f64,
    /// Arc length of the wheel ahead of A at the design pose (m): with A's arc length, where
    /// along the track the wheel is to within millimetres, the start of the contact's search.
    pub(crate) lead: f64,
}

/// The wheel's centre and axle from its sensor, and the contact geometry there; `s_hint` is an
/// arc length near the wheel's (the drive's for its lead).
pub(crate) fn wheel_geometry(
    track: &Track,
    wheel: &TreadWheel,
    sensor: &SensorKinematics,
    s_hint: f64,
) -> TreadGeometry {
    let centre = Vector3::from(sensor.position);
    let rotation = Matrix3::from_row_slice(&sensor.rotation);
    let axle = rotation.column(1).normalize();
    tread_geometry(track, wheel.side, &centre, &axle, wheel.radius, s_hint)
}

/// One row to the velocity level: `Phi`, `Phi_q` (over the free coordinates) and `Phi_t`.
pub(crate) fn tread_row(
    geometry: &TreadGeometry,
    sensor: &SensorKinematics,
    qd: &[f64],
    phi_q: &mut [f64],
) -> (f64, f64) {
    let nq = qd.len();
    let n = geometry.normal;
    let r = geometry.foot_offset();
    let r_x_n = r.cross(&n);
    let j = &sensor.jacobian;
    let mut jqd = 0.0;
    for (c, out) in phi_q.iter_mut().enumerate() {
        let linear = n.x * j[c] + n.y * j[nq + c] + n.z * j[2 * nq + c];
        let angular = r_x_n.x * j[3 * nq + c] + r_x_n.y * j[4 * nq + c] + r_x_n.z * j[5 * nq + c];
        *out = linear + angular;
        jqd += *out * qd[c];
    }
    let v = Vector3::from(sensor.velocity);
    let w = Vector3::from(sensor.angular_velocity);
    (geometry.gap, geometry.gap_rate(&v, &w) - jqd)
}

/// The row's `gamma` (the acceleration level): from the sensor's acceleration bias.
pub(crate) fn tread_gamma(geometry: &TreadGeometry, sensor: &SensorKinematics) -> f64 {
    let n = geometry.normal;
    let r = geometry.foot_offset();
    let v = Vector3::from(sensor.velocity);
    let w = Vector3::from(sensor.angular_velocity);
    let b = &sensor.acceleration_bias;
    let (linear_bias, angular_bias) = (
        Vector3::new(b[0], b[1], b[2]),
        Vector3::new(b[3], b[4], b[5]),
    );
    let foot_bias = linear_bias + angular_bias.cross(&r) + w.cross(&w.cross(&r));
    -(n.dot(&foot_bias) + geometry.curvature_term(&v, &w))
}

/// The tread rows of a vehicle (one per wheel): the model data. It owns the track and the
/// prescribed motion along it: together with a wheel's lead they say where to look for its
/// contact, so no evaluation has to search the whole track. [`TreadRows`] evaluates them.
#[derive(Debug, Clone)]
pub(crate) struct TreadConstraints {
    pub(crate) track: Track,
    pub(crate) drive: TrackDrive,
    pub(crate) wheels: Vec<TreadWheel>,
}

impl TreadConstraints {
    /// Where to start the search for a wheel's contact at time t.
    pub(crate) fn arc_length_hint(&self, wheel: &TreadWheel, t: f64) -> f64 {
        self.drive.arc_length_of_a(t) + wheel.lead
    }
}

/// The largest offset of a contact from its hint that starts the next search (m): a wheel's
/// contact lies within centimetres of its design place unless something has gone far wrong,
/// and then the hint is the safer start.
const SEARCH_OFFSET_REACH: f64 = 0.2;

/// The last contact geometry of each wheel, keyed by the wheel's centre and axle: one right-hand
/// side evaluates the rows at the same pose several times (Newton's last iterate, the rates,
/// the accelerations) and the contact forces there again. At a new pose the contact's search
/// starts from the last one's offset from the drive's hint (a wheel moves by millimetres
/// between evaluations): one arc-length iteration fewer than from the hint. Workspace data,
/// one per worker.
#[derive(Debug, Clone, Default)]
pub(crate) struct TreadCache {
    /// Per wheel: the pose's key, its geometry, and the contact's arc length less the hint.
    entries: Vec<Option<([f64; 6], TreadGeometry, f64)>>,
    pub(crate) hits: usize,
    pub(crate) misses: usize,
}

impl TreadCache {
    pub(crate) fn new(wheels: usize) -> Self {
        TreadCache {
            entries: vec![None; wheels],
            hits: 0,
            misses: 0,
        }
    }

    /// The geometry of wheel `i` at the pose of `sensor`, computed only if the pose changed.
    pub(crate) fn geometry(
        &mut self,
        rows: &TreadConstraints,
        i: usize,
        sensor: &SensorKinematics,
        t: f64,
    ) -> TreadGeometry {
        let r = &sensor.rotation;
        let key = [
            sensor.position[0],
            sensor.position[1],
            sensor.position[2],
            r[1],
            r[4],
            r[7],
        ];
        let last_offset = match &self.entries[i] {
            Some((k, g, _)) if *k == key => {
                self.hits += 1;
                return *g;
            }
            Some((_, _, offset)) if offset.abs() <= SEARCH_OFFSET_REACH => *offset,
            _ => 0.0,
        };
        self.misses += 1;
        let wheel = &rows.wheels[i];
        let hint = rows.arc_length_hint(wheel, t);
        let g = wheel_geometry(&rows.track, wheel, sensor, hint + last_offset);
        self.entries[i] = Some((key, g, g.s - hint));
        g
    }
}

/// The tread rows with a workspace's cache, as one runtime constraint.
pub(crate) struct TreadRows<'a> {
    pub(crate) rows: &'a TreadConstraints,
    pub(crate) cache: &'a std::cell::RefCell<TreadCache>,
}

impl RuntimeConstraint for TreadRows<'_> {
    fn count(&self) -> usize {
        self.rows.wheels.len()
    }

    fn check(&self, model: &model_api::ModelInfo) -> Result<(), String> {
        for w in &self.rows.wheels {
            if w.sensor >= model.sensors.len() {
                return Err(format!(
                    "tread contact: sensor index {} out of range, model `{}` has {} sensors",
                    w.sensor,
                    model.name,
                    model.sensors.len()
                ));
            }
            if !(w.radius.is_finite() && w.radius > 0.0) {
                return Err(format!(
                    "tread contact of `{}`: the wheel radius must be positive, got {} m",
                    model.sensors[w.sensor], w.radius
                ));
            }
        }
        Ok(())
    }

    fn eval(&self, ctx: &ConstraintContext, out: ConstraintRows<'_>) {
        let nq = ctx.x.q.len();
        let mut cache = self.cache.borrow_mut();
        for (i, wheel) in self.rows.wheels.iter().enumerate() {
            let sensor = &ctx.sensors[wheel.sensor];
            let geometry = cache.geometry(self.rows, i, sensor, ctx.x.t);
            if !ctx.rates_only {
                let row = &mut out.phi_q[i * nq..(i + 1) * nq];
                (out.phi[i], out.phi_t[i]) = tread_row(&geometry, sensor, ctx.x.qd, row);
            }
            if ctx.level == Level::Acceleration {
                out.gamma[i] = tread_gamma(&geometry, sensor);
            }
        }
    }
}
