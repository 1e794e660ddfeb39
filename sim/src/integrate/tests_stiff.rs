//! The BDF integrator on the classic stiff problems (Robertson, Van der Pol, HIRES), against
//! published reference solutions (the IVP Test Set of Mazzia and Magherini, computed by RADAU
//! at 1e-18), and on problems with exact solutions.
use super::bdf::{EVENT_TIME_TOLERANCE, JUMP_MARGIN};
use super::*;
use std::convert::Infallible;

/// Robertson's chemical kinetics (Hairer and Wanner, Solving ODE II, IV.1).
struct Robertson;
impl OdeSystem for Robertson {
    type Error = Infallible;
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
        dy[2] = 3e7 * y[1] * y[1];
        Ok(())
    }
}

/// Van der Pol in Hairer's scaling, epsilon = 1e-6 (mu = 1000 in time units of mu).
struct VanDerPol;
impl OdeSystem for VanDerPol {
    type Error = Infallible;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = y[1];
        dy[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / 1e-6;
        Ok(())
    }
}

/// HIRES: the High Irradiance RESponse of plant photomorphogenesis, 8 reactions (Schaefer 1975;
/// Hairer and Wanner, Solving ODE II, IV.10; the IVP Test Set's `hires`).
struct Hires;
impl OdeSystem for Hires {
    type Error = Infallible;
    fn dim(&self) -> usize {
        8
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007;
        dy[1] = 1.71 * y[0] - 8.75 * y[1];
        dy[2] = -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4];
        dy[3] = 8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3];
        dy[4] = -1.745 * y[4] + 0.43 * y[5] + 0.43 * y[6];
        dy[5] = -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6];
        dy[6] = 280.0 * y[5] * y[7] - 1.81 * y[6];
        dy[7] = -dy[6];
        Ok(())
    }
}

/// Prothero-Robinson: y_i' = lambda_i (y_i - g_i(t)) + g_i'(t), solution y = g for y(0) = g(0),
/// with transients decaying at rates up to 1e6.
struct ProtheroRobinson;
const LAMBDA: [f64; 3] = [-1.0, -1e4, -1e6];
fn g(t: f64) -> [f64; 3] {
    [t.sin(), t.cos(), (-t).exp()]
}
fn dg(t: f64) -> [f64; 3] {
    [t.cos(), -t.sin(), -(-t).exp()]
}
impl OdeSystem for ProtheroRobinson {
    type Error = Infallible;
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        let (gt, dgt) = (g(t), dg(t));
        for i in 0..3 {
            dy[i] = LAMBDA[i] * (y[i] - gt[i]) + dgt[i];
        }
        Ok(())
    }
}

fn relative_error(y: &[f64], reference: &[f64]) -> f64 {
    y.iter()
        .zip(reference)
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max)
}

/// Robertson's solution at t = 40 (the IVP Test Set's reference).
const ROBERTSON_AT_40: [f64; 3] = [0.7158270687193262, 9.185534764557e-6, 0.2841637457458];

#[test]
fn robertson_matches_the_reference_at_40_and_1e11() {
    let bdf = Bdf::with_tolerances(1e-8, 1e-14);
    let mut ws = bdf.workspace(3);
    let mut y = [1.0, 0.0, 0.0];
    let stats = bdf
        .integrate(&mut Robertson, 0.0, 40.0, &mut y, &mut ws)
        .unwrap();
    let e = relative_error(&y, &ROBERTSON_AT_40);
    assert!(e < 1e-6, "t = 40: {y:?}, relative error {e:e}");
    // Jacobians are reused across steps: far fewer than steps.
    assert!(stats.jacobian_evals * 5 < stats.accepted, "{stats:?}");
    let mut y = [1.0, 0.0, 0.0];
    let mut ws = bdf.workspace(3);
    bdf.integrate(&mut Robertson, 0.0, 1e11, &mut y, &mut ws)
        .unwrap();
    let at_1e11 = [
        2.083340149701255e-8,
        8.333360770334713e-14,
        0.999_999_979_166_505,
    ];
    let e = relative_error(&y, &at_1e11);
    assert!(e < 1e-4, "t = 1e11: {y:?}, relative error {e:e}");
}

/// The Test Set's reference at t = 321.8122 (RADAU5 in quadruple precision): each component to
/// 1e-6 of itself at rtol 1e-8 (1.2e-7 measured), with at most a Jacobian per 20 steps (one
/// per 70 measured).
#[test]
fn hires_matches_the_reference_at_321_8122() {
    let bdf = Bdf::with_tolerances(1e-8, 1e-12);
    let mut ws = bdf.workspace(8);
    let mut y = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057];
    let stats = bdf
        .integrate(&mut Hires, 0.0, 321.8122, &mut y, &mut ws)
        .unwrap();
    let reference = [
        0.7371312573325668e-3,
        0.1442485726316185e-3,
        0.5888729740967575e-4,
        0.1175651343283149e-2,
        0.2386356198831331e-2,
        0.6238968252742796e-2,
        0.2849998395185769e-2,
        0.2850001604814231e-2,
    ];
    let e = relative_error(&y, &reference);
    assert!(e < 1e-6, "{y:?}, relative error {e:e}");
    assert!(stats.jacobian_evals * 20 < stats.accepted, "{stats:?}");
}

#[test]
fn van_der_pol_matches_the_reference_and_the_explicit_method_needs_far_more_steps() {
    let bdf = Bdf::with_tolerances(1e-9, 1e-9);
    let mut ws = bdf.workspace(2);
    let mut y = [2.0, -0.66];
    let stats = bdf
        .integrate(&mut VanDerPol, 0.0, 2.0, &mut y, &mut ws)
        .unwrap();
    let reference = [1.706167732170483, -0.8928097010247975];
    let e = relative_error(&y, &reference);
    assert!(e < 1e-5, "{y:?}, relative error {e:e}");
    // Across the fast jumps the explicit method is held to steps near epsilon.
    let explicit = Dopri5::new(StepControl {
        rtol: 1e-6,
        atol: 1e-6,
        max_steps: 2_000_000,
        ..StepControl::default()
    });
    let mut dws = explicit.workspace(2);
    let mut y = [2.0, -0.66];
    let d = explicit
        .integrate(&mut VanDerPol, 0.0, 2.0, &mut y, &mut dws)
        .unwrap();
    assert!(
        d.accepted > 100 * stats.accepted,
        "explicit {d:?}, implicit {stats:?}"
    );
}

/// Stiff transients of 1e6 decay without forcing small steps, and the solution (exact: g) is
/// followed to the tolerance; the dense output between steps too.
#[test]
fn prothero_robinson_exact_solution_and_dense_output() {
    let bdf = Bdf::with_tolerances(1e-8, 1e-10);
    let mut ws = bdf.workspace(3);
    let mut y = g(0.0);
    let mut worst: f64 = 0.0;
    let mut t = 0.0;
    for k in 1..=100 {
        let t1 = 0.1 * k as f64;
        bdf.integrate(&mut ProtheroRobinson, t, t1, &mut y, &mut ws)
            .unwrap();
        t = t1;
        for (a, b) in y.iter().zip(g(t)) {
            worst = worst.max((a - b).abs());
        }
    }
    assert!(worst < 1e-6, "largest error {worst:e}");
    // The 100 outputs were interpolated, not stepped to: far fewer steps than outputs would
    // need at a step of 0.1 with the transients' rates (an explicit method: about 1e6 per unit).
    assert!(ws.stats().accepted < 2000, "{:?}", ws.stats());
}

/// f is affine in y, so the difference Jacobian is exact and one Newton correction solves each
/// step's formula: once the factors have shown that (a second correction of zero), the steps end
/// after their first, one evaluation each; the solution stays exact to the tolerance.
#[test]
fn a_linear_problem_takes_one_newton_iteration_per_step() {
    let bdf = Bdf::with_tolerances(1e-8, 1e-10);
    let mut ws = bdf.workspace(3);
    let mut y = g(0.0);
    let stats = bdf
        .integrate(&mut ProtheroRobinson, 0.0, 10.0, &mut y, &mut ws)
        .unwrap();
    let newton = stats.evaluations - stats.jacobian_evals * 4 - 1;
    let per_step = newton as f64 / (stats.accepted + stats.rejected) as f64;
    assert!(per_step < 1.3, "{per_step} evaluations per step: {stats:?}");
    for (a, b) in y.iter().zip(g(10.0)) {
        assert!((a - b).abs() < 1e-6, "{y:?} against {:?}", g(10.0));
    }
}

/// y' = lambda(t) (y - cos t) - sin t, solution cos t, with a stiffness that grows a
/// thousandfold over the interval (lambda from -1e3 to -1e6): a Jacobian kept for long
/// contracts Newton's iteration ever more slowly before it diverges.
struct Stiffening;
fn stiffness(t: f64) -> f64 {
    -(10f64).powf(3.0 + 0.3 * t)
}
impl OdeSystem for Stiffening {
    type Error = Infallible;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = stiffness(t) * (y[0] - t.cos()) - t.sin();
        Ok(())
    }
}

/// A Jacobian that lets Newton contract only slowly (rate above 0.1) is formed again once it
/// has served as many steps as it cost evaluations, rather than kept until Newton diverges:
/// 2.08 Newton evaluations per step (49 Jacobians), 2.58 with the Jacobian kept (26).
#[test]
fn a_slowly_contracting_jacobian_is_formed_again() {
    let bdf = Bdf::with_tolerances(1e-6, 1e-9);
    let mut ws = bdf.workspace(1);
    let mut y = [1.0];
    let stats = bdf
        .integrate(&mut Stiffening, 0.0, 10.0, &mut y, &mut ws)
        .unwrap();
    let newton = stats.evaluations - stats.jacobian_evals * 2 - 1;
    let per_step = newton as f64 / (stats.accepted + stats.rejected) as f64;
    assert!(per_step < 2.3, "{per_step} evaluations per step: {stats:?}");
    assert!(
        (y[0] - 10f64.cos()).abs() < 1e-5,
        "{} against {}",
        y[0],
        10f64.cos()
    );
}

/// A right-hand side that fails at a trial point is a shorter retry, not the end: y' = -y that
/// refuses to be evaluated beyond y < 0.2 ... it never needs to go there, but the first trial
/// step of 0.9 lands beyond t = 1.6 (y = 0.2) and fails.
#[derive(Debug)]
struct Refused;
impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "refused")
    }
}
impl std::error::Error for Refused {}
struct Picky;
impl OdeSystem for Picky {
    type Error = Refused;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Refused> {
        if t > 1.5 && t < 1.6 {
            return Err(Refused);
        }
        dy[0] = -y[0];
        Ok(())
    }
}

#[test]
fn a_failed_trial_point_is_retried_and_an_impossible_one_is_an_error_with_its_time() {
    let bdf = Bdf::new(StepControl {
        rtol: 1e-6,
        atol: 1e-9,
        ..StepControl::default()
    });
    let mut ws = bdf.workspace(1);
    let mut y = [1.0];
    let e = bdf
        .integrate(&mut Picky, 0.0, 3.0, &mut y, &mut ws)
        .unwrap_err();
    // The band 1.5 < t < 1.6 cannot be crossed: the step shrinks to h_min there and says so.
    match e {
        IntegrateError::StepTooSmall { t, .. } => assert!(t > 1.49 && t < 1.6, "{t}"),
        other => panic!("{other}"),
    }
    assert!(ws.stats().failed_stages > 0);
    // Before the band everything is as usual.
    let mut ws = bdf.workspace(1);
    let mut y = [1.0];
    bdf.integrate(&mut Picky, 0.0, 1.4, &mut y, &mut ws)
        .unwrap();
    assert!((y[0] - (-1.4f64).exp()).abs() < 1e-5);
}

#[test]
fn options_that_cannot_work_are_input_errors() {
    for bdf in [
        Bdf::with_tolerances(0.0, 1e-9),
        Bdf::with_tolerances(f64::NAN, 1e-9),
        Bdf::new(StepControl {
            h_min: 0.0,
            ..StepControl::default()
        }),
        Bdf::new(StepControl {
            h_init: Some(-1.0),
            ..StepControl::default()
        }),
    ] {
        let mut ws = bdf.workspace(3);
        let mut y = [1.0, 0.0, 0.0];
        assert!(matches!(
            bdf.integrate(&mut Robertson, 0.0, 1.0, &mut y, &mut ws),
            Err(IntegrateError::InvalidInput { .. })
        ));
    }
}

/// A ball dropped from 1 m onto a stiff floor (a spring of 1e6 per unit mass below y = 0): the
/// contact's onset is the event g = y, at t* = sqrt(2 / 9.81) exactly.
struct Drop;
impl OdeSystem for Drop {
    type Error = Infallible;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = y[1];
        dy[1] = -9.81 - 1e6 * y[0].min(0.0);
        Ok(())
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), Infallible> {
        g[0] = y[0];
        Ok(())
    }
}

#[test]
fn the_onset_of_a_contact_is_located_and_a_step_ends_there() {
    let bdf = Bdf::with_tolerances(1e-8, 1e-10);
    let mut ws = bdf.workspace(2);
    bdf.start(&mut Drop, 0.0, &[1.0, 0.0], &mut ws).unwrap();
    let onset = (2.0f64 / 9.81).sqrt();
    let mut ends = Vec::new();
    while ws.t() < 0.46 {
        bdf.step(&mut Drop, &mut ws).unwrap();
        ends.push(ws.t());
    }
    assert_eq!(ws.stats().events, 1, "{:?}", ws.stats());
    // A step ends just past the onset, within the event tolerance (before it the free fall is
    // a polynomial the steps follow exactly, so the located onset is the exact solution's).
    let past = |t: &&f64| **t >= onset - 1e-9 && **t <= onset + EVENT_TIME_TOLERANCE;
    assert!(
        ends.iter().any(|t| past(&t)),
        "onset {onset}, step ends {ends:?}"
    );
}

/// A stiff system whose right-hand side jumps at a known time T (Prothero-Robinson form,
/// y' = -1e4 (y - g) + g', with g = sin t before T and sin T + 2 (t - T) after: g' jumps from
/// cos T to 2); the exact solution is y = g.
struct Kinked {
    announced: bool,
}
const KINK: f64 = 1.0;
fn kinked(t: f64) -> (f64, f64) {
    if t < KINK {
        (t.sin(), t.cos())
    } else {
        (KINK.sin() + 2.0 * (t - KINK), 2.0)
    }
}
impl OdeSystem for Kinked {
    type Error = Infallible;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        let (g, dg) = kinked(t);
        dy[0] = -1e4 * (y[0] - g) + dg;
        Ok(())
    }
    fn next_discontinuity(&self, t: f64) -> f64 {
        if self.announced && t < KINK {
            KINK
        } else {
            f64::INFINITY
        }
    }
}

/// With the jump announced a step ends just before it, the dense output of that step is still
/// its own (the history starts again only with the next step), and the run needs fewer steps
/// than one that finds the jump by rejected steps.
#[test]
fn a_step_ends_at_an_announced_jump_and_the_history_starts_again_after_it() {
    let bdf = Bdf::with_tolerances(1e-8, 1e-10);
    let run = |announced: bool| {
        let mut sys = Kinked { announced };
        let mut ws = bdf.workspace(1);
        bdf.start(&mut sys, 0.0, &[0.0], &mut ws).unwrap();
        let mut worst = 0.0f64;
        let mut y = [0.0];
        while ws.t() < 2.0 {
            let t_old = ws.t();
            bdf.step(&mut sys, &mut ws).unwrap();
            // The dense output at a few points of the step just taken.
            for k in 1..4 {
                let t = t_old + (ws.t() - t_old) * k as f64 / 4.0;
                ws.interpolate(t, &mut y);
                worst = worst.max((y[0] - kinked(t).0).abs());
            }
            if announced && ws.t() < KINK {
                assert!(
                    ws.t() <= KINK - JUMP_MARGIN,
                    "a step across the jump: {}",
                    ws.t()
                );
            }
        }
        (*ws.stats(), worst)
    };
    let (landed, landed_error) = run(true);
    let (found, found_error) = run(false);
    assert_eq!(landed.discontinuities, 1, "{landed:?}");
    assert_eq!(found.discontinuities, 0);
    assert!(landed_error < 1e-7, "dense output off by {landed_error:e}");
    assert!(found_error < 1e-6, "dense output off by {found_error:e}");
    assert!(
        landed.accepted + landed.rejected < found.accepted + found.rejected,
        "landed {landed:?}, found {found:?}"
    );
}

/// a' = -50 a + 10 c, b' = a + c^2, c' = -c: f does not depend on b, an inactive component.
struct Tail {
    declare: bool,
}
impl OdeSystem for Tail {
    type Error = Infallible;
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = -50.0 * y[0] + 10.0 * y[2];
        dy[1] = y[0] + y[2] * y[2];
        dy[2] = -y[2];
        Ok(())
    }
    fn inactive_components(&self, mask: &mut [bool]) {
        mask[1] = self.declare;
    }
}

/// The iteration matrix factored on the active components only solves the same Newton systems
/// as the whole matrix: the same steps and iterations, the same solution to rounding.
#[test]
fn an_inactive_component_is_solved_from_the_active_ones() {
    let bdf = Bdf::with_tolerances(1e-8, 1e-10);
    let run = |declare: bool| {
        let mut y = [1.0, 0.0, 1.0];
        let mut ws = bdf.workspace(3);
        let stats = bdf
            .integrate(&mut Tail { declare }, 0.0, 2.0, &mut y, &mut ws)
            .unwrap();
        (y, stats)
    };
    let ((declared, s1), (whole, s2)) = (run(true), run(false));
    assert_eq!((s1.accepted, s1.rejected), (s2.accepted, s2.rejected));
    assert!(s1.evaluations < s2.evaluations, "one Jacobian column fewer");
    for (a, b) in declared.iter().zip(&whole) {
        assert!((a - b).abs() < 1e-9, "{declared:?} against {whole:?}");
    }
    // The exact b(2): the integral of a + c^2 with c = e^-t, a = (1 - 10/49) e^-50t + (10/49) e^-t.
    let (k, e1, e50) = (10.0 / 49.0, (-2.0f64).exp(), (-100.0f64).exp());
    let b = (1.0 - k) * (1.0 - e50) / 50.0 + k * (1.0 - e1) + 0.5 * (1.0 - e1 * e1);
    assert!(
        (declared[1] - b).abs() < 1e-6,
        "{} against {b}",
        declared[1]
    );
}

/// y' = 0 with a jump announced so that steps of 0.1 would end 1e-13 short of where a step
/// lands before it (0.3 + 1e-13, a margin before the jump) and leave a step below h_min; the
/// step is stretched to land there instead.
struct Still;
impl OdeSystem for Still {
    type Error = Infallible;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = 0.0;
        Ok(())
    }
    fn next_discontinuity(&self, t: f64) -> f64 {
        let jump = 0.3 + 1e-13 + JUMP_MARGIN;
        if t < jump { jump } else { f64::INFINITY }
    }
}

#[test]
fn a_step_just_short_of_a_jump_is_stretched_onto_it() {
    let bdf = Bdf::new(StepControl {
        h_init: Some(0.1),
        h_max: 0.1,
        ..StepControl::with_tolerances(1e-6, 1e-9)
    });
    let mut ws = bdf.workspace(1);
    bdf.start(&mut Still, 0.0, &[1.0], &mut ws).unwrap();
    let mut ends = Vec::new();
    while ws.t() < 1.0 {
        bdf.step(&mut Still, &mut ws).unwrap();
        ends.push(ws.t());
    }
    assert_eq!(ws.stats().discontinuities, 1, "{:?}", ws.stats());
    assert_eq!(ends[2], 0.3 + 1e-13, "{ends:?}");
}

/// An iterate taken after one correction is within the Newton tolerance of the formula's
/// solution: its error estimate stands, and the error test rejects few steps (Robertson to
/// t = 40 at rtol 1e-6: 5 of 152; an iterate judged by the wrong estimate costs 39 of 224).
#[test]
fn steps_ended_after_one_newton_correction_pass_their_error_test() {
    let bdf = Bdf::with_tolerances(1e-6, 1e-10);
    let mut ws = bdf.workspace(3);
    let mut y = [1.0, 0.0, 0.0];
    let stats = bdf
        .integrate(&mut Robertson, 0.0, 40.0, &mut y, &mut ws)
        .unwrap();
    assert!(stats.rejected * 10 < stats.accepted, "{stats:?}");
    let e = relative_error(&y, &ROBERTSON_AT_40);
    assert!(e < 1e-4, "t = 40: {y:?}, relative error {e:e}");
}
