#!/usr/bin/env bash
# The compile time and the runtime of each form of forward dynamics alone, on dense spatial
# chains (docs/performance.md, "Recursive forward dynamics"). A generated model file has every
# function (M, bias, forces, sensors, forward_dynamics); here the bodies the form does not call
# are emptied (awk, on the formatted code: a method runs from `    fn NAME(` to `    }`):
#   dense:     mass_matrix_and_bias + forces + forward_dynamics (the Cholesky route)
#   recursive: forces + forward_dynamics (the articulated-body algorithm)
# Each is compiled alone with rustc -C opt-level=3 (as the release build of `generated`),
# timed, then linked into a small main that times forward_dynamics at the benches' state
# (q_i = 0.1 + 0.05 i, q'_i = 0.3 - 0.07 i), best of 5 runs of N calls.
#
# Usage: scripts/forward-dynamics-compile.sh [OUT_DIR]
#   (DENSE="4 8 16 32", RECURSIVE="4 8 16 32 64" chain sizes by default)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$(mkdir -p "${1:-/tmp/forward-dynamics-compile}" && cd "${1:-/tmp/forward-dynamics-compile}" && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
cd "$root"
cargo build --release -p tram
cargo build --release -p model-spec --example dense_chain
# the release-profile model-api (release/deps also holds the unoptimised build-script copy)
cargo build --release -p model-api
api=$target/release/libmodel_api.rlib

keep_only() { # FILE KEPT... : empties every method body but default, info and the KEPT ones
  local file=$1; shift
  awk -v keep=" default info $* " '
    /^    fn [a-z_]+\(/ { name = $2; sub(/\(.*/, "", name); skipping = index(keep, " " name " ") == 0
                          print; next }
    skipping && /^    }$/ { skipping = 0 }
    !skipping { print }' "$file"
}

measure() { # BODIES FORM
  local n=$1 form=$2 name=chain$1_$2
  "$target/release/examples/dense_chain" "$n" "$form" > "$out/$name.toml"
  "$target/release/tram" generate "$out/$name.toml" -o "$out/$name.full.rs" --stats > "$out/$name.stats"
  if [[ $form == dense ]]; then
    keep_only "$out/$name.full.rs" mass_matrix_and_bias forces forward_dynamics > "$out/$name.rs"
  else
    keep_only "$out/$name.full.rs" forces forward_dynamics > "$out/$name.rs"
  fi
  local start end ty
  start=$(date +%s.%N)
  rustc --edition 2024 -C opt-level=3 --crate-type rlib --crate-name "$name" \
    --extern model_api="$api" -o "$out/lib$name.rlib" "$out/$name.rs" 2> "$out/$name.rustc.log"
  end=$(date +%s.%N)
  ty=$(grep -o 'pub struct [A-Za-z0-9]*' "$out/$name.rs" | head -1 | cut -d' ' -f3)
  cat > "$out/${name}_main.rs" <<RS
use model_api::{Dynamics, Inputs};
fn main() {
    let model = $name::$ty::default();
    let n = model.info().nq();
    let q: Vec<f64> = (0..n).map(|i| 0.1 + 0.05 * i as f64).collect();
    let qd: Vec<f64> = (0..n).map(|i| 0.3 - 0.07 * i as f64).collect();
    let x = Inputs { q: &q, qd: &qd, driven: &[], t: 0.0, params: &[] };
    let mut qdd = vec![0.0; n];
    let calls = 20_000_000 / (n * n).max(100);
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = std::time::Instant::now();
        for _ in 0..calls {
            model.forward_dynamics(std::hint::black_box(&x), &mut qdd);
            std::hint::black_box(&qdd);
        }
        best = best.min(start.elapsed().as_nanos() as f64 / calls as f64);
    }
    println!("{best:.0}");
}
RS
  rustc --edition 2024 -C opt-level=3 --extern model_api="$api" --extern "$name=$out/lib$name.rlib" \
    -L "$(dirname "$api")" -o "$out/${name}_main" "$out/${name}_main.rs" 2>> "$out/$name.rustc.log"
  local ops
  ops=$(awk '$1 == "forward_dynamics" { print $4 + $6 + $8 + $10 + $12 + $14 + $16 }' "$out/$name.stats")
  printf '%s\t%s ops\tcompile %.1f s\t%s ns per call\n' "$name" "$ops" "$(echo "$end - $start" | bc)" \
    "$("$out/${name}_main")" | tee -a "$out/results.txt"
}

: > "$out/results.txt"
for n in ${DENSE-4 8 16 32}; do measure "$n" dense; done
for n in ${RECURSIVE-4 8 16 32 64}; do measure "$n" recursive; done
