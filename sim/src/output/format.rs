//! Number formatting of the CSV files: seven significant digits written straight into the
//! output buffer (a run writes about a million numbers: `format!` with an exact precision cost
//! as much as the simulation itself).

/// Seven significant digits, decimal where that is readable (1e-4 <= |x| < 1e7) and
/// exponential otherwise (`2.500000e-5`), trailing zeros of the decimal form trimmed; zero
/// (either sign) is `0`.
pub fn general(x: f64) -> String {
    let mut out = Vec::with_capacity(16);
    write_general(&mut out, x);
    String::from_utf8(out).expect("ASCII digits")
}

/// Powers of ten exact in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// round(a 10^k) with a single rounding where 10^k is exact.
fn scaled(a: f64, k: i32) -> f64 {
    let m = if (0..=22).contains(&k) {
        a * POW10[k as usize]
    } else if (-22..0).contains(&k) {
        a / POW10[(-k) as usize]
    } else {
        a * 10f64.powi(k)
    };
    m.round()
}

/// [`general`] appended to `out`.
pub fn write_general(out: &mut Vec<u8>, x: f64) {
    if x == 0.0 {
        out.push(b'0');
        return;
    }
    if !x.is_finite() {
        out.extend_from_slice(format!("{x}").as_bytes());
        return;
    }
    let a = x.abs();
    // The decimal exponent and a mantissa of exactly seven digits (log10 may be one off near
    // powers of ten, and rounding may carry into an eighth digit).
    let mut e = a.log10().floor() as i32;
    let mut m = scaled(a, 6 - e);
    if m >= 1e7 {
        e += 1;
        m = scaled(a, 6 - e);
    } else if m < 1e6 {
        e -= 1;
        m = scaled(a, 6 - e);
        if m >= 1e7 {
            e += 1;
            m = 1e6;
        }
    }
    let mut digits = [0u8; 7];
    let mut v = m as u64;
    for d in digits.iter_mut().rev() {
        *d = b'0' + (v % 10) as u8;
        v /= 10;
    }
    // Built on the stack and appended once: a run writes about a million numbers.
    let mut text = Text::default();
    if x < 0.0 {
        text.push(b'-');
    }
    if (-4..7).contains(&e) {
        // The decimal form without trailing zeros after the point (nor a bare point).
        let significant = 7 - digits.iter().rev().take_while(|&&d| d == b'0').count();
        if e >= 0 {
            let whole = (e + 1) as usize;
            text.extend(&digits[..whole]);
            if significant > whole {
                text.push(b'.');
                text.extend(&digits[whole..significant]);
            }
        } else {
            text.extend(b"0.");
            text.extend(&[b'0'; 4][..(-e - 1) as usize]);
            text.extend(&digits[..significant]);
        }
    } else {
        text.push(digits[0]);
        text.push(b'.');
        text.extend(&digits[1..]);
        text.push(b'e');
        text.exponent(e);
    }
    out.extend_from_slice(text.as_slice());
}

/// A number's text, at most 15 bytes (`-1.234567e-308`).
#[derive(Default)]
struct Text {
    bytes: [u8; 16],
    len: usize,
}

impl Text {
    fn push(&mut self, b: u8) {
        self.bytes[self.len] = b;
        self.len += 1;
    }
    fn extend(&mut self, bytes: &[u8]) {
        self.bytes[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
    }
    /// A decimal exponent as `{}` prints it (`-5`, `12`, `-308`).
    fn exponent(&mut self, e: i32) {
        if e < 0 {
            self.push(b'-');
        }
        let magnitude = e.unsigned_abs();
        let digits = [magnitude / 100, magnitude / 10 % 10, magnitude % 10].map(|d| b'0' + d as u8);
        let first = match magnitude {
            100.. => 0,
            10..=99 => 1,
            _ => 2,
        };
        self.extend(&digits[first..]);
    }
    fn as_slice(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

#[cfg(test)]
mod tests {
    use super::{Text, general};

    #[test]
    fn exponents_print_as_std_prints_them() {
        for e in -330..=330 {
            let mut text = Text::default();
            text.exponent(e);
            assert_eq!(std::str::from_utf8(text.as_slice()).unwrap(), e.to_string());
        }
    }

    /// The reference: std's exact formatting (the first implementation).
    fn by_std(x: f64) -> String {
        if x == 0.0 {
            return "0".to_string();
        }
        let exponent = x.abs().log10().floor() as i32;
        if (-4..7).contains(&exponent) {
            let decimals = (6 - exponent).max(0) as usize;
            let text = format!("{x:.decimals$}");
            let text = if text.contains('.') {
                text.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                text
            };
            if text == "-0" { "0".to_string() } else { text }
        } else {
            format!("{x:.6e}")
        }
    }

    /// Against exact decimal rounding over 200,000 values from 1e-30 to 1e30: the same text
    /// but for a rare last digit where a value lies within an ulp of a rounding tie, and then
    /// still within one unit of the seventh digit.
    #[test]
    fn agrees_with_exact_decimal_rounding() {
        let mut state = 12345u64;
        let mut differ = 0;
        for _ in 0..200_000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let sign = if state & 1 == 0 { 1.0 } else { -1.0 };
            let x = sign * 10f64.powf(60.0 * u - 30.0);
            let (fast, exact) = (general(x), by_std(x));
            if fast != exact {
                differ += 1;
                let (a, b): (f64, f64) = (fast.parse().unwrap(), exact.parse().unwrap());
                assert!(
                    (a - b).abs() <= 1.01e-6 * x.abs(),
                    "{x:e}: {fast} vs {exact}"
                );
            }
        }
        assert!(differ < 20, "{differ} of 200000 differ");
    }

    #[test]
    fn seven_significant_digits() {
        for (x, text) in [
            (0.0, "0"),
            (-0.0, "0"),
            (0.001, "0.001"),
            (1.2345678, "1.234568"),
            (-43192.449123, "-43192.45"),
            (1200.0, "1200"),
            (2.5e-5, "2.500000e-5"),
            (1.5e8, "1.500000e8"),
            (-0.00012345678, "-0.0001234568"),
        ] {
            assert_eq!(general(x), text, "{x}");
        }
        // What is printed reads back within half a unit of the seventh digit.
        for x in [0.3333333333, 98765.4321, -7.1e-3, 4.4e9] {
            let back: f64 = general(x).parse().unwrap();
            assert!((back / x - 1.0).abs() < 5e-7, "{x}");
        }
    }
}
