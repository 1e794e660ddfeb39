//! Evaluation without generated code: the numeric reference engine (the formalism on `f64`)
//! and the interpreter of the symbolic graph.
pub mod interpreted;
pub mod numeric;

use model_api::Inputs;

/// Joint-space arrays by slot (free, then driven), with zero free accelerations.
pub(crate) fn slot_arrays(x: &Inputs) -> [Vec<f64>; 3] {
    let d = x.driven;
    let q = x.q.iter().copied().chain(d.iter().map(|v| v[0])).collect();
    let qd = x.qd.iter().copied().chain(d.iter().map(|v| v[1])).collect();
    let qdd =
        x.q.iter()
            .map(|_| 0.0)
            .chain(d.iter().map(|v| v[2]))
            .collect();
    [q, qd, qdd]
}
