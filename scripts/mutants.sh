#!/usr/bin/env bash
# Mutation testing of the files that hold the paper's rules (docs/testing.md).
#
#   scripts/mutants.sh            every rule file below
#   scripts/mutants.sh FILE...    only these files
#   MUTANTS_ITERATE=1 scripts/mutants.sh
#                                 only what the last run did not catch (and what changed)
#
# Runs cargo-mutants (installed by this script if missing) against the tests of the rules,
# with the golden-hash tests excluded, so a mutant counts as caught only if a test of the
# rule itself fails; prints the score and the survivors. Output in mutants.out/
# (cargo-mutants' own layout). About 15 s a mutant (the `mutants` profile: the test
# profile without debug info); .ci/run does not run it.
#
# The tests run are the unit tests and the integration tests of rules (RULE_TESTS), not the
# slow ones of whole scenes, figures and frames (temperatures, look, figures, render,
# render_formats, accuracy, determinism, cli): those could only catch more, so the score is
# a lower bound.
set -euo pipefail
cd "$(dirname "$0")/.."

RULE_FILES=(
  src/vortex/life.rs
  src/vortex/motion.rs
  src/field/rankine.rs
  src/particle/kernels.rs
  src/particle/death.rs
  src/particle/motion.rs
  src/particle/emission.rs
  src/fuel/heat.rs
  src/obstacle.rs
)
files=("${@:-${RULE_FILES[@]}}")

if ! command -v cargo-mutants >/dev/null; then
  echo "mutants: installing cargo-mutants"
  cargo install cargo-mutants --locked
fi

RULE_TESTS=(
  --lib
  --test equations --test rules --test emission --test obstacles --test fire
  --test eq14_exact --test stability --test passes --test numbers --test constants --test motion
  --test vector_kernels --test mirror
)

args=()
for f in "${files[@]}"; do args+=(-f "$f"); done

# The golden state and frame hashes and the committed figures' bytes are the last net, not
# the test of a rule: a mutant only they catch counts as missed.
[ -n "${MUTANTS_ITERATE:-}" ] && args+=(--iterate)
status=0
cargo mutants "${args[@]}" --profile mutants --jobs "${MUTANTS_JOBS:-2}" \
  --timeout "${MUTANTS_TIMEOUT:-120}" --baseline "${MUTANTS_BASELINE:-run}" --no-shuffle \
  -- "${RULE_TESTS[@]}" -- --skip golden || status=$?

out=mutants.out
caught=$(wc -l < "$out/caught.txt")
if [ -f "$out/previously_caught.txt" ]; then
  # cargo-mutants lists the earlier runs' caught and unviable mutants together: the score
  # below is this run's alone; a full run gives the files' score.
  echo "mutants: $(wc -l < "$out/previously_caught.txt") caught or unviable in earlier runs, not re-run"
fi
missed=$(wc -l < "$out/missed.txt")
timeout=$(wc -l < "$out/timeout.txt")
unviable=$(wc -l < "$out/unviable.txt")
viable=$((caught + missed + timeout))
echo "mutants: $caught caught, $timeout timed out, $missed missed of $viable viable ($unviable unviable)"
if [ "$viable" -gt 0 ]; then
  echo "mutants: score $(( (100 * (caught + timeout)) / viable )) % (caught or timed out)"
fi
if [ "$missed" -gt 0 ]; then
  echo "mutants: survivors:"
  sed 's/^/  /' "$out/missed.txt"
fi
# cargo-mutants exits 2 when mutants survive; that is the score, not a failure of the script.
[ "$status" -eq 0 ] || [ "$status" -eq 2 ] || exit "$status"
