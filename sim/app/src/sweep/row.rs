//! The rows of `summary.csv`: `id`, `model`, one column per grid axis, `status`, then the key
//! figures of the run's summary (the same values as its `summary.json`). Numbers are written
//! in Rust's shortest round-trip form, so a row reads back to exactly the summary's values.

use super::cases::Case;
use serde_json::Value;

/// The wheels of every bogie (`sim::vehicle::layout`).
pub const WHEELS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// The figure columns and where each is found in summary.json.
pub fn figure_columns() -> Vec<(String, Vec<String>)> {
    let path = |p: &[&str]| p.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut columns = Vec::new();
    for w in WHEELS {
        for quantity in ["fx_tread", "fy_tread", "n_tread", "n_flange"] {
            for figure in ["peak", "steady"] {
                columns.push((
                    format!("{w}_{quantity}_{figure}"),
                    path(&["wheels", w, quantity, figure]),
                ));
            }
        }
        columns.push((
            format!("{w}_y_over_q_max"),
            path(&["wheels", w, "y_over_q", "max"]),
        ));
        columns.push((
            format!("{w}_y_over_q_max_2m"),
            path(&["wheels", w, "y_over_q", "max_2m"]),
        ));
        columns.push((
            format!("{w}_t_gamma_steady"),
            path(&["wheels", w, "t_gamma", "steady"]),
        ));
        columns.push((
            format!("{w}_attack_angle_steady"),
            path(&["wheels", w, "attack_angle", "steady"]),
        ));
    }
    for rail in ["left", "right"] {
        for figure in ["peak", "steady"] {
            columns.push((
                format!("rail_{rail}_lateral_{figure}"),
                path(&["rails", rail, "lateral", figure]),
            ));
        }
    }
    for axle in ["front", "rear"] {
        columns.push((
            format!("axle_{axle}_track_shifting_peak_2m"),
            path(&["axles", axle, "track_shifting", "peak_2m"]),
        ));
    }
    for key in [
        "sim_s",
        "steps",
        "rejected_steps",
        "rhs_evals",
        "wall_s",
        "realtime_factor",
    ] {
        columns.push((key.to_string(), path(&[key])));
    }
    columns
}

/// The columns that depend on the machine's load, not on the case.
pub const TIMING_COLUMNS: [&str; 2] = ["wall_s", "realtime_factor"];

/// The header line (without its newline).
pub fn header(columns: &[String]) -> String {
    let mut cells = vec!["id".to_string(), "model".to_string()];
    cells.extend(columns.iter().cloned());
    cells.push("status".to_string());
    cells.extend(figure_columns().into_iter().map(|c| c.0));
    cells.join(",")
}

/// How one case ended, for its row.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseOutcome {
    /// `ok`, or what happened, in one line.
    pub status: String,
    /// The run failed (its figures are empty); a wheel lift is a result, not a failure.
    pub failed: bool,
    /// The run's summary.json (`None` if it failed).
    pub summary: Option<Value>,
}

/// The row of a case (without its newline).
pub fn row(case: &Case, outcome: &CaseOutcome) -> String {
    let mut cells = vec![case.id.to_string(), case.model.to_string()];
    cells.extend(case.values.iter().map(|v| quote(v)));
    cells.push(quote(&one_line(&outcome.status)));
    for (_, path) in figure_columns() {
        let value = outcome
            .summary
            .as_ref()
            .and_then(|s| path.iter().try_fold(s, |v, key| v.get(key)));
        cells.push(value.map_or(String::new(), number));
    }
    cells.join(",")
}

/// A JSON number as text: integers as integers, floats in shortest round-trip form; anything
/// else (null) empty.
fn number(v: &Value) -> String {
    if let Some(i) = v.as_u64() {
        i.to_string()
    } else if let Some(i) = v.as_i64() {
        i.to_string()
    } else if let Some(x) = v.as_f64() {
        format!("{x:?}")
    } else {
        String::new()
    }
}

/// Line breaks become spaces: a row is one line.
pub fn one_line(text: &str) -> String {
    text.replace(['\r', '\n'], " ")
}

/// A CSV cell: quoted (with doubled quotes) if it holds a comma or a quote.
pub fn quote(cell: &str) -> String {
    if cell.contains([',', '"']) {
        format!("\"{}\"", cell.replace('"', "\"\""))
    } else {
        cell.to_string()
    }
}

/// Splits one CSV line into its cells (the inverse of [`quote`] and `join(",")`).
pub fn split(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') if cell.is_empty() => quoted = true,
            (false, ',') => cells.push(std::mem::take(&mut cell)),
            (_, c) => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

/// The case id of a row (its first cell).
pub fn row_id(line: &str) -> Option<usize> {
    line.split(',').next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn cells_with_commas_and_quotes_survive_a_round_trip() {
        let cells = ["7", "failed at t = 0.1 s: a, b", "say \"no\"", ""];
        let line = cells.map(quote).join(",");
        assert_eq!(split(&line), cells);
        assert_eq!(row_id(&line), Some(7));
        assert_eq!(one_line("a\nb\r\nc"), "a b  c");
    }

    #[test]
    fn numbers_read_back_exactly_and_null_is_empty() {
        let x = 0.1 + 0.2;
        assert_eq!(number(&json!(x)).parse::<f64>().unwrap(), x);
        assert_eq!(number(&json!(1234)), "1234");
        assert_eq!(number(&json!(-3.5e-20)), "-3.5e-20");
        assert_eq!(number(&Value::Null), "");
    }

    #[test]
    fn figure_columns_are_unique_and_timing_is_among_them() {
        let columns = figure_columns();
        let mut names: Vec<&str> = columns.iter().map(|c| c.0.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), columns.len());
        for t in TIMING_COLUMNS {
            assert!(names.contains(&t));
        }
    }
}
