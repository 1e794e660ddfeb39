//! Physical validity of an inertia tensor, checked on its principal moments.

/// Principal moments of the tensor [[a, d, e], [d, b, f], [e, f, c]], ascending
/// (closed form for a symmetric 3x3 matrix, Smith 1961).
pub fn principal_moments(a: f64, b: f64, c: f64, d: f64, e: f64, f: f64) -> [f64; 3] {
    let p1 = d * d + e * e + f * f;
    if p1 == 0.0 {
        let mut v = [a, b, c];
        v.sort_by(f64::total_cmp);
        return v;
    }
    let q = (a + b + c) / 3.0;
    let p2 = (a - q).powi(2) + (b - q).powi(2) + (c - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let (ba, bb, bc, bd, be, bf) = ((a - q) / p, (b - q) / p, (c - q) / p, d / p, e / p, f / p);
    let det = ba * (bb * bc - bf * bf) - bd * (bd * bc - bf * be) + be * (bd * bf - bb * be);
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let hi = q + 2.0 * p * phi.cos();
    let lo = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [lo, 3.0 * q - hi - lo, hi]
}

/// `[ixx, iyy, izz, ixy, ixz, iyz]` at the default parameters. A massless body must have
/// zero inertia (an inertia is a mass integral); otherwise the principal moments must be
/// >= 0 and each at most the sum of the other two, within 1e-9 of the trace.
pub fn check_inertia(mass: f64, i: [f64; 6]) -> Result<(), (String, String)> {
    if mass == 0.0 {
        if i.iter().any(|x| *x != 0.0) {
            let msg = "a body of zero mass has a non-zero inertia".to_string();
            let help = "give the body its mass, or remove its inertia (a massless frame has none)"
                .to_string();
            return Err((msg, help));
        }
        return Ok(());
    }
    let m = principal_moments(i[0], i[1], i[2], i[3], i[4], i[5]);
    let tol = 1e-9 * (m[0].abs() + m[1].abs() + m[2].abs()).max(f64::MIN_POSITIVE);
    let list = format!("{:.6e}, {:.6e}, {:.6e}", m[0], m[1], m[2]);
    if m[0] < -tol {
        let msg =
            format!("the inertia tensor is not positive semi-definite: principal moments {list}");
        let help = "check the signs and sizes of the products ixy, ixz, iyz (tensor entries about the centre of mass)".to_string();
        return Err((msg, help));
    }
    if m[2] > m[0] + m[1] + tol {
        let msg =
            format!("the inertia tensor breaks the triangle inequality: principal moments {list}");
        let help =
            "no real body has a principal moment larger than the sum of the other two".to_string();
        return Err((msg, help));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_of_a_rotated_tensor() {
        // diag(1, 2, 3) rotated about z by 45 degrees.
        let m = principal_moments(1.5, 1.5, 3.0, -0.5, 0.0, 0.0);
        for (x, y) in m.iter().zip([1.0, 2.0, 3.0]) {
            assert!((x - y).abs() < 1e-12, "{m:?}");
        }
    }

    #[test]
    fn rules() {
        assert!(check_inertia(1.0, [1.0, 2.0, 2.5, 0.1, -0.2, 0.05]).is_ok());
        // diag(1, 2, 3) is a flat plate: any product of inertia pushes it past the limit.
        assert!(check_inertia(1.0, [1.0, 2.0, 3.0, 0.1, -0.2, 0.05]).is_err());
        assert!(check_inertia(1.0, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]).is_ok());
        assert!(check_inertia(1.0, [1.0, 1.0, 3.0, 0.0, 0.0, 0.0]).is_err());
        assert!(check_inertia(1.0, [1.0, 1.0, 1.0, 2.0, 0.0, 0.0]).is_err());
        assert!(check_inertia(0.0, [0.0; 6]).is_ok());
        assert!(check_inertia(0.0, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    }
}
