//! The vehicle as a first-order ODE `y = [q; q']` for [`crate::integrate`], like
//! [`crate::constraints::ode::ReducedOde`] with the wheel-rail forces added: each evaluation
//! assembles the dependent coordinates from the independent ones (the entries of y only warm
//! start Newton), and after each step y is assembled in place so that the constraint residual
//! stays at the Newton tolerance.

use super::{Vehicle, VehicleError, VehicleWorkspace};
use crate::integrate::OdeSystem;

/// The time over which a rate's absolute error is worth the coordinates' (s): a tenth of a
/// second, the scale of the bogies' lateral motions (modes of 1 to 10 Hz). Against 1 s (the
/// coordinates' weight) it saves right-hand sides at a similar force error; 0.01 s costs
/// accuracy (docs/performance.md, "The vehicle's tolerances").
pub const RATE_TOLERANCE_TIME: f64 = 0.1;

pub struct VehicleOde<'a> {
    pub vehicle: &'a Vehicle,
    pub ws: &'a mut VehicleWorkspace,
}

impl OdeSystem for VehicleOde<'_> {
    type Error = VehicleError;
    fn dim(&self) -> usize {
        2 * self.vehicle.nq()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), VehicleError> {
        self.vehicle.accelerations(self.ws, t, y, dydt)
    }
    /// The dependent coordinates and their rates: every evaluation solves them again from the
    /// independent ones, so f does not depend on their entries in y. And the wheels' spin
    /// angles: a wheel is a body of revolution (equal diametral inertias, suspension and
    /// contact on its axle), so nothing depends on how far it has turned
    /// (`accelerations_do_not_depend_on_the_spin_angles`, vehicle/tests.rs).
    fn inactive_components(&self, mask: &mut [bool]) {
        let n = self.vehicle.nq();
        for &c in self.ws.reducer().dependent() {
            mask[c] = true;
            mask[n + c] = true;
        }
        for w in &self.vehicle.wheels {
            mask[w.spin] = true;
        }
    }
    /// The rates' absolute tolerance is the coordinates' over [`RATE_TOLERANCE_TIME`]: atol
    /// (m, rad) for q, atol / 0.1 s (m/s, rad/s) for q'.
    fn absolute_tolerance_weights(&self, weights: &mut [f64]) {
        let n = self.vehicle.nq();
        weights[n..].fill(1.0 / RATE_TOLERANCE_TIME);
    }
    /// [`Vehicle::event_functions`]: an implicit integrator ends a step at each contact's onset
    /// and where a wheel passes onto the next track segment.
    fn next_discontinuity(&self, t: f64) -> f64 {
        self.vehicle.next_drive_jump(t)
    }
    fn event_count(&self) -> usize {
        self.vehicle.event_count()
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> Result<(), VehicleError> {
        self.vehicle.event_functions(self.ws, t, y, g)
    }
    fn after_step(&mut self, t: f64, y: &mut [f64]) -> Result<bool, VehicleError> {
        let choices = self.ws.reducer().partition().choices;
        self.vehicle.assemble(self.ws, t, y)?;
        // f depends on y only through its independent entries, which assembly keeps, unless
        // the assembly chose a new partition.
        Ok(self.ws.reducer().partition().choices != choices)
    }
}
