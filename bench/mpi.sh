#!/usr/bin/env bash
# Reproduces the numbers of bench/mpi.md: `amray render` of data2 and data3 at 760x700
# (the x axis view, default colormap and termination) in one process and on N = 2 MPI
# ranks of one rayon thread each (this machine has 2 cores: both runs use both), each
# REPEAT times (default 3); prints each run's lines and a table of medians.
# Needs OpenMPI (apt-get install -y libopenmpi-dev openmpi-bin libclang-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p amray-cli --features mpi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
BIN=target/release/amray
REPEAT=${REPEAT:-3}
OUT=$(mktemp -d)
for preset in data2 data3; do
  args=(render --synth "$preset" --view x --width 760 --height 700)
  for i in $(seq "$REPEAT"); do
    /usr/bin/time -v "$BIN" "${args[@]}" -o "$OUT/one.npy" >"$OUT/one-$preset-$i.txt" 2>"$OUT/one-$preset-$i.time"
    # Each rank prints its own peak RSS (VmHWM) after compositing.
    RAYON_NUM_THREADS=1 timeout 600 mpirun --oversubscribe -np 2 \
      "$BIN" "${args[@]}" -o "$OUT/two.npy" >"$OUT/two-$preset-$i.txt"
  done
done
python3 - "$OUT" "$REPEAT" <<'PY'
import glob, re, statistics, sys
out, repeat = sys.argv[1], int(sys.argv[2])
med = statistics.median
def rss_kib(path):
    return int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(path).read()).group(1))
print("| preset | N | frame s | tile loop s (per rank) | composite s | sent / received B (per rank) | peak RSS MiB (per rank, VmHWM) | share of samples |")
print("|---|---|---|---|---|---|---|---|")
for preset in ("data2", "data3"):
    one = [open(f"{out}/one-{preset}-{i}.txt").read() for i in range(1, repeat + 1)]
    t1 = med(float(re.search(r" in ([0-9.]+) s \(kD-tree", t).group(1)) for t in one)
    r1 = med(rss_kib(f"{out}/one-{preset}-{i}.time") for i in range(1, repeat + 1)) / 1024
    print(f"| {preset} | 1 | {t1:.3f} | {t1:.3f} | - | - | {r1:.0f} | 1 |")
    runs = [open(f"{out}/two-{preset}-{i}.txt").read() for i in range(1, repeat + 1)]
    frame = med(float(re.search(r"on 2 ranks in ([0-9.]+) s", t).group(1)) for t in runs)
    rank = r"rank (\d): (\d+) blocks \((\d+) samples\), set-up [0-9.]+ s, frame [0-9.]+ s, tile loop ([0-9.]+) s, composite ([0-9.]+) s, sent (\d+) B, received (\d+) B, peak RSS ([0-9.]+) MiB"
    rows = [re.findall(rank, t) for t in runs]
    per = lambda k, f=float: [med(f(r[j][k]) for r in rows) for j in range(2)]
    samples = per(2, int)
    share = [s / sum(samples) for s in samples]
    fmt = lambda v, p: " / ".join(f"{x:.{p}f}" for x in v)
    print(f"| {preset} | 2 | {frame:.3f} | {fmt(per(3), 3)} | {max(per(4)):.3f} | "
          f"{per(5, int)[0]} / {per(6, int)[0]}, {per(5, int)[1]} / {per(6, int)[1]} | {fmt(per(7), 0)} | {fmt(share, 2)} |")
PY
echo "raw output in $OUT"
