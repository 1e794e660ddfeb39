//! Where the generated form stops serving a model well (issue 10, section 2): the warning of
//! `generated/build.rs` and `tram generate --stats`. The measure is the operation count of
//! `mass_matrix_and_bias` (the generator's own stats): it grows as N^2 for a dense M, and what
//! it costs follows it. The figures behind the thresholds are in docs/performance.md
//! ("Model size"): dense spatial chains of 3-rotation bodies.
use crate::emit::Stats;

/// Above this, the generated code compiles slowly: a dense 48-coordinate chain (21 675
/// operations) took 19 s in the release build, 96 coordinates (80 347) 86 s; 12 coordinates
/// (1 863) 0.3 s. Compile time grows about as the operations to the power 1.5.
pub const SLOW_COMPILE_OPERATIONS: usize = 20_000;

/// Above this, the generated code is likely slower than the numeric engine (it no longer fits
/// in the caches): 1.5 times faster at 96 coordinates (80 347 operations), 3 times slower at 192
/// (308 283); the crossover is near 150 coordinates.
pub const SLOWER_THAN_NUMERIC_OPERATIONS: usize = 150_000;

/// Every arithmetic operation and function call of one generated function.
pub fn operations(s: &Stats) -> usize {
    s.additions + s.multiplications + s.divisions + s.negations + s.trig + s.sqrt + s.other
}

/// The warning for a model whose `mass_matrix_and_bias` passes a threshold, or `None`.
pub fn size_warning(model: &str, stats: &[Stats]) -> Option<String> {
    let ops = stats
        .iter()
        .find(|s| s.function == "mass_matrix_and_bias")
        .map(operations)?;
    if ops <= SLOW_COMPILE_OPERATIONS {
        return None;
    }
    let mut w = format!(
        "model `{model}`: mass_matrix_and_bias has {ops} operations (more than \
         {SLOW_COMPILE_OPERATIONS}): its generated code compiles slowly (dense chains: 21 675 \
         operations 19 s, 80 347 operations 86 s, 308 283 operations 1003 s)"
    );
    if ops > SLOWER_THAN_NUMERIC_OPERATIONS {
        w += &format!(
            " and likely runs slower than the numeric engine (more than \
             {SLOWER_THAN_NUMERIC_OPERATIONS} operations; 3 times slower at 308 283)"
        );
    }
    w += "; leave it out of the default build with `[model] build = false` \
          (docs/performance.md, \"Model size\")";
    Some(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(function: &str, additions: usize, multiplications: usize) -> Stats {
        Stats {
            function: function.into(),
            additions,
            multiplications,
            trig: 10,
            ..Stats::default()
        }
    }

    #[test]
    fn no_warning_at_or_below_the_compile_threshold() {
        assert_eq!(
            size_warning("m", &[stats("mass_matrix_and_bias", 275, 556)]),
            None
        );
        let at = SLOW_COMPILE_OPERATIONS - 10;
        assert_eq!(
            size_warning("m", &[stats("mass_matrix_and_bias", at, 0)]),
            None
        );
        // Only M with bias counts: a large `forces` is no reason.
        assert_eq!(size_warning("m", &[stats("forces", 90_000, 90_000)]), None);
    }

    #[test]
    fn compile_warning_just_above_the_threshold() {
        let w = size_warning(
            "big",
            &[stats(
                "mass_matrix_and_bias",
                SLOW_COMPILE_OPERATIONS - 9,
                0,
            )],
        )
        .expect("a warning");
        assert!(
            w.contains("model `big`: mass_matrix_and_bias has 20001 operations"),
            "{w}"
        );
        assert!(w.contains("compiles slowly"), "{w}");
        assert!(!w.contains("slower than the numeric engine"), "{w}");
        assert!(w.contains("build = false"), "{w}");
    }

    #[test]
    fn runtime_warning_above_the_second_threshold() {
        let w = size_warning("huge", &[stats("mass_matrix_and_bias", 100_000, 50_000)]).unwrap();
        assert!(w.contains("150010 operations"), "{w}");
        assert!(w.contains("compiles slowly"), "{w}");
        assert!(w.contains("slower than the numeric engine"), "{w}");
        let w = size_warning("huge", &[stats("mass_matrix_and_bias", 100_000, 49_990)]).unwrap();
        assert!(!w.contains("slower than the numeric engine"), "{w}");
    }
}
