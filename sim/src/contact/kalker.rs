//! Kalker's creepage and spin coefficients C11, C22, C23 (= -C32), C33 for an elliptic Hertz
//! contact (Kalker 1967, reprinted in Kalker 1990, Table E.3), from the embedded copy
//! `data/kalker_coefficients.csv` of `reference/kalker_coefficients.csv`.
//!
//! **Interpolation** (the choice follows CONTACT's `linrol`, Vollebregt and Kalker, which the
//! reference's linear force columns were computed with):
//! - in the axis ratio: linear in `g`, where `g = a/b` for `a <= b` and `g = b/a` for `a > b`
//!   (the table's own key on each branch, uniform steps of 0.1; the two branches meet at g = 1);
//! - in Poisson's ratio: quadratic (3-point Lagrange through nu = 0, 0.25, 0.5) applied to `1/C`
//!   (Kalker's coefficients behave like `1/(1 - nu)` in the limits, so `1/C` is nearly linear in
//!   nu; interpolating C linearly between 0.25 and 0.5 instead would be 0.8 % off at nu = 0.28).
//!
//! At the table's points the result is the tabulated value exactly. Outside the table
//! (a/b < 0.1, a/b > 10, nu < 0 or nu > 0.5) the result is [`ContactError::OutOfTable`].

use super::ContactError;
use std::sync::LazyLock;

/// Kalker's coefficients at one (a/b, nu).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalkerCoefficients {
    pub c11: f64,
    pub c22: f64,
    /// C23 = -C32.
    pub c23: f64,
    pub c33: f64,
}

impl KalkerCoefficients {
    #[cfg(test)]
    fn as_array(&self) -> [f64; 4] {
        [self.c11, self.c22, self.c23, self.c33]
    }
    fn from_array(c: [f64; 4]) -> Self {
        KalkerCoefficients {
            c11: c[0],
            c22: c[1],
            c23: c[2],
            c33: c[3],
        }
    }
}

/// Poisson's ratios of the table's columns.
const NU_COLUMNS: [f64; 3] = [0.0, 0.25, 0.5];
/// Values of g = min(a/b, b/a) of the table's rows on each branch.
const G_ROWS: usize = 10;

/// The table as two branches (a <= b keyed by a/b, a >= b keyed by b/a), each
/// `[g index][nu index] -> [C11, C22, C23, C33]`, g = 0.1, 0.2, ..., 1.0.
struct KalkerTable {
    a_le_b: [[[f64; 4]; 3]; G_ROWS],
    a_ge_b: [[[f64; 4]; 3]; G_ROWS],
}

static KALKER_TABLE: LazyLock<KalkerTable> = LazyLock::new(|| {
    parse_kalker_table(include_str!("data/kalker_coefficients.csv"))
        .expect("embedded kalker_coefficients.csv is checked by a unit test")
});

fn parse_kalker_table(text: &str) -> Result<KalkerTable, String> {
    let mut table = KalkerTable {
        a_le_b: [[[f64::NAN; 4]; 3]; G_ROWS],
        a_ge_b: [[[f64::NAN; 4]; 3]; G_ROWS],
    };
    for (line_no, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.starts_with("ratio_type") || line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let bad = || format!("kalker_coefficients.csv line {}: {line}", line_no + 1);
        if fields.len() != 8 {
            return Err(bad());
        }
        let num = |i: usize| fields[i].parse::<f64>().map_err(|_| bad());
        let (ratio, nu) = (num(1)?, num(3)?);
        let g_index = (ratio * 10.0).round() as usize;
        let nu_index = NU_COLUMNS
            .iter()
            .position(|&x| (x - nu).abs() < 1e-9)
            .ok_or_else(bad)?;
        if !(1..=G_ROWS).contains(&g_index) || ((g_index as f64) / 10.0 - ratio).abs() > 1e-9 {
            return Err(bad());
        }
        let values = [num(4)?, num(5)?, num(6)?, num(7)?];
        match fields[0] {
            "a/b" => table.a_le_b[g_index - 1][nu_index] = values,
            "b/a" => table.a_ge_b[g_index - 1][nu_index] = values,
            "a/b=b/a" => {
                table.a_le_b[g_index - 1][nu_index] = values;
                table.a_ge_b[g_index - 1][nu_index] = values;
            }
            _ => return Err(bad()),
        }
    }
    let complete = |branch: &[[[f64; 4]; 3]; G_ROWS]| {
        branch
            .iter()
            .flatten()
            .flatten()
            .all(|v| v.is_finite() && *v > 0.0)
    };
    if !complete(&table.a_le_b) || !complete(&table.a_ge_b) {
        return Err("kalker_coefficients.csv: table incomplete (need g = 0.1..1 x nu = 0, 0.25, 0.5 on both branches)".into());
    }
    Ok(table)
}

/// Kalker's coefficients at axis ratio `a_over_b` (a in the rolling direction) and Poisson's
/// ratio `nu`, interpolated as described in the module documentation.
pub(crate) fn kalker_coefficients(
    a_over_b: f64,
    nu: f64,
) -> Result<KalkerCoefficients, ContactError> {
    const SLACK: f64 = 1e-9;
    if !(a_over_b.is_finite() && (0.1 - SLACK..=10.0 + SLACK).contains(&a_over_b)) {
        return Err(ContactError::OutOfTable(format!(
            "a/b = {a_over_b} outside Kalker's table [0.1, 10] (Kalker 1990 Table E.3)"
        )));
    }
    if !(nu.is_finite() && (-SLACK..=0.5 + SLACK).contains(&nu)) {
        return Err(ContactError::OutOfTable(format!(
            "Poisson's ratio {nu} outside Kalker's table [0, 0.5] (Kalker 1990 Table E.3)"
        )));
    }
    let table = &*KALKER_TABLE;
    let (branch, g) = if a_over_b <= 1.0 {
        (&table.a_le_b, a_over_b)
    } else {
        (&table.a_ge_b, 1.0 / a_over_b)
    };
    // Linear in g between the rows g_i = (i + 1)/10 (g <= 1 on both branches; the slack of the
    // range check can put it a hair below the first row).
    let position = (g * 10.0 - 1.0).max(0.0);
    let lower = (position.floor() as usize).min(G_ROWS - 2);
    let fraction = position - lower as f64;
    // Quadratic Lagrange weights in nu for the three columns.
    let [n0, n1, n2] = NU_COLUMNS;
    let weights = [
        (nu - n1) * (nu - n2) / ((n0 - n1) * (n0 - n2)),
        (nu - n0) * (nu - n2) / ((n1 - n0) * (n1 - n2)),
        (nu - n0) * (nu - n1) / ((n2 - n0) * (n2 - n1)),
    ];
    let mut result = [0.0; 4];
    for (k, value) in result.iter_mut().enumerate() {
        let mut inverse = 0.0;
        for (column, weight) in weights.iter().enumerate() {
            let c = (1.0 - fraction) * branch[lower][column][k]
                + fraction * branch[lower + 1][column][k];
            inverse += weight / c;
        }
        *value = 1.0 / inverse;
    }
    Ok(KalkerCoefficients::from_array(result))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(x: f64, y: f64, rel: f64) -> bool {
        (x - y).abs() <= rel * y.abs()
    }

    #[test]
    fn table_points_are_exact() {
        // Rows read straight from reference/kalker_coefficients.csv.
        let rows = [
            (0.1, 0.0, [2.51, 2.51, 0.334, 6.42]),
            (0.5, 0.25, [3.62, 3.01, 0.929, 1.93]),
            (1.0, 0.5, [5.2, 3.98, 1.63, 1.16]),
            (1.0 / 0.7, 0.25, [4.54, 4.21, 1.95, 0.965]),
            (10.0, 0.5, [12.9, 16.0, 18.0, 0.228]),
            (2.0, 0.0, [4.37, 4.37, 2.35, 0.958]),
            (0.8, 0.25, [3.91, 3.41, 1.25, 1.37]), // the row with the known typo elsewhere
        ];
        for (a_over_b, nu, expected) in rows {
            let c = kalker_coefficients(a_over_b, nu).unwrap().as_array();
            for k in 0..4 {
                assert!(
                    close(c[k], expected[k], 1e-12),
                    "a/b {a_over_b} nu {nu}: {c:?}"
                );
            }
        }
    }

    #[test]
    fn between_table_points() {
        // Halfway in g at a table column: the mean of the two rows (a/b = 0.65, nu = 0.25).
        let c = kalker_coefficients(0.65, 0.25).unwrap();
        assert!(close(c.c11, 0.5 * (3.72 + 3.81), 1e-12));
        assert!(close(c.c33, 0.5 * (1.68 + 1.5), 1e-12));
        // b/a = 0.75 (a/b = 4/3): mean of the b/a = 0.7 and 0.8 rows, nu = 0.
        let c = kalker_coefficients(4.0 / 3.0, 0.0).unwrap();
        assert!(close(c.c23, 0.5 * (1.76 + 1.58), 1e-12));
        // nu = 0.28 at a/b = 0.5 by hand: 1/C quadratic through (0, 2.88), (0.25, 3.62),
        // (0.5, 4.83) -> Lagrange weights (-0.0528, 0.9856, 0.0672) -> C11 = 3.73347; this is
        // the C11 implied by reference/creep_force_test_vectors.csv tractcurv rows
        // (lin_Fx = -243.36 N at xi = 1e-5, G = 82000 N/mm^2, a = 6.304, b = 12.61 mm -> 3.7334).
        let c = kalker_coefficients(0.5, 0.28).unwrap();
        let by_hand = 1.0 / (-0.0528 / 2.88 + 0.9856 / 3.62 + 0.0672 / 4.83);
        assert!(close(c.c11, by_hand, 1e-12), "{} vs {by_hand}", c.c11);
        assert!(close(c.c11, 3.7334, 2e-4));
        // Both at once, a/b = 0.55 and nu = 0.3, by hand: the g = 0.5 and 0.6 rows averaged per
        // column, C11 (2.93, 3.67, 4.87) and C33 (1.65, 1.805, 2.04); Lagrange weights at
        // nu = 0.3 (-0.08, 0.96, 0.12) on 1/C: C11 = 3.8622373, C33 = 1.8443561.
        let c = kalker_coefficients(0.55, 0.3).unwrap();
        assert!(close(c.c11, 3.862237327046874, 1e-12), "{}", c.c11);
        assert!(close(c.c33, 1.8443561269076858, 1e-12), "{}", c.c33);
    }

    #[test]
    fn continuous_at_unit_ratio() {
        let below = kalker_coefficients(1.0 - 1e-9, 0.3).unwrap().as_array();
        let above = kalker_coefficients(1.0 + 1e-9, 0.3).unwrap().as_array();
        for k in 0..4 {
            assert!(close(below[k], above[k], 1e-8));
        }
    }

    #[test]
    fn outside_table_is_an_error() {
        assert!(matches!(
            kalker_coefficients(0.05, 0.3),
            Err(ContactError::OutOfTable(_))
        ));
        assert!(matches!(
            kalker_coefficients(11.0, 0.3),
            Err(ContactError::OutOfTable(_))
        ));
        assert!(matches!(
            kalker_coefficients(1.0, 0.6),
            Err(ContactError::OutOfTable(_))
        ));
        assert!(matches!(
            kalker_coefficients(1.0, -0.1),
            Err(ContactError::OutOfTable(_))
        ));
        assert!(kalker_coefficients(f64::NAN, 0.3).is_err());
    }

    #[test]
    fn embedded_table_parses() {
        assert!(parse_kalker_table(include_str!("data/kalker_coefficients.csv")).is_ok());
    }

    /// A table with a row off the 0.1 grid, a value not positive, or a branch missing a row is
    /// refused.
    #[test]
    fn bad_tables_are_refused() {
        let good = include_str!("data/kalker_coefficients.csv");
        let first_row = "a/b,0.1,0.1,0.0,2.51,2.51,0.334,6.42";
        assert!(good.contains(first_row));
        let missing_b_over_a = good
            .lines()
            .filter(|line| !line.starts_with("b/a,0.5,"))
            .collect::<Vec<_>>()
            .join("\n");
        for (what, table) in [
            (
                "off the grid",
                format!("{good}\na/b,0.15,0.15,0.0,1,1,1,1\n"),
            ),
            (
                "negative",
                good.replace(first_row, "a/b,0.1,0.1,0.0,-1,2.51,0.334,6.42"),
            ),
            (
                "zero",
                good.replace(first_row, "a/b,0.1,0.1,0.0,0,2.51,0.334,6.42"),
            ),
            ("a row missing on one branch", missing_b_over_a),
        ] {
            assert!(parse_kalker_table(&table).is_err(), "{what}");
        }
    }
}
