#!/usr/bin/env bash
# Instruction counts of a whole run (valgrind's callgrind: repeatable whatever else the
# machine does), per format, then criterion's step bench against a saved baseline.
#   benches/instructions.sh                 # counts, then `cargo bench --bench step`
#   BASELINE=main benches/instructions.sh   # ... compared with `--baseline main`
#   STEPS=100 SCENE=experiments/pot.toml CRITERION=0 benches/instructions.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${SCENE:-experiments/campfire.toml}
steps=${STEPS:-50}
cargo build --release --quiet
echo "| scene | format | steps | instructions | per step |"
echo "|---|---|---|---|---|"
for fmt in I16F16 I32F32 f64; do
  n=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null \
        ./target/release/kaen hash "$scene" --steps "$steps" --numeric "$fmt" --threads 1 2>&1 \
      | sed -n 's/.*Collected : *\([0-9]*\).*/\1/p')
  echo "| $(basename "$scene" .toml) | $fmt | $steps | $n | $((n / steps)) |"
done
if [ "${CRITERION:-1}" = 1 ]; then
  if [ -n "${BASELINE:-}" ]; then
    cargo bench --bench step -- --baseline "$BASELINE"
  else
    cargo bench --bench step -- --save-baseline current
  fi
fi
