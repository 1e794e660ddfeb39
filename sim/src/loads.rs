//! External loads as generalised forces: a force and a moment applied at a point that moves
//! with a sensor frame (a wheel centre, a contact point beside it) act on the coordinates as
//! `Q = J_P^T F + J_w^T M` (physics.md 4.2), with the point's Jacobian from the sensor's:
//! `J_P = J_v - [r]x J_w` for the point at `r = P - p_sensor` (ground frame).
use model_api::SensorKinematics;

/// Adds to `q_forces` the generalised forces of `force` (N) and `moment` (N m) applied at
/// `point` (ground frame, m) on the body that carries `sensor`.
pub fn add_generalized_forces(
    sensor: &SensorKinematics,
    point: [f64; 3],
    force: [f64; 3],
    moment: [f64; 3],
    q_forces: &mut [f64],
) {
    let nq = q_forces.len();
    let r = [0, 1, 2].map(|i| point[i] - sensor.position[i]);
    // Q_j = F . (J_v,j + J_w,j x r) + M . J_w,j = F . J_v,j + J_w,j . (r x F + M)
    let torque = [
        r[1] * force[2] - r[2] * force[1] + moment[0],
        r[2] * force[0] - r[0] * force[2] + moment[1],
        r[0] * force[1] - r[1] * force[0] + moment[2],
    ];
    let j = &sensor.jacobian;
    for (c, q) in q_forces.iter_mut().enumerate() {
        *q += (0..3)
            .map(|i| j[i * nq + c] * force[i] + j[(3 + i) * nq + c] * torque[i])
            .sum::<f64>();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_api::Inputs;

    /// Power balance: Q . q' equals the power of the load at the point, F . v_P + M . w, with
    /// v_P = v_sensor + w x r from the sensor's own velocities (not from its Jacobian).
    #[test]
    fn generalized_forces_deliver_the_power_of_the_load() {
        for name in ["free_body", "spatial_chain", "bogie_tree"] {
            let model = generated::by_name(name).unwrap();
            let info = model.info();
            let nq = info.nq();
            let mut seed = 17u64;
            let mut next = || {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            };
            for _ in 0..10 {
                let q: Vec<f64> = (0..nq).map(|_| next()).collect();
                // driven coordinates at rest, so that the sensor velocity is J q' alone
                let qd: Vec<f64> = (0..nq).map(|_| 2.0 * next()).collect();
                let driven: Vec<[f64; 3]> =
                    info.driven.iter().map(|_| [next(), 0.0, 0.0]).collect();
                let params = info.default_parameters();
                let x = Inputs {
                    q: &q,
                    qd: &qd,
                    driven: &driven,
                    t: 0.0,
                    params: &params,
                };
                let mut sensors = vec![SensorKinematics::new(nq); info.sensors.len()];
                model.sensors(&x, &mut sensors);
                for s in &sensors {
                    let r = [0.1 * next(), 0.2 * next(), 0.3 * next()];
                    let point = [0, 1, 2].map(|i| s.position[i] + r[i]);
                    let (force, moment) = (
                        [1e3 * next(), 1e3 * next(), 1e3 * next()],
                        [50.0 * next(), 50.0 * next(), 50.0 * next()],
                    );
                    let mut q_forces = vec![0.0; nq];
                    add_generalized_forces(s, point, force, moment, &mut q_forces);
                    let w = s.angular_velocity;
                    let v = [0, 1, 2].map(|i| {
                        s.velocity[i]
                            + [
                                w[1] * r[2] - w[2] * r[1],
                                w[2] * r[0] - w[0] * r[2],
                                w[0] * r[1] - w[1] * r[0],
                            ][i]
                    });
                    let power: f64 = (0..3).map(|i| force[i] * v[i] + moment[i] * w[i]).sum();
                    let generalized: f64 = q_forces.iter().zip(&qd).map(|(f, v)| f * v).sum();
                    assert!(
                        (generalized - power).abs() < 1e-10 * (1.0 + power.abs()),
                        "{name}: Q.q' = {generalized}, power = {power}"
                    );
                }
            }
        }
    }
}
