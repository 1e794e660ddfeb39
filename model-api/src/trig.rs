//! Sine and cosine for the generated kernels and the track. Most angles of a vehicle are
//! those of its bodies against their track frames, well within pi/4, where the library's
//! `sin_cos` still pays for its general range reduction and a correctly rounded last bit
//! (about 90 instructions a pair); a bogie's right-hand side takes a hundred pairs. Here an
//! angle within pi/4 takes the minimax polynomials of fdlibm's kernels (Sun Microsystems 1993,
//! `k_sin.c` and `k_cos.c` as FreeBSD's msun has them: their own error below 2^-58), and a
//! larger one (a wheel's spin angle, a heading) is first reduced by the nearest multiple of
//! pi/2 in two parts (Cody and Waite's scheme, fdlibm's `e_rem_pio2.c` constants). The results
//! are within two units in the last place of the library's, or 1e-20 absolute near a zero.

// The constants as fdlibm prints them (21 digits; they round to the doubles it uses).
#![allow(clippy::excessive_precision)]

use std::f64::consts::{FRAC_2_PI, FRAC_PI_4};

/// Below this |x|, sin x = x and cos x = 1 to rounding (x^2 / 6 < 2^-55).
const TINY: f64 = 7.450580596923828e-9; // 2^-27
/// pi/2 in two parts: the first 33 bits (so n PIO2_HI is exact for |n| < 2^20) and the rest.
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17; // 0x3FF921FB_54400000
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11; // 0x3DD0B461_1A626331
/// Angles reduced here: |x| below 2^19 pi/2, where n PIO2_HI stays exact and n PIO2_LO's
/// rounding stays below 1e-20 (the library takes larger ones).
const REDUCED_BELOW: f64 = 823_549.6;
/// 1.5 2^52: x + TOINT - TOINT rounds x to an integer (no `round` libcall without SSE4.1).
const TOINT: f64 = 6_755_399_441_055_744.0;

/// sin x.
#[inline]
pub fn sin(x: f64) -> f64 {
    sin_cos(x).0
}

/// cos x.
#[inline]
pub fn cos(x: f64) -> f64 {
    sin_cos(x).1
}

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let a = x.abs();
    if a <= FRAC_PI_4 {
        // sin x = x below TINY also keeps the sign of a zero.
        let sin = if a < TINY { x } else { kernel_sin(x) };
        (sin, kernel_cos(x))
    } else if a < REDUCED_BELOW {
        // x = n pi/2 + r, |r| <= pi/4 (to rounding); x - n PIO2_HI is exact.
        let n = (x * FRAC_2_PI + TOINT) - TOINT;
        let r = (x - n * PIO2_HI) - n * PIO2_LO;
        let (s, c) = (kernel_sin(r), kernel_cos(r));
        match (n as i64) & 3 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    } else {
        x.sin_cos()
    }
}

/// sin x for |x| <= pi/4: x + x^3 (S1 + x^2 S2 + ... + x^10 S6).
#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = x * x;
    let r = S2 + z * (S3 + z * S4) + z * (z * z) * (S5 + z * S6);
    x + (z * x) * (S1 + z * r)
}

/// cos x for |x| <= pi/4: 1 - x^2 / 2 + x^4 (C1 + ... + x^10 C6), the leading part's rounding
/// error added back (`(1 - w) - h` is exact).
#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = x * x;
    let z2 = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + z2 * z2 * (C4 + z * (C5 + z * C6));
    let h = 0.5 * z;
    let w = 1.0 - h;
    w + (((1.0 - w) - h) + z * r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// Units in the last place between a and b (b the reference).
    fn ulps(a: f64, b: f64) -> f64 {
        let spacing = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / spacing
    }

    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn the_two_parts_of_pi_over_2() {
        assert_eq!(PIO2_HI + PIO2_LO, FRAC_PI_2);
        // 33 significant bits: the low 20 of the mantissa are zero.
        assert_eq!(PIO2_HI.to_bits() & 0xF_FFFF, 0);
        assert_eq!(TOINT, 1.5 * 2f64.powi(52));
    }

    /// Within pi/4: one unit in the last place at most, and mostly the library's own bits.
    #[test]
    fn small_angles_within_one_ulp_and_mostly_equal() {
        let mut state = 99u64;
        let (mut worst, mut equal, count) = (0.0f64, 0, 200_000);
        for k in 0..count {
            let u = uniform(&mut state);
            // Uniform over +-pi/4 for half the points, log-uniform down to 1e-12 for the rest.
            let x = if k % 2 == 0 {
                (2.0 * u - 1.0) * FRAC_PI_4
            } else {
                FRAC_PI_4 * 10f64.powf(-12.0 * u) * if k % 4 == 1 { 1.0 } else { -1.0 }
            };
            let ((s, c), (ls, lc)) = (sin_cos(x), x.sin_cos());
            for (ours, library) in [(s, ls), (c, lc)] {
                worst = worst.max(ulps(ours, library));
                equal += usize::from(ours == library);
            }
        }
        assert!(worst <= 1.0, "worst {worst} ulp");
        // 98.4 % of them equal when this was written.
        assert!(
            equal as f64 > 0.97 * (2 * count) as f64,
            "{equal} of {}",
            2 * count
        );
    }

    /// Reduced angles up to 1e5 rad (a wheel's spin over an hour at 10 m/s): within two units
    /// in the last place, or 1e-20 absolute where the value is near zero.
    #[test]
    fn reduced_angles_within_two_ulp_or_1e_20() {
        let mut state = 7u64;
        let mut worst = 0.0f64;
        for k in 0..200_000 {
            let u = uniform(&mut state);
            let x = match k % 3 {
                0 => (2.0 * u - 1.0) * 10.0,
                1 => (2.0 * u - 1.0) * 1e5,
                // Near the multiples of pi/2, where the reduction cancels.
                _ => (k % 1000) as f64 * FRAC_PI_2 + (2.0 * u - 1.0) * 1e-6,
            };
            let ((s, c), (ls, lc)) = (sin_cos(x), x.sin_cos());
            for (ours, library) in [(s, ls), (c, lc)] {
                if (ours - library).abs() > 1e-20 {
                    worst = worst.max(ulps(ours, library));
                }
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
    }

    #[test]
    fn the_ends_of_the_ranges_zeros_and_non_finite() {
        for x in [
            FRAC_PI_4,
            -FRAC_PI_4,
            TINY,
            -TINY,
            1e-300,
            0.5,
            3.0 * FRAC_PI_4,
        ] {
            let ((s, c), (ls, lc)) = (sin_cos(x), x.sin_cos());
            assert!(ulps(s, ls) <= 1.0 && ulps(c, lc) <= 1.0, "{x}");
        }
        assert_eq!(sin(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(sin(0.0).to_bits(), 0f64.to_bits());
        assert_eq!((cos(0.0), cos(-0.0)), (1.0, 1.0));
        // The quadrants: sin and cos of pi/2, pi, 3 pi/2 and their negatives.
        for (n, expected) in [
            (1, (1.0, 0.0)),
            (2, (0.0, -1.0)),
            (3, (-1.0, 0.0)),
            (-1, (-1.0, 0.0)),
        ] {
            let (s, c) = sin_cos(f64::from(n) * FRAC_PI_2);
            assert!(
                (s - expected.0).abs() < 1e-15 && (c - expected.1).abs() < 1e-15,
                "{n}"
            );
        }
        // Past the reduction's range: the library's own values.
        for x in [1e6, -3e7, 1e300] {
            assert_eq!(sin(x).to_bits(), x.sin().to_bits(), "sin {x}");
            assert_eq!(cos(x).to_bits(), x.cos().to_bits(), "cos {x}");
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(sin(x).is_nan() && cos(x).is_nan(), "{x}");
        }
    }
}
