//! `tram eval --reduced` and `tram models` on the loop models of docs/loops.md, end to end:
//! the program's reduced equations against the closed forms and the runtime library's.
use model_api::Inputs;
use sim::constraints::{ConstrainedSystem, Reducer, ReducerOptions};
use std::f64::consts::PI;

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// Angle difference wrapped to (-pi, pi].
fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(2.0 * PI);
    if r > PI { r - 2.0 * PI } else { r }
}

fn tram(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_tram"))
        .args(args)
        .output()
        .expect("tram runs")
}

fn state_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tram-loops-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn tram_eval_reduced_assembles_the_four_bar_and_prints_consistent_reduced_equations() {
    let theta = 0.7;
    let path = state_file(
        "four_bar.json",
        &format!(r#"{{"q": [{theta}, -0.9, -1.9], "qd": [3.0, 0.0, 0.0]}}"#),
    );
    let o = tram(&[
        "eval",
        "four_bar",
        "--state",
        path.to_str().unwrap(),
        "--reduced",
        "--independent",
        "theta",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "independent",
        "dependent",
        "q",
        "qd",
        "M_reduced",
        "Q_reduced",
        "lambda",
        "qdd",
        "phi",
        "phi_q",
        "gamma",
    ] {
        assert!(v.get(key).is_some(), "field `{key}` missing: {v}");
    }
    assert_eq!(v["independent"], serde_json::json!(["theta"]));
    assert_eq!(v["dependent"], serde_json::json!(["phi", "psi"]));
    let (q, qd, qdd) = (numbers(&v["q"]), numbers(&v["qd"]), numbers(&v["qdd"]));
    assert_eq!(
        (q[0], qd[0]),
        (theta, 3.0),
        "independent entries must be kept"
    );
    // the assembled rocker angle is the closed form's
    let (a, b, c, d) = (0.1f64, 0.35f64, 0.3f64, 0.4f64);
    let alpha = -theta;
    let (p, qq) = (2.0 * c * (d - a * alpha.cos()), -2.0 * a * c * alpha.sin());
    let r = b * b - a * a - c * c - d * d + 2.0 * a * d * alpha.cos();
    let psi = -(qq.atan2(p) + (r / p.hypot(qq)).acos());
    assert!(
        wrap(q[2] - psi).abs() < 1e-10,
        "assembled psi {} closed form {psi}",
        q[2]
    );
    assert!(
        amax(&numbers(&v["phi"])) < 1e-12,
        "phi at the assembled state: {}",
        v["phi"]
    );
    // M~ v'' = Q~ (1 x 1), and Phi_q q'' = gamma, Phi_q q' = 0 at the printed state
    let m_red = v["M_reduced"][0][0].as_f64().unwrap();
    let q_red = numbers(&v["Q_reduced"])[0];
    assert!(
        (m_red * qdd[0] - q_red).abs() <= 1e-12 * q_red.abs().max(1.0),
        "M~ {m_red} * theta'' {} != Q~ {q_red}",
        qdd[0]
    );
    let gamma = numbers(&v["gamma"]);
    for (i, row) in v["phi_q"].as_array().unwrap().iter().enumerate() {
        let row = numbers(row);
        let acc: f64 = row.iter().zip(&qdd).map(|(x, y)| x * y).sum();
        let vel: f64 = row.iter().zip(&qd).map(|(x, y)| x * y).sum();
        assert!(
            (acc - gamma[i]).abs() < 1e-10 * (1.0 + gamma[i].abs()),
            "row {i}: Phi_q q'' = {acc}, gamma = {}",
            gamma[i]
        );
        assert!(vel.abs() < 1e-12, "row {i}: Phi_q q' = {vel}");
    }
    assert_eq!(numbers(&v["lambda"]).len(), 2);
    // the same through the model library: qdd and lambda of the Reducer
    let model = generated::by_name("four_bar").unwrap();
    let sys = ConstrainedSystem::new(model.as_ref());
    let mut red = Reducer::new(&sys, ReducerOptions::default()).unwrap();
    red.pin_independent(&[0]).unwrap();
    let x = Inputs {
        q: &q,
        qd: &qd,
        driven: &[],
        t: 0.0,
        params: &[],
    };
    let rr = red.accelerations(&sys, &x).unwrap();
    for (j, (lib, cli)) in rr.qdd.iter().zip(&qdd).enumerate() {
        assert!(
            (lib - cli).abs() <= 1e-12 * (1.0 + cli.abs()),
            "qdd[{j}]: library {lib} tram {cli}"
        );
    }

    // a rocker angle the linkage cannot reach (psi = 0: |B - A| >= 0.6 > 0.35): exit 1 with the residual
    let path = state_file("four_bar_bad.json", r#"{"q": [0.0, -0.9, 0.0]}"#);
    let o = tram(&[
        "eval",
        "four_bar",
        "--state",
        path.to_str().unwrap(),
        "--reduced",
        "--independent",
        "psi",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("cannot assemble") && err.contains("max |Phi|"),
        "{err}"
    );

    // a model without constraints: every coordinate independent, M~ = M
    let o = tram(&["eval", "double_pendulum", "--reduced"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["independent"], serde_json::json!(["q1", "q2"]));
    assert_eq!(v["dependent"], serde_json::json!([]));
    assert_eq!(v["M_reduced"], v["M"]);
    assert!(v.get("phi").is_none(), "no constraint rows expected: {v}");
}

#[test]
fn tram_models_lists_constraint_counts_and_dof_of_the_loop_models() {
    let o = tram(&["models"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    for (name, nq, m, dof) in [
        ("four_bar", 3, 2, 1),
        ("slider_crank", 3, 2, 1),
        ("spatial_loop", 4, 3, 1),
        ("ball_pendulum", 6, 3, 3),
    ] {
        let line = out
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("{name} not listed: {out}"));
        let f: Vec<usize> = line
            .split_whitespace()
            .skip(1)
            .take(3)
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(f, vec![nq, m, dof], "{line}");
    }
}
