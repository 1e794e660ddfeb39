//! Sensor kinematics as a flat list of scalars per sensor, in the layout of
//! `model_api::SensorKinematics`: position (3), rotation (9, row-major), velocity (3),
//! angular velocity (3), acceleration bias (6), then the 6 x nq Jacobian.
use super::dynamics::JointValues;
use super::kinematics::{mounted, point_jacobian, world_frames};
use super::mechanism::Mechanism;
use super::real::Real;
use model_spec::{Attachment, Model};

/// Scalars per sensor before the Jacobian.
pub const SENSOR_HEADER: usize = 24;
/// The acceleration bias's rows: all that needs the velocity products (the rest is the
/// velocity level).
pub const ACCELERATION_ROWS: std::ops::Range<usize> = 18..24;
/// The rows that depend on the rates: velocity, angular velocity and acceleration bias.
pub const RATE_ROWS: std::ops::Range<usize> = 12..24;

/// Flat outputs of every sensor. `x.qdd` must hold zero free accelerations (and the driven
/// accelerations), so the accelerations are the bias J' q'.
pub fn sensor_outputs<S: Real>(
    model: &Model,
    mech: &Mechanism<S>,
    x: JointValues<S>,
) -> Vec<Vec<S>> {
    let world = world_frames(mech, x);
    model
        .sensors
        .iter()
        .map(|s| {
            let mount = mech.mount(&Attachment {
                body: s.body,
                placement: s.placement.clone(),
            });
            let k = mounted(&world, &mount);
            let mut out = Vec::with_capacity(SENSOR_HEADER + 6 * mech.nq);
            out.extend(k.origin.0);
            out.extend(k.rotation.0.iter().flatten().copied());
            out.extend(k.velocity.0);
            out.extend(k.angular_velocity.0);
            out.extend(k.acceleration.0);
            out.extend(k.angular_acceleration.0);
            out.extend(point_jacobian(mech, &world, mount.frame, k.origin));
            out
        })
        .collect()
}

/// Copies one sensor's flat outputs into the runtime buffer.
pub fn unpack(flat: &[f64], out: &mut model_api::SensorKinematics) {
    out.position.copy_from_slice(&flat[0..3]);
    out.rotation.copy_from_slice(&flat[3..12]);
    out.velocity.copy_from_slice(&flat[12..15]);
    out.angular_velocity.copy_from_slice(&flat[15..18]);
    out.acceleration_bias.copy_from_slice(&flat[18..24]);
    out.jacobian.copy_from_slice(&flat[SENSOR_HEADER..]);
}
