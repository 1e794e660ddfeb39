#!/usr/bin/env bash
# Forward dynamics on dense spatial chains, dense against recursive (docs/performance.md,
# "Recursive forward dynamics"): per chain and form, the operation counts (`tram generate
# --stats`), the compile time of the generated file alone (rustc -C opt-level=3, as the release
# build of `generated`), then the runtime per call of every chain compiled into `generated`
# (TRAM_MODELS=FILE.toml,...) by the criterion bench `recursive`.
#
# The library's tree models are compiled in a second time as `NAME_recursive` (a copy of the
# spec with `dynamics = "recursive"`), so the bench compares both forms on them too.
#
# Usage: scripts/forward-dynamics-chains.sh [OUT_DIR]   (BODIES="4 8 16 32" by default;
# TWINS="double_pendulum free_body spatial_chain bogie_tree bw tram3" by default)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$(mkdir -p "${1:-/tmp/forward-dynamics-chains}" && cd "${1:-/tmp/forward-dynamics-chains}" && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
bodies=${BODIES-4 8 16 32}
twins=${TWINS-double_pendulum free_body spatial_chain bogie_tree bw tram3}
cd "$root"
cargo build --release -p tram
cargo build --release -p model-spec --example dense_chain
# the release-profile model-api (release/deps also holds the unoptimised build-script copy)
cargo build --release -p model-api
api=$target/release/libmodel_api.rlib
models=()
: > "$out/compile.txt"
for n in $bodies; do
  for form in dense recursive; do
    name=chain$n
    [[ $form == recursive ]] && name=${name}_recursive
    "$target/release/examples/dense_chain" "$n" "$form" > "$out/$name.toml"
    "$target/release/tram" generate "$out/$name.toml" -o "$out/$name.rs" --stats > "$out/$name.stats"
    start=$(date +%s.%N)
    rustc --edition 2024 -C opt-level=3 --crate-type rlib --crate-name "$name" \
      --extern model_api="$api" -o "$out/lib$name.rlib" "$out/$name.rs" 2> "$out/$name.rustc.log"
    end=$(date +%s.%N)
    echo "$name $(echo "$end - $start" | bc) s" | tee -a "$out/compile.txt"
    models+=("$out/$name.toml")
  done
done
ln -sfn "$root/model-spec/models/parts" "$out/parts"   # the twins' includes
for m in $twins; do
  # the model's own name line goes (the name becomes the file stem), the form comes in
  { grep -q '^\[model\]' "model-spec/models/$m.toml" || printf '[model]\n'; cat "model-spec/models/$m.toml"; } \
    | sed -e "/^name = \"$m\"$/d" -e '/^\[model\]$/a dynamics = "recursive"' > "$out/${m}_recursive.toml"
  models+=("$out/${m}_recursive.toml")
done
TRAM_MODELS=$(IFS=,; echo "${models[*]}") cargo bench -p benches --bench recursive \
  | tee "$out/bench.txt"
