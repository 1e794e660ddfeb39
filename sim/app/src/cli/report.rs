//! The terminal report of `tram run`: one comparison table of the bogies, read from their
//! summaries (summary.json's values, so the table and the files cannot disagree).

use serde_json::Value;
use std::fmt::Write;

/// `12.3` in kN, `-` for a missing value.
fn kn(v: &Value) -> String {
    v.as_f64()
        .map_or("-".into(), |v| format!("{:.1}", v * 1e-3))
}

fn fixed(v: &Value, decimals: usize, scale: f64) -> String {
    v.as_f64()
        .map_or("-".into(), |v| format!("{:.decimals$}", v * scale))
}

/// An integer of the summary (JSON numbers ignore format widths).
fn count(v: &Value) -> String {
    v.as_u64().map_or("-".into(), |n| n.to_string())
}

/// `steady (peak)` of a quantity of a summary, in kN.
fn force(q: &Value) -> String {
    format!("{:>6} ({:>6})", kn(&q["steady"]), kn(&q["peak"]))
}

/// The scenario in a line, from the first summary.
fn heading(s: &Value) -> String {
    let sc = &s["scenario"];
    let curve = match sc["radius"].as_f64() {
        Some(r) => format!("the {r} m {} curve", sc["curve"].as_str().unwrap_or("?")),
        None => "straight track".into(),
    };
    let number = |v: &Value| v.as_f64().map_or("?".into(), |v| format!("{v}"));
    format!(
        "Entering {curve} at {} m/s ({} s); steady = mean of the last {} s, (peak) = largest magnitude",
        number(&sc["speed"]),
        number(&sc["duration"]),
        number(&sc["steady_window"])
    )
}

fn rail_side(s: &Value, wheel: &str) -> &'static str {
    let outer_left = s["outer_rail"].as_str() == Some("left");
    if s["scenario"]["radius"].as_f64().is_none() {
        ""
    } else if wheel.ends_with('l') == outer_left {
        "outer"
    } else {
        "inner"
    }
}

/// The contacts a wheel had: `flange` if it touches in steady curving, `flange (at times)` if
/// only earlier (the steady value is zero but the peak is not), likewise the groove.
fn contacts(w: &Value) -> String {
    let mut parts = Vec::new();
    for (face, key) in [("flange", "n_flange"), ("groove", "n_groove")] {
        let steady = w[key]["steady"].as_f64().unwrap_or(0.0);
        let peak = w[key]["peak"].as_f64().unwrap_or(0.0);
        if steady > 0.0 {
            parts.push(face.to_string());
        } else if peak > 0.0 {
            parts.push(format!("{face} (at times)"));
        }
    }
    if parts.is_empty() {
        "-".into()
    } else {
        parts.join(", ")
    }
}

/// The table: per wheel and bogie the forces, Y/Q, T-gamma, angle of attack and contacts;
/// per bogie the forces on the track, the safety limits and the run's work and time.
pub fn comparison_table(summaries: &[Value]) -> String {
    let mut out = String::new();
    let Some(first) = summaries.first() else {
        return out;
    };
    let _ = writeln!(out, "{}", heading(first));
    let _ = writeln!(
        out,
        "{:<9} {:<5} {:>15} {:>15} {:>15} {:>13} {:>7} {:>6} {:>7}  touches",
        "wheel", "bogie", "fx kN", "fy kN", "flange kN", "Y/Q (max)", "T-gamma", "flange", "attack"
    );
    let _ = writeln!(
        out,
        "{:<9} {:<5} {:>15} {:>15} {:>15} {:>13} {:>7} {:>6} {:>7}",
        "", "", "", "", "", "", "N", "share", "mrad"
    );
    for wheel in ["fl", "fr", "rl", "rr"] {
        for (k, s) in summaries.iter().enumerate() {
            let w = &s["wheels"][wheel];
            if w.is_null() {
                continue;
            }
            let label = if k == 0 {
                format!("{wheel} {}", rail_side(s, wheel))
            } else {
                String::new()
            };
            let share = w["t_gamma"]["flange_share"]
                .as_f64()
                .map_or("-".into(), |v| format!("{:.0} %", 100.0 * v));
            let _ = writeln!(
                out,
                "{:<9} {:<5} {} {} {} {:>5} ({:>5}) {:>7} {:>6} {:>7}  {}",
                label,
                s["model"].as_str().unwrap_or("?"),
                force(&w["fx_tread"]),
                force(&w["fy_tread"]),
                force(&w["n_flange"]),
                fixed(&w["y_over_q"]["steady"], 2, 1.0),
                fixed(&w["y_over_q"]["max"], 2, 1.0),
                fixed(&w["t_gamma"]["steady"], 0, 1.0),
                share,
                fixed(&w["attack_angle"]["steady"], 1, 1e3),
                contacts(w)
            );
        }
    }
    let _ = writeln!(out);
    track_table(&mut out, summaries);
    let _ = writeln!(out);
    run_table(&mut out, summaries);
    out
}

/// Rails, axles and the limits.
fn track_table(out: &mut String, summaries: &[Value]) {
    let _ = writeln!(
        out,
        "{:<5} {:>15} {:>15} {:>15} {:>15} {:>10}  Y/Q over 2 m against Nadal",
        "bogie", "left rail kN", "right rail kN", "front axle kN", "rear axle kN", "Prud'homme"
    );
    let _ = writeln!(
        out,
        "{:<5} {:>15} {:>15} {:>15} {:>15} {:>10}",
        "", "lateral, out", "lateral, out", "track-shifting", "track-shifting", "limit kN"
    );
    for s in summaries {
        let axle = |a: &str| force(&s["axles"][a]["track_shifting"]);
        let limit = ["front", "rear"]
            .iter()
            .filter_map(|a| s["axles"][a]["prudhomme_limit"].as_f64())
            .reduce(f64::min);
        let over: Vec<String> = ["front", "rear"]
            .iter()
            .filter(|a| s["axles"][**a]["exceeds_prudhomme"].as_bool() == Some(true))
            .map(|a| format!("{a} axle over Prud'homme"))
            .collect();
        let _ = writeln!(
            out,
            "{:<5} {} {} {} {} {:>10}  {}{}",
            s["model"].as_str().unwrap_or("?"),
            force(&s["rails"]["left"]["lateral"]),
            force(&s["rails"]["right"]["lateral"]),
            axle("front"),
            axle("rear"),
            limit.map_or("-".into(), |l| format!("{:.1}", l * 1e-3)),
            nadal_words(s),
            if over.is_empty() {
                String::new()
            } else {
                format!("; {}", over.join(", "))
            }
        );
    }
}

/// `limit 1.79: not exceeded`, the wheels and windows that exceed it, or `not evaluated`.
fn nadal_words(s: &Value) -> String {
    let limit = fixed(&s["nadal"]["limit"], 2, 1.0);
    let mut exceeded = Vec::new();
    for wheel in ["fl", "fr", "rl", "rr"] {
        let windows = s["wheels"][wheel]["y_over_q"]["exceedances"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        for w in windows {
            exceeded.push(format!(
                "{wheel} {}-{} s",
                fixed(&w["from"], 2, 1.0),
                fixed(&w["to"], 2, 1.0)
            ));
        }
    }
    if exceeded.is_empty() {
        let max = ["fl", "fr", "rl", "rr"]
            .iter()
            .filter_map(|w| s["wheels"][w]["y_over_q"]["max_2m"].as_f64())
            .reduce(f64::max);
        match max {
            Some(m) => format!("limit {limit}: not exceeded (largest 2 m mean {m:.2})"),
            None => format!("limit {limit}: not evaluated (the run covered no 2 m of track)"),
        }
    } else {
        format!("limit {limit}: EXCEEDED {}", exceeded.join(", "))
    }
}

/// Status, work and time of each run.
fn run_table(out: &mut String, summaries: &[Value]) {
    let _ = writeln!(
        out,
        "{:<5} {:<10} {:>4} {:>7} {:>7} {:>10} {:<10} {:>7} {:>8} {:>9} {:>9} {:>6}",
        "bogie",
        "status",
        "DOF",
        "sim s",
        "wall s",
        "real time",
        "integrator",
        "steps",
        "rejected",
        "rhs evals",
        "Jacobians",
        "LU"
    );
    for s in summaries {
        let _ = writeln!(
            out,
            "{:<5} {:<10} {:>4} {:>7} {:>7} {:>9}x {:<10} {:>7} {:>8} {:>9} {:>9} {:>6}",
            s["model"].as_str().unwrap_or("?"),
            s["status"].as_str().unwrap_or("?"),
            count(&s["dof"]),
            fixed(&s["sim_s"], 2, 1.0),
            fixed(&s["wall_s"], 2, 1.0),
            fixed(&s["realtime_factor"], 2, 1.0),
            s["integrator"].as_str().unwrap_or("?"),
            count(&s["steps"]),
            count(&s["rejected_steps"]),
            count(&s["rhs_evals"]),
            count(&s["jacobian_evals"]),
            count(&s["lu_factorisations"])
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn table_reads_the_summaries() {
        let s = json!({
            "model": "bw", "status": "completed", "dof": 15, "sim_s": 8.0, "wall_s": 5.0,
            "realtime_factor": 1.6, "steps": 10, "rejected_steps": 1, "rhs_evals": 70,
            "integrator": "bdf", "jacobian_evals": 3, "lu_factorisations": 12,
            "outer_rail": "right",
            "scenario": {"radius": 50.0, "curve": "left", "speed": 7.0, "duration": 8.0, "steady_window": 2.0},
            "nadal": {"limit": 1.7892},
            "rails": {"left": {"lateral": {"steady": 1000.0, "peak": 2000.0}}},
            "axles": {"front": {"prudhomme_limit": 33000.0, "exceeds_prudhomme": false}},
            "wheels": {"fr": {
                "fx_tread": {"steady": -5300.0, "peak": -6100.0},
                "n_flange": {"steady": 48600.0, "peak": 50000.0},
                "y_over_q": {"steady": 0.91, "max": 1.02, "max_2m": 0.98, "exceedances": [{"from": 2.1, "to": 2.5}]},
                "t_gamma": {"steady": 612.4, "flange_share": 0.45},
                "attack_angle": {"steady": -0.0285},
                "flange_contact": true, "groove_contact": true, "n_groove": {"steady": 0.0, "peak": 900.0}
            }}
        });
        let table = comparison_table(&[s]);
        assert!(
            table.contains(
                "Entering the 50 m left curve at 7 m/s (8 s); steady = mean of the last 2 s"
            ),
            "{table}"
        );
        let row = table.lines().find(|l| l.starts_with("fr outer")).unwrap();
        for needle in [
            "  -5.3 (  -6.1)",
            "  48.6 (  50.0)",
            " 0.91 ( 1.02)",
            "    612",
            "45 %",
            "  -28.5  flange",
        ] {
            assert!(row.contains(needle), "`{needle}` not in\n{row}");
        }
        assert!(
            table.contains("limit 1.79: EXCEEDED fr 2.10-2.50 s"),
            "{table}"
        );
        assert!(
            table.contains("   1.0 (   2.0)") && table.contains("33.0"),
            "{table}"
        );
        assert!(
            table.contains("bw    completed    15    8.00    5.00      1.60x bdf             10        1        70         3     12"),
            "{table}"
        );
    }
}
