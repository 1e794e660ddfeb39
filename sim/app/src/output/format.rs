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

/// The powers of ten of f64, each the double nearest to it (exact up to 1e22): a table,
/// since `powi` rounds at every squaring and costs a call (an eighth of a run's numbers are
/// rounding noise below 1e-16).
const POW10: [f64; 309] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22, 1e23, 1e24, 1e25, 1e26, 1e27, 1e28, 1e29, 1e30, 1e31, 1e32,
    1e33, 1e34, 1e35, 1e36, 1e37, 1e38, 1e39, 1e40, 1e41, 1e42, 1e43, 1e44, 1e45, 1e46, 1e47, 1e48,
    1e49, 1e50, 1e51, 1e52, 1e53, 1e54, 1e55, 1e56, 1e57, 1e58, 1e59, 1e60, 1e61, 1e62, 1e63, 1e64,
    1e65, 1e66, 1e67, 1e68, 1e69, 1e70, 1e71, 1e72, 1e73, 1e74, 1e75, 1e76, 1e77, 1e78, 1e79, 1e80,
    1e81, 1e82, 1e83, 1e84, 1e85, 1e86, 1e87, 1e88, 1e89, 1e90, 1e91, 1e92, 1e93, 1e94, 1e95, 1e96,
    1e97, 1e98, 1e99, 1e100, 1e101, 1e102, 1e103, 1e104, 1e105, 1e106, 1e107, 1e108, 1e109, 1e110,
    1e111, 1e112, 1e113, 1e114, 1e115, 1e116, 1e117, 1e118, 1e119, 1e120, 1e121, 1e122, 1e123,
    1e124, 1e125, 1e126, 1e127, 1e128, 1e129, 1e130, 1e131, 1e132, 1e133, 1e134, 1e135, 1e136,
    1e137, 1e138, 1e139, 1e140, 1e141, 1e142, 1e143, 1e144, 1e145, 1e146, 1e147, 1e148, 1e149,
    1e150, 1e151, 1e152, 1e153, 1e154, 1e155, 1e156, 1e157, 1e158, 1e159, 1e160, 1e161, 1e162,
    1e163, 1e164, 1e165, 1e166, 1e167, 1e168, 1e169, 1e170, 1e171, 1e172, 1e173, 1e174, 1e175,
    1e176, 1e177, 1e178, 1e179, 1e180, 1e181, 1e182, 1e183, 1e184, 1e185, 1e186, 1e187, 1e188,
    1e189, 1e190, 1e191, 1e192, 1e193, 1e194, 1e195, 1e196, 1e197, 1e198, 1e199, 1e200, 1e201,
    1e202, 1e203, 1e204, 1e205, 1e206, 1e207, 1e208, 1e209, 1e210, 1e211, 1e212, 1e213, 1e214,
    1e215, 1e216, 1e217, 1e218, 1e219, 1e220, 1e221, 1e222, 1e223, 1e224, 1e225, 1e226, 1e227,
    1e228, 1e229, 1e230, 1e231, 1e232, 1e233, 1e234, 1e235, 1e236, 1e237, 1e238, 1e239, 1e240,
    1e241, 1e242, 1e243, 1e244, 1e245, 1e246, 1e247, 1e248, 1e249, 1e250, 1e251, 1e252, 1e253,
    1e254, 1e255, 1e256, 1e257, 1e258, 1e259, 1e260, 1e261, 1e262, 1e263, 1e264, 1e265, 1e266,
    1e267, 1e268, 1e269, 1e270, 1e271, 1e272, 1e273, 1e274, 1e275, 1e276, 1e277, 1e278, 1e279,
    1e280, 1e281, 1e282, 1e283, 1e284, 1e285, 1e286, 1e287, 1e288, 1e289, 1e290, 1e291, 1e292,
    1e293, 1e294, 1e295, 1e296, 1e297, 1e298, 1e299, 1e300, 1e301, 1e302, 1e303, 1e304, 1e305,
    1e306, 1e307, 1e308,
];

/// `a 10^k`: a single rounding where 10^k is exact, two elsewhere.
fn scaled(a: f64, k: i32) -> f64 {
    if (0..=308).contains(&k) {
        a * POW10[k as usize]
    } else if (-308..0).contains(&k) {
        a / POW10[(-k) as usize]
    } else {
        // 10^k overflows: |x| < 1e-302, in two steps.
        a * 1e30 * POW10[(k - 30) as usize]
    }
}

/// `m.round()` for 0.5 <= m < 2^52, without the libcall `round` is on a target without
/// SSE4.1. The sum m + 0.5 may round, but never up to the next integer: if n <= m + 0.5 < n + 1
/// (n >= 1), the doubles just below n + 0.5 and just below n + 1 have one spacing u (no power of
/// two, an integer, lies in [n + 0.5, n + 1)), so m <= n + 0.5 - u and m + 0.5 <= n + 1 - u, a
/// double. A tie m = n - 0.5 gives exactly n, as `round` (half away from zero) does.
/// Converted through i64: a conversion to u64 takes a dozen instructions on x86-64.
fn round_half_up(m: f64) -> u64 {
    (m + 0.5) as i64 as u64
}

/// floor(log10 a) or one less (a > 0 finite), from the binary exponent p of a: a in
/// [2^p, 2^(p+1)) gives p log10 2 <= log10 a < p log10 2 + 0.302. The floor of p log10 2 is
/// p 78913 / 2^18 rounded down, exact for every p of an f64 (tested).
fn decimal_exponent_estimate(a: f64) -> i32 {
    let bits = a.to_bits();
    let biased = (bits >> 52) as i32;
    let p = if biased == 0 {
        // Subnormal: the mantissa's leading bit gives the exponent.
        -1011 - bits.leading_zeros() as i32
    } else {
        biased - 1023
    };
    (p * 78913) >> 18
}

/// The decimal exponent of a > 0 and its mantissa rounded to exactly seven digits.
#[inline(always)]
fn seven_digits(a: f64) -> (i32, u64) {
    let mut e = decimal_exponent_estimate(a);
    let mut m = round_half_up(scaled(a, 6 - e));
    // Eight digits: the estimate was one low (a power of ten lies between 2^p and a, so a is
    // below twice it and one step up suffices), or rounding carried (9999999.5 -> 1000000 at
    // the next exponent).
    if m >= 10_000_000 {
        e += 1;
        m = round_half_up(scaled(a, 6 - e));
    }
    (e, m)
}

/// The two-digit texts of 0 to 99, back to back.
const DIGIT_PAIRS: [u8; 200] = {
    let mut pairs = [0u8; 200];
    let mut i = 0;
    while i < 100 {
        pairs[2 * i] = b'0' + (i / 10) as u8;
        pairs[2 * i + 1] = b'0' + (i % 10) as u8;
        i += 1;
    }
    pairs
};

/// The text of n < 100 in two digits.
fn pair(n: u32) -> [u8; 2] {
    let i = 2 * n as usize;
    [DIGIT_PAIRS[i], DIGIT_PAIRS[i + 1]]
}

/// The seven digits of 10^6 <= m < 10^7 in ASCII, in the low seven bytes of a word with the
/// first digit lowest: `to_le_bytes` writes them in order, and a shift drops leading ones.
fn ascii_digits(m: u64) -> u64 {
    let (high, low) = ((m / 10_000) as u32, (m % 10_000) as u32);
    let pair = |n: u32| u64::from(u16::from_le_bytes(pair(n)));
    u64::from(b'0' + (high / 100) as u8)
        | pair(high % 100) << 8
        | pair(low / 100) << 24
        | pair(low % 100) << 40
}

/// The number of `digits` (of [`ascii_digits`]) without the trailing zeros: with each `0`
/// turned into a zero byte, the zero bytes at the top of the word.
fn significant_digits(digits: u64) -> usize {
    let zeros_cleared = digits ^ 0x0030_3030_3030_3030;
    8 - (zeros_cleared.leading_zeros() / 8) as usize
}

/// [`general`] appended to `out`.
pub fn write_general(out: &mut Vec<u8>, x: f64) {
    let mut text = Text::default();
    text.general(x);
    text.append_to(out);
}

/// CSV rows being formatted: a buffer kept from row to row and from sample to sample, never
/// zeroed again (numbers are written in place at fixed sizes, and only the first `len` bytes
/// are rows), so that a number costs no handling of a vector's length and capacity.
#[derive(Debug, Default)]
pub struct Rows {
    bytes: Vec<u8>,
    len: usize,
}

impl Rows {
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Appends the row `first,name,values...` (the values as [`general`] writes them).
    pub fn row(&mut self, first: &[u8], name: &str, values: &[f64]) {
        // Room for the row, made once: a number takes at most 16 bytes but writes 24.
        let longest = first.len() + name.len() + 16 * values.len() + TEXT_CAPACITY + 2;
        self.make_room(longest);
        self.text(first);
        self.text(b",");
        self.text(name.as_bytes());
        for &x in values {
            self.number(x);
        }
        self.text(b"\n");
    }

    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }

    fn text(&mut self, text: &[u8]) {
        self.bytes[self.len..self.len + text.len()].copy_from_slice(text);
        self.len += text.len();
    }

    /// `,` and [`general`]`(x)`.
    fn number(&mut self, x: f64) {
        let slot = &mut self.bytes[self.len..self.len + TEXT_CAPACITY];
        let mut text = Text {
            bytes: <&mut [u8; TEXT_CAPACITY]>::try_from(slot).expect("24 bytes"),
            len: 0,
        };
        text.push(b',');
        text.general(x);
        self.len += text.len;
    }

    fn make_room(&mut self, bytes: usize) {
        if self.bytes.len() < self.len + bytes {
            self.bytes.resize(2 * (self.len + bytes), 0);
        }
    }
}

/// std's text of a non-finite number (`NaN` whatever its sign).
#[cold]
fn non_finite(x: f64) -> &'static [u8] {
    match x {
        f64::INFINITY => b"inf",
        f64::NEG_INFINITY => b"-inf",
        _ => b"NaN",
    }
}

/// Room of a [`Text`]: 15 bytes of a number, a separator, and the 8 bytes a fixed-size write
/// may spill past the end.
const TEXT_CAPACITY: usize = 24;

/// A number's text (at most 15 bytes, `-1.234567e-308`) after a separator, built on the stack
/// with writes of fixed sizes: a run writes about a million numbers, and a copy of a variable
/// length is a call of `memcpy`. Its bytes are its own, or a slot of a row (written in place).
struct Text<B = [u8; TEXT_CAPACITY]> {
    bytes: B,
    len: usize,
}

impl Default for Text {
    fn default() -> Self {
        Text {
            bytes: [0; TEXT_CAPACITY],
            len: 0,
        }
    }
}

impl<B: AsMut<[u8]>> Text<B> {
    /// Appends [`general`]`(x)`: inlined into [`Rows::row`]'s loop, where a call would cost a
    /// tenth of the number's formatting.
    #[inline(always)]
    fn general(&mut self, x: f64) {
        // Sorted by the bits (fewer instructions than comparisons of floats).
        let magnitude = x.to_bits() & !(1 << 63);
        if magnitude == 0 {
            self.push(b'0');
            return;
        }
        if magnitude >= f64::INFINITY.to_bits() {
            let text = non_finite(x);
            self.bytes.as_mut()[self.len..self.len + text.len()].copy_from_slice(text);
            self.len += text.len();
            return;
        }
        let (e, m) = seven_digits(f64::from_bits(magnitude));
        let digits = ascii_digits(m);
        // The digits from the `from`th on, and bytes to be cut.
        let eight = |from: usize| (digits >> (8 * from)).to_le_bytes();
        if x.is_sign_negative() {
            self.push(b'-');
        }
        if (-4..7).contains(&e) {
            // The decimal form without trailing zeros after the point (nor a bare point).
            let significant = significant_digits(digits);
            if e >= 0 {
                let whole = (e + 1) as usize;
                self.put(eight(0), whole);
                if significant > whole {
                    self.push(b'.');
                    self.put(eight(whole), significant - whole);
                }
            } else {
                self.put(*b"0.000000", 2 + (-e - 1) as usize);
                self.put(eight(0), significant);
            }
        } else {
            self.push(digits as u8);
            self.push(b'.');
            self.put(eight(1), 6);
            self.push(b'e');
            self.exponent(e);
        }
    }
    fn push(&mut self, b: u8) {
        self.bytes.as_mut()[self.len] = b;
        self.len += 1;
    }
    /// Writes all of `bytes` but keeps only the first `keep`.
    fn put<const N: usize>(&mut self, bytes: [u8; N], keep: usize) {
        self.bytes.as_mut()[self.len..self.len + N].copy_from_slice(&bytes);
        self.len += keep;
    }
    /// A decimal exponent as `{}` prints it (`-5`, `12`, `-308`).
    fn exponent(&mut self, e: i32) {
        if e < 0 {
            self.push(b'-');
        }
        let magnitude = e.unsigned_abs();
        if magnitude < 10 {
            self.push(b'0' + magnitude as u8);
        } else {
            if magnitude >= 100 {
                self.push(b'0' + (magnitude / 100) as u8);
            }
            self.put(pair(magnitude % 100), 2);
        }
    }
}

impl Text {
    #[cfg(test)]
    fn as_slice(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
    /// Appends the text to `out`, copying the whole buffer (a fixed size) and cutting it.
    fn append_to(&self, out: &mut Vec<u8>) {
        let end = out.len() + self.len;
        out.extend_from_slice(&self.bytes);
        out.truncate(end);
    }
}

#[cfg(test)]
mod tests {
    use super::{Rows, Text, ascii_digits, decimal_exponent_estimate, general};

    /// Every seven-digit mantissa's digits (one in 13, and the ends), against std's.
    #[test]
    fn seven_digit_mantissas_give_their_decimal_digits() {
        let ms = (1_000_000..10_000_000)
            .step_by(13)
            .chain([1_000_000, 9_999_999]);
        for m in ms {
            let text = ascii_digits(m).to_le_bytes();
            assert_eq!(&text[..7], m.to_string().as_bytes(), "{m}");
            assert_eq!(text[7], 0, "{m}");
        }
    }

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

    /// The estimate is floor(p log10 2) for every binary exponent p of an f64, at both ends of
    /// each binade, and floor(log10 a) is it or one more (f64 arithmetic is exact enough here:
    /// p log10 2 comes no closer to an integer than 4e-4 but at p = 0).
    #[test]
    fn decimal_exponent_from_the_binary_exponent() {
        for p in -1074..=1023 {
            let low = if p < -1022 {
                f64::from_bits(1 << (p + 1074))
            } else {
                f64::from_bits(((p + 1023) as u64) << 52)
            };
            let high = f64::from_bits((low * 2.0).to_bits() - 1);
            let expected = (p as f64 * std::f64::consts::LOG10_2).floor() as i32;
            for a in [low, high] {
                let e = decimal_exponent_estimate(a);
                assert_eq!(e, expected, "2^{p}: {a:e}");
                let exact = a.log10().floor() as i32;
                assert!(exact == e || exact == e + 1, "{a:e}: {e} vs {exact}");
            }
        }
    }

    /// The documented text of seven digits `d` (no point) times 10^e.
    fn documented(d: &str, e: i32) -> String {
        if (-4..7).contains(&e) {
            let text = if e >= 0 {
                let whole = (e + 1) as usize;
                format!("{}.{}", &d[..whole], &d[whole..])
            } else {
                format!("0.{}{d}", "0".repeat((-e - 1) as usize))
            };
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            format!("{}.{}e{e}", &d[..1], &d[1..])
        }
    }

    /// Seven-digit decimals of every normal exponent read back as they were written.
    #[test]
    fn seven_digit_decimals_round_trip_at_every_exponent() {
        let mut state = 987654321u64;
        for e in -307..=308 {
            for _ in 0..40 {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                // Below 1.797693e308 at the top.
                let span = if e == 308 { 797_693 } else { 9_000_000 };
                let m = 1_000_000 + (state >> 33) % span;
                let x: f64 = format!("{m}e{}", e - 6).parse().unwrap();
                assert_eq!(general(x), documented(&m.to_string(), e), "{m}e{}", e - 6);
                assert_eq!(general(-x), format!("-{}", documented(&m.to_string(), e)));
            }
        }
    }

    /// Powers of ten, the doubles just below them (which round up to them) and the largest
    /// seven-digit value below them.
    #[test]
    fn powers_of_ten_and_just_below() {
        for e in -307..=308 {
            let power: f64 = format!("1e{e}").parse().unwrap();
            let below = f64::from_bits(power.to_bits() - 1);
            assert_eq!(general(power), documented("1000000", e), "1e{e}");
            assert_eq!(general(below), documented("1000000", e), "below 1e{e}");
            let nines: f64 = format!("9.999999e{}", e - 1).parse().unwrap();
            assert_eq!(
                general(nines),
                documented("9999999", e - 1),
                "9.999999e{}",
                e - 1
            );
        }
    }

    /// Rounding that carries into an eighth digit moves to the next exponent, and the form
    /// follows the rounded value; ties (exact in binary here) round away from zero.
    #[test]
    fn rounding_carries_and_ties() {
        for (x, text) in [
            (9999999.5, "1.000000e7"),
            (-9999999.5, "-1.000000e7"),
            (9999999.49, "9999999"),
            (1234567.5, "1234568"),
            (8388606.5, "8388607"),
            (999999.96, "1000000"),
            (0.99999996, "1"),
            (0.000099999996, "0.0001"),
            (0.000099999994, "9.999999e-5"),
            (9.9999996e26, "1.000000e27"),
            (9.9999996e-300, "1.000000e-299"),
        ] {
            assert_eq!(general(x), text, "{x:e}");
        }
    }

    /// The extremes of f64: subnormals (scaled in two steps), the smallest normal, the
    /// largest; std's text for the non-finite.
    #[test]
    fn extremes() {
        for (x, text) in [
            (5e-324, "4.940656e-324"),
            (-5e-324, "-4.940656e-324"),
            (f64::MIN_POSITIVE, "2.225074e-308"),
            (f64::MAX, "1.797693e308"),
            (f64::MIN, "-1.797693e308"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "NaN"),
            (-f64::NAN, "NaN"),
        ] {
            assert_eq!(general(x), text, "{x:e}");
        }
        // Subnormals read back within half a unit of their seventh digit or of their last bit.
        for bits in [1u64, 3, 1000, 123_456_789, 1 << 40, (1 << 52) - 1] {
            let x = f64::from_bits(bits);
            let back: f64 = general(x).parse().unwrap();
            let tolerance = (5e-7 * x).max(0.5 * 5e-324);
            assert!((back - x).abs() <= tolerance, "{x:e}: {}", general(x));
            assert_eq!(general(x), format!("{x:.6e}"), "{x:e}");
        }
    }

    /// A row is its first field, its name and each number's text after a comma; rows follow
    /// one another, and a cleared buffer starts again (longer rows than before grow it).
    #[test]
    fn rows_are_the_numbers_after_commas() {
        let values: Vec<f64> = (0..40)
            .map(|k| match k % 5 {
                0 => -1.234567e-308 * (k + 1) as f64,
                1 => 0.0,
                2 => f64::INFINITY,
                3 => 9999999.5 + k as f64,
                _ => -(k as f64) * 0.00012345678,
            })
            .collect();
        let text = |n: usize| -> String {
            let numbers: String = values[..n]
                .iter()
                .map(|&x| format!(",{}", general(x)))
                .collect();
            format!("0.001,fl{numbers}\n")
        };
        let mut rows = Rows::default();
        for n in [0, 1, 16, 17, 40] {
            rows.row(b"0.001", "fl", &values[..n]);
        }
        let all: String = [0, 1, 16, 17, 40].map(text).concat();
        assert_eq!(std::str::from_utf8(rows.as_bytes()).unwrap(), all);
        rows.clear();
        rows.row(b"0.001", "fl", &values[..3]);
        assert_eq!(std::str::from_utf8(rows.as_bytes()).unwrap(), text(3));
    }
}
