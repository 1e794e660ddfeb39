use super::*;
use std::convert::Infallible;

/// y'' = -y as [y, y'].
struct Oscillator;
impl OdeSystem for Oscillator {
    type Error = Infallible;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
}

/// Planar Kepler problem, mu = 1: [x, y, vx, vy].
struct Kepler;
impl OdeSystem for Kepler {
    type Error = Infallible;
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        let r3 = (y[0] * y[0] + y[1] * y[1]).powf(1.5);
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = -y[0] / r3;
        dy[3] = -y[1] / r3;
        Ok(())
    }
}

fn kepler_energy(y: &[f64]) -> f64 {
    0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / (y[0] * y[0] + y[1] * y[1]).sqrt()
}

/// y' = y^2, y(0) = 1: blows up at t = 1.
struct BlowUp;
impl OdeSystem for BlowUp {
    type Error = Infallible;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = y[0] * y[0];
        Ok(())
    }
}

#[test]
fn dopri5_harmonic_oscillator_to_1e9() {
    let solver = Dopri5::with_tolerances(1e-12, 1e-14);
    let mut ws = solver.workspace(2);
    let mut y = [1.0, 0.0];
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    // Many output points: the carried step size keeps successive calls cheap.
    for i in 1..=100 {
        let t1 = 0.1 * i as f64;
        solver
            .integrate(&mut Oscillator, t, t1, &mut y, &mut ws)
            .unwrap();
        t = t1;
        worst = worst
            .max((y[0] - t.cos()).abs())
            .max((y[1] + t.sin()).abs());
    }
    assert_eq!(t, 10.0);
    assert!(worst < 1e-9, "max error {worst:e}");
}

#[test]
fn dopri5_kepler_orbit_energy_and_period() {
    // Eccentricity 0.5, semi-major axis 1: period 2 pi, start at periapsis.
    let e: f64 = 0.5;
    let mut y = [1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()];
    let y0 = y;
    let e0 = kepler_energy(&y);
    let solver = Dopri5::with_tolerances(1e-11, 1e-13);
    let mut ws = solver.workspace(4);
    let period = 2.0 * std::f64::consts::PI;
    let mut worst: f64 = 0.0;
    for k in 0..3 {
        let stats = solver
            .integrate(
                &mut Kepler,
                k as f64 * period,
                (k + 1) as f64 * period,
                &mut y,
                &mut ws,
            )
            .unwrap();
        assert!(stats.accepted > 100);
        worst = worst.max(((kepler_energy(&y) - e0) / e0).abs());
    }
    assert!(worst < 1e-9, "relative energy error {worst:e}");
    // Back at periapsis after three periods.
    let pos_err = ((y[0] - y0[0]).powi(2) + (y[1] - y0[1]).powi(2)).sqrt();
    assert!(pos_err < 1e-7, "position error after 3 periods {pos_err:e}");
}

#[test]
fn dopri5_reports_blow_up_with_time() {
    let solver = Dopri5::new(StepControl {
        max_steps: 10_000,
        h_min: 1e-10,
        ..StepControl::with_tolerances(1e-8, 1e-8)
    });
    let mut ws = solver.workspace(1);
    let mut y = [1.0];
    let err = solver
        .integrate(&mut BlowUp, 0.0, 2.0, &mut y, &mut ws)
        .unwrap_err();
    let t = match err {
        IntegrateError::StepTooSmall { t, .. }
        | IntegrateError::MaxSteps { t, .. }
        | IntegrateError::NonFinite { t } => t,
        e => panic!("unexpected {e}"),
    };
    assert!((t - 1.0).abs() < 1e-3, "failure at t = {t}");
    let limited = Dopri5::new(StepControl {
        max_steps: 5,
        ..StepControl::with_tolerances(1e-10, 1e-10)
    });
    let mut ws = limited.workspace(2);
    let mut y = [1.0, 0.0];
    let err = limited
        .integrate(&mut Oscillator, 0.0, 10.0, &mut y, &mut ws)
        .unwrap_err();
    assert!(
        matches!(err, IntegrateError::MaxSteps { steps: 5, t } if t > 0.0 && t < 10.0),
        "{err}"
    );
}

#[test]
fn dopri5_fixed_step_global_order_is_five() {
    let error_at = |h: f64| {
        let solver = Dopri5::new(StepControl {
            rtol: 1e6,
            atol: 1e6,
            h_init: Some(h),
            h_max: h,
            ..StepControl::default()
        });
        let mut ws = solver.workspace(2);
        let mut y = [1.0, 0.0];
        let stats = solver
            .integrate(&mut Oscillator, 0.0, 2.0, &mut y, &mut ws)
            .unwrap();
        assert_eq!(stats.accepted, (2.0 / h).round() as usize, "fixed steps");
        ((y[0] - 2f64.cos()).powi(2) + (y[1] + 2f64.sin()).powi(2)).sqrt()
    };
    assert_observed_order([error_at(0.2), error_at(0.1), error_at(0.05)], 5.0, 0.15);
}

/// The order `log2(e_h / e_h/2)` of errors at steps h, h/2 and h/4 is `order` within `tol`.
fn assert_observed_order(errors: [f64; 3], order: f64, tol: f64) {
    for (coarse, fine) in [(errors[0], errors[1]), (errors[1], errors[2])] {
        let observed = (coarse / fine).log2();
        assert!(
            (observed - order).abs() < tol,
            "observed order {observed} (errors {coarse:e}, {fine:e})"
        );
    }
}

/// Options that cannot work are input errors at once, not a failure deep in the run.
#[test]
fn invalid_options_are_input_errors() {
    fn refused<I: Integrator>(solver: &I, t1: f64, ws: &mut I::Workspace) -> bool {
        let r = solver.integrate(&mut Oscillator, 0.0, t1, &mut [1.0, 0.0], ws);
        matches!(r, Err(IntegrateError::InvalidInput { .. }))
    }
    let d = Dopri5::default();
    let bad = [
        (
            Dopri5::new(StepControl {
                h_init: Some(0.0),
                ..d.control
            }),
            1.0,
        ),
        (
            Dopri5::new(StepControl {
                h_init: Some(f64::NAN),
                ..d.control
            }),
            1.0,
        ),
        (
            Dopri5::new(StepControl {
                h_max: 0.0,
                ..d.control
            }),
            1.0,
        ),
        (
            Dopri5::new(StepControl {
                rtol: f64::NAN,
                ..d.control
            }),
            1.0,
        ),
        (d, f64::INFINITY),
    ];
    for (solver, t1) in bad {
        assert!(
            refused(&solver, t1, &mut solver.workspace(2)),
            "{solver:?} to t1 = {t1}"
        );
    }
}

/// y' = -y, but the right-hand side refuses any stage more than 0.05 s after the last accepted
/// point (a stand-in for a constraint assembly that fails far from the manifold), and refuses
/// everything after `wall`.
struct Fussy {
    last_accepted: f64,
    wall: f64,
}

#[derive(Debug)]
struct Refused(f64);
impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "refused at {}", self.0)
    }
}
impl std::error::Error for Refused {}

impl OdeSystem for Fussy {
    type Error = Refused;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Refused> {
        if t - self.last_accepted > 0.05 + 1e-12 || t > self.wall {
            return Err(Refused(t));
        }
        dy[0] = -y[0];
        Ok(())
    }
    fn after_step(&mut self, t: f64, _y: &mut [f64]) -> Result<bool, Refused> {
        self.last_accepted = t;
        Ok(false)
    }
}

#[test]
fn dopri5_retries_a_step_whose_stage_fails_and_reports_the_cause_when_it_cannot() {
    let solver = Dopri5::new(StepControl {
        h_init: Some(0.5),
        ..StepControl::with_tolerances(1e-10, 1e-12)
    });
    let mut ws = solver.workspace(1);
    let mut sys = Fussy {
        last_accepted: 0.0,
        wall: f64::INFINITY,
    };
    let mut y = [1.0];
    let stats = solver
        .integrate(&mut sys, 0.0, 1.0, &mut y, &mut ws)
        .unwrap();
    assert!(stats.failed_stages >= 2, "{stats:?}");
    assert!(stats.rejected >= stats.failed_stages);
    assert!((y[0] - (-1.0f64).exp()).abs() < 1e-9, "{}", y[0]);
    // a wall no step can pass: the error is the system's, at the wall, not a bare step size
    let mut sys = Fussy {
        last_accepted: 0.0,
        wall: 0.3,
    };
    let mut ws = solver.workspace(1);
    let err = solver
        .integrate(&mut sys, 0.0, 1.0, &mut [1.0], &mut ws)
        .unwrap_err();
    match err {
        IntegrateError::System { t, source } => {
            assert!(t > 0.3 && t < 0.3 + 1e-6, "t = {t}");
            assert!(source.0 > 0.3, "{source}");
        }
        e => panic!("unexpected {e}"),
    }
}

/// Dopri5 stepped through the [`Stepper`] trait past output times 0.01 apart (no stop time):
/// the largest error of the dense output, of the step ends, the outputs inside a step, the
/// steps.
fn dense_output_errors<S: OdeSystem>(sys: &mut S) -> (f64, f64, usize, Stats) {
    let solver = Dopri5::with_tolerances(1e-8, 1e-10);
    let mut ws = solver.workspace(2);
    solver.start(sys, 0.0, &[1.0, 0.0], &mut ws).unwrap();
    let mut y = [0.0; 2];
    let (mut worst, mut worst_at_ends, mut inside) = (0.0f64, 0.0f64, 0);
    let mut next = 0.01;
    let error = |t: f64, y: &[f64]| (y[0] - t.cos()).abs().max((y[1] + t.sin()).abs());
    while ws.t() < 10.0 {
        solver.step(sys, &mut ws).unwrap();
        ws.interpolate(ws.t(), &mut y);
        worst_at_ends = worst_at_ends.max(error(ws.t(), &y));
        while next <= ws.t() {
            ws.interpolate(next, &mut y);
            worst = worst.max(error(next, &y));
            inside += usize::from(next < ws.t());
            next += 0.01;
        }
    }
    assert_eq!(ws.order(), 5);
    // The polynomial meets the state at the step's end.
    let mut before = [0.0; 2];
    ws.interpolate(ws.t(), &mut y);
    ws.interpolate(ws.t() - 1e-9, &mut before);
    assert!((y[0] - before[0]).abs() < 1e-8 && (y[1] - before[1]).abs() < 1e-8);
    (worst, worst_at_ends, inside, *ws.stats())
}

/// The dense output between Dopri5's step ends follows the exact solution as closely as the
/// steps do.
#[test]
fn dopri5_dense_output_follows_the_oscillator_between_free_steps() {
    let (worst, worst_at_ends, inside, stats) = dense_output_errors(&mut Oscillator);
    // The steps are longer than the outputs' spacing: most outputs fall inside a step.
    assert!(stats.accepted < 200, "{stats:?}");
    assert!(inside > 900, "{inside} outputs inside steps");
    // As accurate between the step ends as at them (the global error dominates).
    assert!(
        worst < 1.5 * worst_at_ends,
        "dense output off by {worst:e}, the step ends by {worst_at_ends:e}"
    );
}

/// The oscillator until its first accepted step, ten times faster after it (the after-step
/// hook says f changed, as a constraint partition that changes does).
struct Switched {
    after: bool,
}
impl OdeSystem for Switched {
    type Error = Infallible;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        Oscillator.rhs(t, y, dy)?;
        let rate = if self.after { 10.0 } else { 1.0 };
        dy.iter_mut().for_each(|v| *v *= rate);
        Ok(())
    }
    fn after_step(&mut self, _t: f64, _y: &mut [f64]) -> Result<bool, Infallible> {
        self.after = true;
        Ok(true)
    }
}

/// Where f changed at a step's end, the dense output is still the step's own: the same as
/// without the change, though the derivative there was evaluated again.
#[test]
fn dopri5_dense_output_is_the_steps_own_where_f_changed_at_its_end() {
    fn mid_step<S: OdeSystem>(sys: &mut S) -> ([f64; 2], f64, Stats) {
        let solver = Dopri5::with_tolerances(1e-8, 1e-10);
        let mut ws = solver.workspace(2);
        solver.start(sys, 0.0, &[1.0, 0.0], &mut ws).unwrap();
        solver.step(sys, &mut ws).unwrap();
        let mut y = [0.0; 2];
        ws.interpolate(0.5 * ws.t(), &mut y);
        (y, ws.t(), *ws.stats())
    }
    let (plain, t_plain, plain_stats) = mid_step(&mut Oscillator);
    let (switched, t_switched, switched_stats) = mid_step(&mut Switched { after: false });
    assert_eq!(t_plain, t_switched);
    assert_eq!(switched_stats.evaluations, plain_stats.evaluations + 1);
    assert_eq!(plain, switched);
    let t = 0.5 * t_plain;
    assert!((plain[0] - t.cos()).abs() < 1e-9, "{plain:?} at {t}");
}

/// The continuous extension is of order 4: over one step of size h from y(0) = (1, 0) its error
/// at mid-step falls 2^5 = 32 times per halving of h (a local error of order h^5).
#[test]
fn dopri5_dense_output_is_of_order_four() {
    let mid_step_error = |h: f64| {
        let solver = Dopri5::new(StepControl {
            rtol: 1e6,
            atol: 1e6,
            h_init: Some(h),
            h_max: h,
            ..StepControl::default()
        });
        let mut ws = solver.workspace(2);
        solver
            .start(&mut Oscillator, 0.0, &[1.0, 0.0], &mut ws)
            .unwrap();
        solver.step(&mut Oscillator, &mut ws).unwrap();
        assert_eq!(ws.t(), h);
        let mut y = [0.0; 2];
        let t = 0.5 * h;
        ws.interpolate(t, &mut y);
        ((y[0] - t.cos()).powi(2) + (y[1] + t.sin()).powi(2)).sqrt()
    };
    let errors = [
        mid_step_error(0.4),
        mid_step_error(0.2),
        mid_step_error(0.1),
    ];
    assert_observed_order(errors, 5.0, 0.3);
}

/// A step limit counts from a start: Dopri5 starts again at each `integrate` call, so pieces
/// of fewer steps each pass where one call over the whole span does not.
#[test]
fn the_step_limit_counts_from_each_start() {
    let limited = Dopri5::new(StepControl {
        max_steps: 20,
        ..StepControl::with_tolerances(1e-8, 1e-10)
    });
    let mut ws = limited.workspace(2);
    let mut y = [1.0, 0.0];
    assert!(matches!(
        limited.integrate(&mut Oscillator, 0.0, 10.0, &mut y, &mut ws),
        Err(IntegrateError::MaxSteps { steps: 20, .. })
    ));
    let mut ws = limited.workspace(2);
    let mut y = [1.0, 0.0];
    for k in 0..10 {
        let stats = limited
            .integrate(&mut Oscillator, k as f64, (k + 1) as f64, &mut y, &mut ws)
            .unwrap();
        assert!(stats.accepted + stats.rejected < 20, "{stats:?}");
    }
    assert!((y[0] - 10f64.cos()).abs() < 1e-6, "{y:?}");
}

/// The options both adaptive methods share are checked alike.
#[test]
fn a_step_control_that_cannot_work_is_an_input_error_for_both_methods() {
    let d = StepControl::default();
    for control in [
        StepControl { safety: 0.0, ..d },
        StepControl { safety: 1.5, ..d },
        StepControl {
            min_factor: 2.0,
            ..d
        },
        StepControl {
            max_factor: 0.5,
            ..d
        },
        StepControl { max_steps: 0, ..d },
        StepControl {
            h_max: d.h_min,
            ..d
        },
    ] {
        let dopri5 = Dopri5::new(control);
        let bdf = Bdf::new(control);
        let mut y = [1.0, 0.0];
        let is_input_error = |r: Result<Stats, IntegrateError<Infallible>>| {
            matches!(r, Err(IntegrateError::InvalidInput { .. }))
        };
        assert!(is_input_error(dopri5.integrate(
            &mut Oscillator,
            0.0,
            1.0,
            &mut y,
            &mut dopri5.workspace(2)
        )));
        assert!(is_input_error(bdf.integrate(
            &mut Oscillator,
            0.0,
            1.0,
            &mut y,
            &mut bdf.workspace(2)
        )));
    }
}
