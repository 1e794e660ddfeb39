//! The symbolic equations of a model: the formalism run over `Sym`, giving one expression
//! graph and, per generated function, the list of its outputs.
use crate::formalism::{
    JointValues, Mechanism, articulated, constraints, dynamics, forces, sensors,
};
use crate::symbolic::{Graph, Input, Sym};
use model_spec::{DynamicsForm, Model};

/// Outputs of the generated functions, as nodes of `graph`.
#[derive(Debug, Clone)]
pub struct Equations {
    pub graph: Graph,
    pub nq: usize,
    /// Lower triangle of M, row by row: (0,0), (1,0), (1,1), (2,0), ...
    pub mass_lower: Vec<Sym>,
    pub bias: Vec<Sym>,
    pub forces: Vec<Sym>,
    /// Per sensor, in the layout of `formalism::sensors`.
    pub sensors: Vec<Vec<Sym>>,
    /// Loop-closure constraints: Phi, Phi_q (m x nq), Phi_t, gamma.
    pub constraints: constraints::ConstraintOutputs<Sym>,
    /// q'' by the articulated-body algorithm under `forces`, for a tree model generated with
    /// `dynamics = "recursive"` (`None`: the dense route).
    pub forward_dynamics: Option<Vec<Sym>>,
}

impl Equations {
    pub fn build(model: &Model) -> Equations {
        let recursive = model.dynamics == DynamicsForm::Recursive && model.constraints.is_empty();
        let (graph, (nq, mass_lower, bias, forces, sensors, constraints, forward)) =
            Graph::build(|| {
                let mech = Mechanism::<Sym>::new(model, |k| Sym::input(Input::Param(k as u16)));
                let (nq, nd) = (mech.nq, mech.nd);
                let slot = |free: fn(u16) -> Input, driven: fn(u16) -> Input| -> Vec<Sym> {
                    let f = (0..nq).map(|i| Sym::input(free(i as u16)));
                    f.chain((0..nd).map(|i| Sym::input(driven(i as u16))))
                        .collect()
                };
                let q = slot(Input::Q, Input::Driven);
                let qd = slot(Input::Qd, Input::DrivenRate);
                let zero = Sym::constant(0.0);
                let qdd: Vec<Sym> = (0..nq)
                    .map(|_| zero)
                    .chain((0..nd).map(|i| Sym::input(Input::DrivenAcc(i as u16))))
                    .collect();
                let x = JointValues {
                    q: &q,
                    qd: &qd,
                    qdd: &qdd,
                };
                let m = dynamics::mass_matrix(&mech, &q);
                let mass_lower = (0..nq)
                    .flat_map(|i| (0..=i).map(move |j| (i, j)))
                    .map(|(i, j)| m[i * nq + j])
                    .collect();
                let bias = dynamics::inverse_dynamics(&mech, x);
                let forces = forces::generalized_forces(model, &mech, x);
                let sensors = sensors::sensor_outputs(model, &mech, x);
                let constraints = constraints::loop_constraints(model, &mech, x);
                let forward = recursive.then(|| articulated::forward_dynamics(&mech, x, &forces));
                (nq, mass_lower, bias, forces, sensors, constraints, forward)
            });
        Equations {
            graph,
            nq,
            mass_lower,
            bias,
            forces,
            sensors,
            constraints,
            forward_dynamics: forward,
        }
    }

    /// Phi, Phi_q, Phi_t, gamma concatenated (the layout of the `constraints` function).
    pub fn constraint_outputs(&self) -> Vec<Sym> {
        let c = &self.constraints;
        c.phi
            .iter()
            .chain(&c.phi_q)
            .chain(&c.phi_t)
            .chain(&c.gamma)
            .copied()
            .collect()
    }

    pub fn sensor_outputs(&self) -> Vec<Sym> {
        self.sensors.iter().flatten().copied().collect()
    }
}
