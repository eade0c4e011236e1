#!/usr/bin/env bash
# Fuzzes the scene loader for a bounded time: `scripts/fuzz.sh [SECONDS]` (default 60).
#
# The target, fuzz/fuzz_targets/scene_load.rs, feeds arbitrary bytes to `scene::load_str` and
# `Params::from_scene` and fails on a panic or a refusal that is not one `file:LINE:COL:`
# line. The seed corpus is the shipped scenes (experiments/*.toml), copied into
# fuzz/corpus/scene_load/ (not committed: fuzz/.gitignore), where libFuzzer also keeps what it
# finds, so a second run starts where the first stopped. Needs the nightly toolchain
# (`rustup toolchain install nightly`); installs cargo-fuzz if it is missing. Not run by
# .ci/run.
#
# Exit status: 0 if nothing was found in the time, non-zero on a crash, a timeout of one
# input (more than FUZZ_TIMEOUT seconds, default 10) or running out of memory (more than
# FUZZ_RSS_MB, default 2048); the input is then in fuzz/artifacts/scene_load/ and the
# command that replays it is printed. CARGO_TARGET_DIR is honoured (default fuzz/target).
set -euo pipefail
cd "$(dirname "$0")/.."

secs="${1:-60}"
target=scene_load
if ! [[ "$secs" =~ ^[0-9]+$ ]] || [ "$secs" -eq 0 ]; then
    echo "usage: scripts/fuzz.sh [SECONDS]  (a whole number of seconds, at least 1)" >&2
    exit 2
fi
if ! rustup run nightly rustc --version >/dev/null 2>&1; then
    echo "fuzz.sh: the nightly toolchain is needed: rustup toolchain install nightly" >&2
    exit 2
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "fuzz.sh: installing cargo-fuzz" >&2
    cargo install cargo-fuzz --locked
fi

corpus="fuzz/corpus/$target"
mkdir -p "$corpus" "fuzz/artifacts/$target"
for f in experiments/*.toml; do
    cp -f "$f" "$corpus/seed-$(basename "$f")"
done

echo "fuzz.sh: $target for ${secs} s from $(ls "$corpus" | wc -l) inputs" >&2
status=0
cargo +nightly fuzz run "$target" "$corpus" -- \
    -max_total_time="$secs" \
    -timeout="${FUZZ_TIMEOUT:-10}" \
    -rss_limit_mb="${FUZZ_RSS_MB:-2048}" \
    -max_len=16384 \
    -print_final_stats=1 || status=$?
if [ "$status" -ne 0 ]; then
    echo "fuzz.sh: $target failed (status $status); the input is in fuzz/artifacts/$target/:" >&2
    ls -t "fuzz/artifacts/$target" | head -5 >&2
    echo "replay it with: cargo +nightly fuzz run $target fuzz/artifacts/$target/<file>" >&2
fi
exit "$status"
