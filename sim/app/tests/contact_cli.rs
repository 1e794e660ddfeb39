//! `tram contact` run as a program: JSON values against the reference data, exit codes.
use std::process::Command;

fn tram(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tram"))
        .arg("contact")
        .args(args)
        .output()
        .expect("tram runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = tram(args);
    assert!(
        out.status.success(),
        "tram contact {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

fn field(v: &serde_json::Value, name: &str) -> f64 {
    v[name]
        .as_f64()
        .unwrap_or_else(|| panic!("field {name} missing in {v}"))
}

const TRAM_WHEEL: [&str; 6] = [
    "--load",
    "30000",
    "--wheel-radius",
    "0.32",
    "--rail-radius",
    "0.2",
];

#[test]
fn hertz_ellipse_matches_reference_example() {
    // reference/hertz_worked_examples.csv: tram wheel D = 0.64 m on rail head R = 0.2 m, 30 kN,
    // E = 2.1e11 Pa, nu = 0.3 (the defaults): a = 4.2758 mm, b = 3.1267 mm (5 digits printed).
    let mut args = TRAM_WHEEL.to_vec();
    args.extend(["--creepage", "0,0,0", "--json"]);
    let v = json(&args);
    assert!((field(&v, "a") / 4.2758e-3 - 1.0).abs() < 2e-5);
    assert!((field(&v, "b") / 3.1267e-3 - 1.0).abs() < 2e-5);
    assert!((field(&v, "a_over_b") - 4.2758 / 3.1267).abs() < 1e-4);
    assert_eq!(field(&v, "fx"), 0.0);
    assert_eq!(field(&v, "u"), 0.0);
}

#[test]
fn linear_forces_by_hand_from_the_tables() {
    // nu = 0.25 is a column of reference/kalker_coefficients.csv, so the coefficients are a linear
    // interpolation in b/a = 3.1267/4.2758 = 0.73125 between the b/a = 0.7 and 0.8 rows.
    let mut args = TRAM_WHEEL.to_vec();
    args.extend([
        "--poisson",
        "0.25",
        "--model",
        "linear",
        "--creepage",
        "0.001,0.002,0.5",
        "--json",
    ]);
    let v = json(&args);
    let t = (3.1267 / 4.2758 - 0.7) / 0.1;
    let lerp = |at_07: f64, at_08: f64| at_07 + t * (at_08 - at_07);
    let (c11, c22, c23, c33) = (
        lerp(4.54, 4.36),
        lerp(4.21, 3.99),
        lerp(1.95, 1.75),
        lerp(0.965, 1.04),
    );
    for (name, expected) in [("c11", c11), ("c22", c22), ("c23", c23), ("c33", c33)] {
        assert!(
            (field(&v, name) / expected - 1.0).abs() < 1e-4,
            "{name}: {} vs {expected}",
            field(&v, name)
        );
    }
    // Hertz semi-axes scale with (1 - nu^2)^(1/3) from the nu = 0.3 reference row.
    let scale = ((1.0 - 0.0625) / (1.0 - 0.09_f64)).cbrt();
    let (a, b) = (4.2758e-3 * scale, 3.1267e-3 * scale);
    assert!((field(&v, "a") / a - 1.0).abs() < 2e-5);
    let g = 2.1e11 / (2.0 * 1.25);
    let c = (a * b).sqrt();
    // physics.md 3.2 with the reference's signs (forces oppose the creepage).
    let fx = -c * c * g * c11 * 0.001;
    let fy = -c * c * g * c22 * 0.002 - c.powi(3) * g * c23 * 0.5;
    let mz = c.powi(3) * g * c23 * 0.002 - c.powi(4) * g * c33 * 0.5;
    for (name, expected) in [("fx", fx), ("fy", fy), ("mz", mz)] {
        assert!(
            (field(&v, name) / expected - 1.0).abs() < 2e-4,
            "{name}: {} vs {expected}",
            field(&v, name)
        );
    }
    let u = fx.hypot(fy) / (0.3 * 30000.0);
    assert!((field(&v, "u") / u - 1.0).abs() < 2e-4);
}

#[test]
fn saturated_full_slip_is_friction_times_load() {
    let mut args = TRAM_WHEEL.to_vec();
    args.extend(["--creepage", "-0.1,0,0", "--friction", "0.25", "--json"]);
    for model in ["saturated", "she", "fastsim"] {
        let mut a = args.clone();
        a.extend(["--model", model]);
        let v = json(&a);
        // Full slip: |F| = f N = 7500 N, opposing the (negative) creepage.
        let tol = if model == "fastsim" { 5e-3 } else { 1e-9 };
        assert!((field(&v, "fx") / 7500.0 - 1.0).abs() < tol, "{model}: {v}");
        assert!(field(&v, "fy").abs() < 1e-6);
    }
}

#[test]
fn human_table_prints() {
    let mut args = TRAM_WHEEL.to_vec();
    args.extend(["--creepage", "0.001,0,0"]);
    let out = tram(&args);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Hertz ellipse") && text.contains("Fx"));
}

#[test]
fn bad_input_exits_with_code_2() {
    let cases: [&[&str]; 6] = [
        &[
            "--load",
            "-5",
            "--wheel-radius",
            "0.32",
            "--rail-radius",
            "0.2",
            "--creepage",
            "0,0,0",
        ],
        &[
            "--load",
            "30000",
            "--wheel-radius",
            "0",
            "--rail-radius",
            "0.2",
            "--creepage",
            "0,0,0",
        ],
        &[
            "--load",
            "30000",
            "--wheel-radius",
            "0.32",
            "--rail-radius",
            "0.2",
            "--creepage",
            "0.1,abc,0",
        ],
        &[
            "--load",
            "30000",
            "--wheel-radius",
            "0.32",
            "--rail-radius",
            "0.2",
            "--creepage",
            "0.1,0",
        ],
        &[
            "--load",
            "30000",
            "--wheel-radius",
            "0.32",
            "--rail-radius",
            "0.2",
            "--creepage",
            "0,0,0",
            "--poisson",
            "0.7",
        ],
        &[
            "--load",
            "abc",
            "--wheel-radius",
            "0.32",
            "--rail-radius",
            "0.2",
            "--creepage",
            "0,0,0",
        ],
    ];
    for args in cases {
        let out = tram(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("error"), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"));
    }
}

fn assert_rel(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs(),
        "{what}: {got} vs {want} (rel {rel})"
    );
}

#[test]
fn linear_and_saturated_forces_match_contact_reference_rows() {
    // creep_force_test_vectors.csv, fastsim.ref_out case 1: a = 8, b = 4 mm, N = 82 kN,
    // G = 82000 N/mm^2, nu = 0.28, f = 0.3, eta = -0.000625, phi = 0.000625 rad/mm.
    // The radii give that ellipse with E = 2.1e11 Pa (G = E / 2(1 + nu) = 8.2e10 Pa).
    let case = [
        "--load",
        "82000",
        "--wheel-radius",
        "0.59074",
        "--rail-radius",
        "0.20781",
        "--poisson",
        "0.28",
    ];
    let run = |model: &str| {
        let mut args = case.to_vec();
        args.extend([
            "--creepage",
            "0,-0.000625,0.625",
            "--model",
            model,
            "--json",
        ]);
        json(&args)
    };
    let linear = run("linear");
    assert_rel(field(&linear, "a"), 8e-3, 1e-3, "a (4 digits printed)");
    assert_rel(field(&linear, "b"), 4e-3, 1e-3, "b");
    // lin_Fy = -16493 N, lin_Mz = -66573 N mm: 5 digits, and a, b printed to 4 (c^2 ~ ab)
    assert_rel(field(&linear, "fy"), -16493.0, 1e-3, "linear Fy");
    assert_rel(field(&linear, "mz"), -66.573, 1e-3, "linear Mz");
    let she = run("she");
    assert_rel(field(&she, "fy"), -13082.0, 1e-3, "SHE Fy");
    assert_rel(field(&she, "mz"), -52.804, 1e-3, "SHE Mz");
}

#[test]
fn longitudinal_traction_matches_the_tractcurv_reference() {
    // tractcurv.ref_out: N = 106.7 kN, a = 6.304, b = 12.61 mm, f = 0.33, G = 82000 N/mm^2,
    // nu = 0.28. Linear at xi = 1e-5: lin_Fx = -243.36 N; full slip at xi = 0.0044: CONTACT
    // (FASTSIM) -35210 N = -f N.
    let case = [
        "--load",
        "106700",
        "--wheel-radius",
        "0.625",
        "--rail-radius",
        "1.7768",
        "--young-modulus",
        "2.0992e11",
        "--poisson",
        "0.28",
        "--friction",
        "0.33",
    ];
    let run = |creepage: &str, model: &str| {
        let mut args = case.to_vec();
        args.extend(["--creepage", creepage, "--model", model, "--json"]);
        json(&args)
    };
    let small = run("1e-5,0,0", "linear");
    assert_rel(field(&small, "a"), 6.304e-3, 1e-3, "a");
    assert_rel(field(&small, "b"), 12.61e-3, 1e-3, "b");
    assert_rel(field(&small, "fx"), -243.36, 1e-3, "linear Fx");
    for model in ["saturated", "she", "fastsim"] {
        assert_rel(
            field(&run("0.0044,0,0", model), "fx"),
            -35210.0,
            1e-3,
            model,
        );
    }
}

#[test]
fn absurd_but_finite_inputs_are_refused_rather_than_printed_as_null() {
    for extra in [
        ["--load", "1e300"],
        ["--friction", "1e-320"],
        ["--creepage", "1e300,0,0"],
        ["--wheel-radius", "1e9"],
    ] {
        let mut args: Vec<&str> = vec![
            "--load",
            "5e4",
            "--wheel-radius",
            "0.32",
            "--rail-radius",
            "0.2",
            "--creepage",
            "0.001,0,0",
        ];
        let k = args.iter().position(|a| *a == extra[0]).map(|k| k + 1);
        match k {
            Some(k) => args[k] = extra[1],
            None => args.extend(extra),
        }
        let out = tram(&args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{extra:?}: {}",
            String::from_utf8_lossy(&out.stdout)
        );
    }
}
