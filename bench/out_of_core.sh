#!/usr/bin/env bash
# Out-of-core rendering (issue 18 §1): data4 written to disk as a plotfile with patches of
# at most 32³ cells, rendered in core and under memory budgets; each run is its own process
# under /usr/bin/time -v (peak RSS from the kernel). Writes bench/out_of_core.md.
# Usage: bash bench/out_of_core.sh [WORKDIR]   (needs target/release/amray built)
set -euo pipefail
cd "$(dirname "$0")/.."
amray=target/release/amray
work=${1:-/tmp/amray-out-of-core}
mkdir -p "$work"
data=$work/data4-32.plt
[ -d "$data" ] || $amray convert --synth data4 --max-grid-size 32 -o "$data" >/dev/null
run() { # name tf budget
  local name=$1 tf=$2 budget=$3 extra=()
  [ "$budget" != none ] && extra=(--memory-budget "$budget")
  /usr/bin/time -v $amray render "$data" --field density --tf "$tf" --width 760 --height 700 \
    -o "$work/$name.npy" "${extra[@]}" > "$work/$name.log" 2>&1
  local frame rss wall read
  frame=$(grep -oE 'in [0-9.]+ s \(kD' "$work/$name.log" | grep -oE '[0-9.]+' | head -1)
  rss=$(grep 'Maximum resident' "$work/$name.log" | grep -oE '[0-9]+$')
  wall=$(grep 'Elapsed (wall' "$work/$name.log" | grep -oE '[0-9:.]+$')
  read=$(grep -oE 'read [0-9.]+ MiB before the frame, [0-9.]+ MiB by it; cache peak [0-9.]+ MiB' "$work/$name.log" || echo "-")
  echo "| $name | $tf | $budget | $frame | $wall | $((rss / 1024)) | $read |"
}
{
  echo "# Out-of-core rendering: data4 from disk under a memory budget"
  echo
  echo "\`bash bench/out_of_core.sh\` on $(hostname) ($(nproc) cores), $(date -u +%Y-%m-%d), commit $(git rev-parse --short HEAD)."
  echo "data4 (46,199 patches) written by \`amray convert --synth data4 --max-grid-size 32\`: 63,028"
  echo "patches; each of its three fields is 214 MiB as f32 on disk. 760×700, the default camera."
  echo "Each row is one process; peak RSS is the kernel's (\`/usr/bin/time -v\`)."
  echo
  echo "| run | tf | budget | frame s | process wall | peak RSS MiB | field data read (MiB) |"
  echo "|---|---|---|---:|---:|---:|---|"
  run colormap-in-core colormap none
  for b in 24MiB 48MiB 96MiB; do run colormap-$b colormap $b; done
  run physical-in-core physical none
  run physical-96MiB physical 96MiB
  echo
  for b in 24MiB 48MiB 96MiB; do
    cmp -s "$work/colormap-in-core.npy" "$work/colormap-$b.npy" && s=identical || s=DIFFERENT
    echo "- colormap, budget $b: image $s to the in-core one (\`cmp\` of the .npy files)"
  done
  cmp -s "$work/physical-in-core.npy" "$work/physical-96MiB.npy" && s=identical || s=DIFFERENT
  echo "- physical, budget 96MiB: image $s to the in-core one"
  rss_info=$(/usr/bin/time -v $amray info "$data" 2>&1 >/dev/null | grep 'Maximum resident' | grep -oE '[0-9]+$')
  echo "- \`amray info\` of the same plotfile (metadata, one patch at a time): peak RSS $((rss_info / 1024)) MiB"
} | tee bench/out_of_core.md
