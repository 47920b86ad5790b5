#!/usr/bin/env bash
# Peak RSS (the kernel's accounting, /usr/bin/time -v) of `amray render` over one output
# against a three-output series of the same size: a series keeps one output's bricks
# resident at a time, so the two should differ by little more than the series' metadata.
# Usage: bash bench/series_memory.sh [PRESET] (default data3); needs target/release/amray.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-data3}
amray=target/release/amray
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for s in 1 2 3; do "$amray" convert --synth "$preset" --seed "$s" -o "$dir/d$s.plt" >/dev/null; done
for set in "d1.plt" "d1.plt d2.plt d3.plt"; do
  paths=$(for p in $set; do printf '%s ' "$dir/$p"; done)
  # shellcheck disable=SC2086
  /usr/bin/time -v "$amray" render $paths --width 64 -o "$dir/out.png" >/dev/null 2>"$dir/time.txt"
  rss=$(awk -F: '/Maximum resident/ {gsub(/ /, "", $2); print $2}' "$dir/time.txt")
  echo "$preset outputs [$set]: peak RSS $rss kB"
done
