//! Random and Latin-hypercube samples of named parameters over [min, max] ranges, from a seed:
//! the same seed gives the same samples on every machine (a small PRNG of our own, so that no
//! crate's version can change them).

/// How the points of a sample are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleMethod {
    /// Each parameter independently uniform over its range.
    Random,
    /// Latin hypercube (McKay, Beckman and Conover 1979): each parameter's range is cut into
    /// `count` equal strata and every stratum holds exactly one point, at a uniform position
    /// within it; the strata are paired across parameters by independent random permutations.
    LatinHypercube,
}

impl SampleMethod {
    pub fn parse(text: &str) -> Option<SampleMethod> {
        match text {
            "random" => Some(SampleMethod::Random),
            "lhs" | "latin-hypercube" => Some(SampleMethod::LatinHypercube),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            SampleMethod::Random => "random",
            SampleMethod::LatinHypercube => "lhs",
        }
    }
}

/// SplitMix64 (Steele, Lea and Flood 2014; Vigna's reference constants): 64 bits of state,
/// every seed a full-period stream; plenty for placing a few thousand points.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1): the top 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in 0..n (n > 0), without modulo bias (Lemire's multiply-shift with rejection).
    pub fn below(&mut self, n: u64) -> u64 {
        let threshold = n.wrapping_neg() % n;
        loop {
            let m = u128::from(self.next_u64()) * u128::from(n);
            if (m as u64) >= threshold {
                return (m >> 64) as u64;
            }
        }
    }
}

/// `count` points over the given ranges (`[min, max]` per parameter, min < max): `points[i][j]`
/// is parameter j of point i. Deterministic in (method, ranges, count, seed).
pub fn sample(
    method: SampleMethod,
    ranges: &[(f64, f64)],
    count: usize,
    seed: u64,
) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(seed);
    let mut points = vec![vec![0.0; ranges.len()]; count];
    for (j, &(min, max)) in ranges.iter().enumerate() {
        // Per parameter: a permutation of the strata (Fisher-Yates), then a position in each.
        let strata: Vec<usize> = match method {
            SampleMethod::Random => Vec::new(),
            SampleMethod::LatinHypercube => {
                let mut p: Vec<usize> = (0..count).collect();
                for i in (1..count).rev() {
                    p.swap(i, rng.below(i as u64 + 1) as usize);
                }
                p
            }
        };
        for (i, point) in points.iter_mut().enumerate() {
            let u = rng.next_f64();
            let fraction = match method {
                SampleMethod::Random => u,
                SampleMethod::LatinHypercube => (strata[i] as f64 + u) / count as f64,
            };
            // Kept inside [min, max) against rounding at the top.
            point[j] = (min + fraction * (max - min)).min(max);
        }
    }
    points
}

/// The stratum of `value` among `count` equal strata of [min, max].
pub fn stratum(value: f64, (min, max): (f64, f64), count: usize) -> usize {
    (((value - min) / (max - min) * count as f64).floor() as usize).min(count - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_reference_sequence() {
        // The first outputs of Vigna's splitmix64.c from seed 1234567.
        let mut rng = SplitMix64::new(1234567);
        let first: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
        assert_eq!(
            first,
            [
                6457827717110365317,
                3203168211198807973,
                9817491932198370423
            ]
        );
    }

    #[test]
    fn every_stratum_of_every_parameter_holds_one_point() {
        let ranges = [(1e6, 3e6), (0.2, 0.4), (-1.0, 1.0)];
        for count in [1, 2, 7, 50] {
            for seed in [0, 1, 42] {
                let points = sample(SampleMethod::LatinHypercube, &ranges, count, seed);
                assert_eq!(points.len(), count);
                for (j, &range) in ranges.iter().enumerate() {
                    let mut seen = vec![0; count];
                    for p in &points {
                        assert!(p[j] >= range.0 && p[j] <= range.1);
                        seen[stratum(p[j], range, count)] += 1;
                    }
                    assert!(seen.iter().all(|&n| n == 1), "{count} {seed} {j}: {seen:?}");
                }
            }
        }
    }

    #[test]
    fn same_seed_same_points_other_seed_other_points() {
        let ranges = [(0.0, 1.0), (5.0, 9.0)];
        for method in [SampleMethod::Random, SampleMethod::LatinHypercube] {
            let a = sample(method, &ranges, 10, 7);
            assert_eq!(a, sample(method, &ranges, 10, 7));
            assert_ne!(a, sample(method, &ranges, 10, 8));
            assert!(
                a.iter()
                    .all(|p| (0.0..1.0).contains(&p[0]) && (5.0..9.0).contains(&p[1]))
            );
        }
    }
}
