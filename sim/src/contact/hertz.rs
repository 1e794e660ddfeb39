//! Hertz (1895) elliptic contact: the semi-axes of the contact patch from the normal load, the
//! relative curvatures of the two bodies and their elastic constants (physics.md 3.2).
//!
//! Notation (as in `reference/hertz_coefficients.csv`):
//! `A = (1/R1x + 1/R2x)/2` is the relative curvature in the rolling direction x,
//! `B = (1/R1y + 1/R2y)/2` the lateral one; `Q = [3 N / (4 E* (A + B))]^(1/3)` with
//! `1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2`; the auxiliary angle theta has
//! `cos(theta) = |B - A| / (A + B)`; the semi-axes are `major = m Q`, `minor = n Q`, and the major
//! axis lies along the direction of the smaller of A and B.
//!
//! Two solutions are offered: [`HertzMethod::Exact`] solves the Hertz relations with complete
//! elliptic integrals, [`HertzMethod::Tabulated`] interpolates the tabulated coefficients m(theta),
//! n(theta) of the embedded `data/hertz_coefficients.csv` (the `m_exact`, `n_exact` columns).

use super::{ContactError, Material};
use std::f64::consts::PI;
use std::sync::LazyLock;

/// The contact ellipse. `a` is the semi-axis in the rolling direction, `b` the lateral one (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEllipse {
    pub a: f64,
    pub b: f64,
}

impl ContactEllipse {
    /// `c = sqrt(a b)`, the length scale of Kalker's linear theory (physics.md 3.2).
    pub(crate) fn c(&self) -> f64 {
        (self.a * self.b).sqrt()
    }
    pub fn a_over_b(&self) -> f64 {
        self.a / self.b
    }
    #[cfg(test)]
    /// Peak Hertz pressure `3 N / (2 pi a b)` (Pa).
    pub(crate) fn peak_pressure(&self, normal_load: f64) -> f64 {
        3.0 * normal_load / (2.0 * PI * self.a * self.b)
    }
}

/// Relative principal curvatures of the two surfaces at the contact (1/m), axes aligned with the
/// rolling direction x and the lateral direction y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RelativeCurvature {
    /// `A = (1/R1x + 1/R2x)/2`.
    pub(crate) along_rolling: f64,
    /// `B = (1/R1y + 1/R2y)/2`.
    pub(crate) lateral: f64,
}

impl RelativeCurvature {
    /// From the four principal curvatures (1/radius, 0 for a straight generator), wheel then rail.
    pub(crate) fn from_curvatures(
        wheel_rolling: f64,
        wheel_lateral: f64,
        rail_longitudinal: f64,
        rail_lateral: f64,
    ) -> Self {
        RelativeCurvature {
            along_rolling: 0.5 * (wheel_rolling + rail_longitudinal),
            lateral: 0.5 * (wheel_lateral + rail_lateral),
        }
    }

    /// Cylindrical tread of rolling radius `wheel_radius` on a rail head of transverse radius
    /// `rail_head_radius` (physics.md 3.2: curvatures 1/r0, 0, 0, 1/R_r).
    pub(crate) fn cylindrical_tread(wheel_radius: f64, rail_head_radius: f64) -> Self {
        Self::from_curvatures(1.0 / wheel_radius, 0.0, 0.0, 1.0 / rail_head_radius)
    }
}

/// How the ellipse is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HertzMethod {
    /// Complete elliptic integrals, solved to machine precision.
    #[default]
    Exact,
    /// Interpolation of the tabulated m(theta), n(theta) (4-point Lagrange, see [`hertz_mn_tabulated`]).
    Tabulated,
}

/// Solve the Hertz ellipse for two bodies of the same material.
pub(crate) fn contact_ellipse(
    normal_load: f64,
    curvature: RelativeCurvature,
    material: &Material,
    method: HertzMethod,
) -> Result<ContactEllipse, ContactError> {
    contact_ellipse_two_materials(normal_load, curvature, material, material, method)
}

/// Solve the Hertz ellipse for two bodies of different materials.
pub(crate) fn contact_ellipse_two_materials(
    normal_load: f64,
    curvature: RelativeCurvature,
    body1: &Material,
    body2: &Material,
    method: HertzMethod,
) -> Result<ContactEllipse, ContactError> {
    let RelativeCurvature {
        along_rolling: a_curv,
        lateral: b_curv,
    } = curvature;
    if !(normal_load.is_finite() && normal_load > 0.0) {
        return Err(ContactError::InvalidInput(format!(
            "normal load must be positive and finite, got {normal_load} N"
        )));
    }
    if !(a_curv.is_finite() && b_curv.is_finite() && a_curv > 0.0 && b_curv > 0.0) {
        return Err(ContactError::InvalidInput(format!(
            "relative curvatures must be positive and finite (convex contact), got A = {a_curv}, \
             B = {b_curv} 1/m"
        )));
    }
    let e_star = 1.0 / (body1.compliance() + body2.compliance());
    let sum = a_curv + b_curv;
    let q = (3.0 * normal_load / (4.0 * e_star * sum)).cbrt();
    let cos_theta = (b_curv - a_curv).abs() / sum;
    let (m, n) = match method {
        HertzMethod::Exact => hertz_mn_exact(cos_theta),
        HertzMethod::Tabulated => {
            hertz_mn_tabulated(cos_theta.clamp(0.0, 1.0).acos().to_degrees())?
        }
    };
    let (major, minor) = (m * q, n * q);
    // The major axis lies along the direction of the smaller relative curvature.
    Ok(if a_curv <= b_curv {
        ContactEllipse { a: major, b: minor }
    } else {
        ContactEllipse { a: minor, b: major }
    })
}

/// Complete elliptic integrals K(m) and E(m) of parameter `m = k^2` (0 <= m < 1), by the
/// arithmetic-geometric mean (Abramowitz and Stegun 17.6): quadratic convergence, a handful of
/// iterations to machine precision.
pub(crate) fn complete_elliptic_integrals(parameter: f64) -> (f64, f64) {
    let mut a = 1.0_f64;
    let mut g = (1.0 - parameter).sqrt();
    let mut c_sum = 0.5 * parameter; // sum of 2^(n-1) c_n^2, starting with c_0^2 = m (n = 0)
    let mut power = 0.5;
    for _ in 0..40 {
        let c = 0.5 * (a - g);
        power *= 2.0;
        c_sum += power * c * c;
        let next_a = 0.5 * (a + g);
        g = (a * g).sqrt();
        a = next_a;
        if c.abs() < 1e-17 * a {
            break;
        }
    }
    let k = PI / (2.0 * a);
    (k, k * (1.0 - c_sum))
}

/// The Hertz coefficients (m, n) from `cos(theta) = |B - A|/(A + B)` by the exact relations
/// (complete elliptic integrals of modulus `e^2 = 1 - (minor/major)^2`):
/// `cos(theta) = [(1/r^2 + 1) E - 2K] / [(1/r^2 - 1) E]`, `m = [2E/(pi r^2)]^(1/3)`,
/// `n = [2E r / pi]^(1/3)`, with `r = minor/major` found by bisection.
pub(crate) fn hertz_mn_exact(cos_theta: f64) -> (f64, f64) {
    let ratio = minor_over_major(cos_theta.clamp(0.0, 1.0));
    let (_, e) = complete_elliptic_integrals(1.0 - ratio * ratio);
    (
        (2.0 * e / (PI * ratio * ratio)).cbrt(),
        (2.0 * e * ratio / PI).cbrt(),
    )
}

/// Axis ratio minor/major for a given cos(theta), by bisection on log(ratio) (cos(theta) falls
/// monotonically from 1 at ratio -> 0 to 0 at ratio = 1).
fn minor_over_major(cos_theta: f64) -> f64 {
    if cos_theta < 1e-12 {
        return 1.0;
    }
    let cos_of = |r: f64| {
        let (k, e) = complete_elliptic_integrals(1.0 - r * r);
        let inv = 1.0 / (r * r);
        ((inv + 1.0) * e - 2.0 * k) / ((inv - 1.0) * e)
    };
    // Bracket from ratio 1e-9 to 1 (log 0, the circle, where cos(theta) = 0); 60 halvings of its
    // width of 20.7 leave 2e-17, below the resolution of a double near log 1.
    let (mut lo, mut hi) = (1e-9_f64.ln(), 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if cos_of(mid.exp()) > cos_theta {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// Rows (theta in degrees, m, n) of the embedded table, exact columns.
struct HertzTable {
    theta_deg: Vec<f64>,
    m: Vec<f64>,
    n: Vec<f64>,
}

static HERTZ_TABLE: LazyLock<HertzTable> = LazyLock::new(|| {
    parse_hertz_table(include_str!("data/hertz_coefficients.csv"))
        .expect("embedded hertz_coefficients.csv is checked by a unit test")
});

fn parse_hertz_table(text: &str) -> Result<HertzTable, String> {
    let mut table = HertzTable {
        theta_deg: Vec::new(),
        m: Vec::new(),
        n: Vec::new(),
    };
    for (line_no, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.starts_with("theta_deg") || line.trim().is_empty() {
            continue;
        }
        let field = |i: usize| -> Result<f64, String> {
            line.split(',')
                .nth(i)
                .and_then(|s| s.trim().parse::<f64>().ok())
                .ok_or_else(|| {
                    format!("hertz_coefficients.csv line {}: bad field {i}", line_no + 1)
                })
        };
        table.theta_deg.push(field(0)?);
        table.m.push(field(1)?);
        table.n.push(field(2)?);
    }
    if table.theta_deg.len() < 4 || table.theta_deg.windows(2).any(|w| w[1] <= w[0]) {
        return Err("hertz_coefficients.csv: need >= 4 rows with increasing theta".into());
    }
    Ok(table)
}

/// Tabulated Hertz coefficients (m, n) at `theta_deg`, interpolated with a 4-point Lagrange
/// polynomial on the (non-uniform) theta grid, the stencil shifted inwards at the ends.
/// Chosen over linear interpolation because m(theta) is strongly curved at small theta (m ~
/// theta^-2/3); on the reference examples it agrees with the exact solution to < 0.05 %.
/// Outside the table (theta < 0.5 deg, i.e. a/b beyond about 1/600) it is an error.
pub(crate) fn hertz_mn_tabulated(theta_deg: f64) -> Result<(f64, f64), ContactError> {
    let t = &*HERTZ_TABLE;
    let (first, last) = (t.theta_deg[0], t.theta_deg[t.theta_deg.len() - 1]);
    if !(theta_deg >= first && theta_deg <= last + 1e-9) {
        return Err(ContactError::OutOfTable(format!(
            "Hertz auxiliary angle {theta_deg:.4} deg outside the table [{first}, {last}] deg"
        )));
    }
    let count = t.theta_deg.len();
    // The four nodes around theta: two below and two above where the table allows.
    let upper = t.theta_deg.partition_point(|&x| x < theta_deg);
    let start = upper.saturating_sub(2).min(count - 4);
    let mut m = 0.0;
    let mut n = 0.0;
    for i in start..start + 4 {
        let mut weight = 1.0;
        for j in start..start + 4 {
            if j != i {
                weight *= (theta_deg - t.theta_deg[j]) / (t.theta_deg[i] - t.theta_deg[j]);
            }
        }
        m += weight * t.m[i];
        n += weight * t.n[i];
    }
    Ok((m, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact_material() -> Material {
        // CONTACT's examples: G = 82000 N/mm^2, nu = 0.28 -> E = 2 G (1 + nu) = 209920 N/mm^2.
        Material::new(209920.0e6, 0.28).unwrap()
    }

    /// Rows of reference/hertz_worked_examples.csv: (A 1/mm, B 1/mm, N, E N/mm^2, nu, a mm, b mm),
    /// `a`, `b` as printed by CONTACT (published rows) or by the independent solver (COMPUTED rows).
    /// (A, B, N, E, nu, a, b, tolerance).
    type WorkedExample = (f64, f64, f64, f64, f64, f64, f64, f64);
    const WORKED_EXAMPLES: [WorkedExample; 7] = [
        // (A, B, N, E, nu, a, b, tolerance on a and b, relative)
        // CONTACT prints a, b to 3-4 digits; its inputs are printed to 4 digits: 0.1 %.
        (0.0008464, 0.002406, 82000.0, 209920.0, 0.28, 8.0, 4.0, 1e-3),
        (
            0.0008, 0.0002814, 106700.0, 209920.0, 0.28, 6.304, 12.61, 1e-3,
        ),
        (0.001214, 0.000573, 42080.0, 209920.0, 0.28, 4.25, 7.0, 1e-3),
        // COMPUTED rows (SI units given in mm here): 5 significant digits printed.
        (
            1.08696e-3, 1.66667e-3, 100000.0, 210000.0, 0.3, 7.1617, 5.3872, 1e-4,
        ),
        (
            1.5625e-3, 2.5e-3, 30000.0, 210000.0, 0.3, 4.2758, 3.1267, 1e-4,
        ),
        (
            1.5625e-3, 2.5e-3, 50000.0, 210000.0, 0.3, 5.0696, 3.7071, 1e-4,
        ),
        (
            2.53165e-3, 2.5e-3, 30000.0, 210000.0, 0.3, 3.3699, 3.3983, 1e-4,
        ),
    ];

    #[test]
    fn elliptic_integrals_known_values() {
        // K(0) = E(0) = pi/2; K(0.5) = 1.854074677301372, E(0.5) = 1.350643881047675 (A&S).
        let (k0, e0) = complete_elliptic_integrals(0.0);
        assert!((k0 - PI / 2.0).abs() < 1e-15 && (e0 - PI / 2.0).abs() < 1e-15);
        let (k, e) = complete_elliptic_integrals(0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-13);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-13);
    }

    #[test]
    fn worked_examples_exact_and_tabulated() {
        for &(a_curv, b_curv, load, e_mm, nu, a_ref, b_ref, tol) in &WORKED_EXAMPLES {
            let material = Material::new(e_mm * 1e6, nu).unwrap();
            // mm -> m: curvature x 1000, lengths / 1000.
            let curvature = RelativeCurvature {
                along_rolling: a_curv * 1e3,
                lateral: b_curv * 1e3,
            };
            for method in [HertzMethod::Exact, HertzMethod::Tabulated] {
                let ellipse = contact_ellipse(load, curvature, &material, method).unwrap();
                let (a, b) = (ellipse.a * 1e3, ellipse.b * 1e3);
                // Tabulated interpolation adds up to 5e-4 relative error on top.
                let tol = if method == HertzMethod::Tabulated {
                    tol + 5e-4
                } else {
                    tol
                };
                assert!(
                    (a / a_ref - 1.0).abs() < tol,
                    "{method:?} a = {a} vs {a_ref} mm"
                );
                assert!(
                    (b / b_ref - 1.0).abs() < tol,
                    "{method:?} b = {b} vs {b_ref} mm"
                );
            }
        }
    }

    #[test]
    fn exact_and_tabulated_agree() {
        let material = contact_material();
        for &(a_curv, b_curv, load, ..) in &WORKED_EXAMPLES {
            let curvature = RelativeCurvature {
                along_rolling: a_curv,
                lateral: b_curv,
            };
            let exact = contact_ellipse(load, curvature, &material, HertzMethod::Exact).unwrap();
            let table =
                contact_ellipse(load, curvature, &material, HertzMethod::Tabulated).unwrap();
            assert!(
                (exact.a / table.a - 1.0).abs() < 5e-4,
                "{exact:?} {table:?}"
            );
            assert!(
                (exact.b / table.b - 1.0).abs() < 5e-4,
                "{exact:?} {table:?}"
            );
        }
    }

    #[test]
    fn sphere_on_plane_closed_form() {
        // Sphere of radius R on a plane: a = b = (3 N R / (4 E*))^(1/3), 1/E* = 2 (1 - nu^2)/E.
        let material = Material::new(2.1e11, 0.3).unwrap();
        let (radius, load) = (0.01, 1000.0);
        let e_star = material.young_modulus / (2.0 * (1.0 - 0.09));
        let closed = (3.0 * load * radius / (4.0 * e_star)).cbrt();
        let curvature = RelativeCurvature::from_curvatures(1.0 / radius, 1.0 / radius, 0.0, 0.0);
        for method in [HertzMethod::Exact, HertzMethod::Tabulated] {
            let e = contact_ellipse(load, curvature, &material, method).unwrap();
            assert!(
                (e.a / closed - 1.0).abs() < 1e-9,
                "{method:?}: {} vs {closed}",
                e.a
            );
            assert!((e.b / closed - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn exact_coefficients_reproduce_table() {
        // The exact relations must reproduce the m_exact, n_exact columns (4 decimals printed).
        let t = &*HERTZ_TABLE;
        for i in 0..t.theta_deg.len() {
            let (m, n) = hertz_mn_exact(t.theta_deg[i].to_radians().cos());
            assert!(
                (m - t.m[i]).abs() < 6e-5 * t.m[i].max(1.0),
                "theta {}: m {m}",
                t.theta_deg[i]
            );
            assert!((n - t.n[i]).abs() < 6e-5, "theta {}: n {n}", t.theta_deg[i]);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let material = contact_material();
        let curvature = RelativeCurvature::cylindrical_tread(0.32, 0.2);
        assert!(contact_ellipse(-1.0, curvature, &material, HertzMethod::Exact).is_err());
        assert!(contact_ellipse(f64::NAN, curvature, &material, HertzMethod::Exact).is_err());
        let flat = RelativeCurvature {
            along_rolling: 0.0,
            lateral: 2.5,
        };
        assert!(contact_ellipse(1e4, flat, &material, HertzMethod::Exact).is_err());
        // Zero load and zero lateral curvature are outside Hertz's range too.
        assert!(contact_ellipse(0.0, curvature, &material, HertzMethod::Exact).is_err());
        let line = RelativeCurvature {
            along_rolling: 2.5,
            lateral: 0.0,
        };
        assert!(contact_ellipse(1e4, line, &material, HertzMethod::Exact).is_err());
        assert!(hertz_mn_tabulated(0.1).is_err());
    }

    /// The Hertz table needs at least four rows with increasing theta.
    #[test]
    fn bad_hertz_tables_are_refused() {
        assert!(parse_hertz_table("0.5,1,1\n1,2,2\n2,3,3\n4,4,4\n").is_ok());
        assert!(parse_hertz_table("0.5,1,1\n1,2,2\n2,3,3\n").is_err());
        assert!(parse_hertz_table("0.5,1,1\n1,2,2\n1,3,3\n4,4,4\n").is_err());
        assert!(parse_hertz_table("0.5,1,1\n1,2,x\n2,3,3\n4,4,4\n").is_err());
    }

    /// The relative curvatures are half the sums of both bodies' (Hertz's A and B), and the peak
    /// pressure of the 30 kN tram patch (4.2758 x 3.1267 mm, hertz_worked_examples.csv) is
    /// 3 N / (2 pi a b) = 1.071418 GPa, by hand.
    #[test]
    fn curvature_sums_and_peak_pressure_by_hand() {
        let k = RelativeCurvature::from_curvatures(1.0, 2.0, 4.0, 8.0);
        assert_eq!((k.along_rolling, k.lateral), (2.5, 5.0));
        let patch = ContactEllipse {
            a: 4.2758e-3,
            b: 3.1267e-3,
        };
        assert!((patch.peak_pressure(30e3) / 1.071_418_3e9 - 1.0).abs() < 1e-6);
    }
}
