//! The numeric reference engine: the recursive Newton-Euler formalism evaluated on `f64`,
//! interpreting the spec model at run time. The reference for tests and the baseline for
//! benchmarks; the generated code must agree with it.
use super::slot_arrays;
use crate::formalism::{constraints, dynamics, forces, sensors, JointValues, Mechanism};
use crate::info::model_info;
use model_api::{ConstraintEval, Dynamics, Inputs, ModelInfo, SensorKinematics};
use model_spec::Model;
use std::sync::Mutex;

pub struct NumericModel {
    model: Model,
    info: ModelInfo,
    /// The lowered mechanism for the last runtime parameter values seen.
    lowered: Mutex<(Vec<f64>, Mechanism<f64>)>,
}

impl NumericModel {
    pub fn new(model: Model) -> NumericModel {
        let info = model_info(&model);
        let params = info.default_parameters();
        let mech = Mechanism::new(&model, |k| params[k]);
        NumericModel { model, info, lowered: Mutex::new((params, mech)) }
    }

    fn with_mechanism<T>(&self, params: &[f64], f: impl FnOnce(&Mechanism<f64>) -> T) -> T {
        let mut cache = self.lowered.lock().unwrap_or_else(|e| e.into_inner());
        if cache.0 != params {
            *cache = (params.to_vec(), Mechanism::new(&self.model, |k| params[k]));
        }
        f(&cache.1)
    }
}

impl Dynamics for NumericModel {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn mass_matrix(&self, x: &Inputs, m: &mut [f64]) {
        let [q, _, _] = slot_arrays(x);
        self.with_mechanism(x.params, |mech| m.copy_from_slice(&dynamics::mass_matrix(mech, &q)));
    }
    fn bias(&self, x: &Inputs, bias: &mut [f64]) {
        let [q, qd, qdd] = slot_arrays(x);
        let jv = JointValues { q: &q, qd: &qd, qdd: &qdd };
        self.with_mechanism(x.params, |mech| bias.copy_from_slice(&dynamics::inverse_dynamics(mech, jv)));
    }
    fn forces(&self, x: &Inputs, q_forces: &mut [f64]) {
        let [q, qd, qdd] = slot_arrays(x);
        let jv = JointValues { q: &q, qd: &qd, qdd: &qdd };
        self.with_mechanism(x.params, |mech| q_forces.copy_from_slice(&forces::generalized_forces(&self.model, mech, jv)));
    }
    fn sensors(&self, x: &Inputs, out: &mut [SensorKinematics]) {
        let [q, qd, qdd] = slot_arrays(x);
        let jv = JointValues { q: &q, qd: &qd, qdd: &qdd };
        let flat = self.with_mechanism(x.params, |mech| sensors::sensor_outputs(&self.model, mech, jv));
        for (f, o) in flat.iter().zip(out.iter_mut()) {
            sensors::unpack(f, o);
        }
    }
    fn constraint_count(&self) -> usize {
        self.model.constraint_equations()
    }
    fn constraints(&self, x: &Inputs, out: &mut ConstraintEval) {
        let [q, qd, qdd] = slot_arrays(x);
        let jv = JointValues { q: &q, qd: &qd, qdd: &qdd };
        let c = self.with_mechanism(x.params, |mech| constraints::loop_constraints(&self.model, mech, jv));
        out.phi.copy_from_slice(&c.phi);
        out.phi_q.copy_from_slice(&c.phi_q);
        out.phi_t.copy_from_slice(&c.phi_t);
        out.gamma.copy_from_slice(&c.gamma);
    }
}

impl NumericModel {
    /// Mechanical energy at a state: kinetic, gravitational, elastic.
    pub fn energy(&self, x: &Inputs) -> crate::formalism::energy::Energy<f64> {
        let [q, qd, qdd] = slot_arrays(x);
        let jv = JointValues { q: &q, qd: &qd, qdd: &qdd };
        self.with_mechanism(x.params, |mech| crate::formalism::energy::energy(&self.model, mech, jv))
    }
    pub fn model(&self) -> &Model {
        &self.model
    }
}
