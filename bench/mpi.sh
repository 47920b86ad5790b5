#!/usr/bin/env bash
# Reproduces the numbers of bench/mpi.md: frames of data2 and data3 at 760x700 (the x
# axis view, default colormap), with the default early termination (0.99) and without
# (1), in one process (`amray render`: its tile loop, bricks built before) and on N = 2
# MPI ranks of one rayon thread each (this machine has 2 cores: both runs use both;
# `amray movie` of 3 frames of one view, the last frame's figures: a share builds its
# bricks in its first frame), each REPEAT times (default 3); prints a table of medians.
# Needs OpenMPI (apt-get install -y libopenmpi-dev openmpi-bin libclang-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p amray-cli --features mpi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
BIN=target/release/amray
REPEAT=${REPEAT:-3}
OUT=$(mktemp -d)
for preset in data2 data3; do
  for term in 0.99 1; do
    args=(--synth "$preset" --view x --width 760 --height 700 --termination "$term")
    for i in $(seq "$REPEAT"); do
      /usr/bin/time -v "$BIN" render "${args[@]}" -o "$OUT/one.npy" \
        >"$OUT/one-$preset-$term-$i.txt" 2>"$OUT/one-$preset-$term-$i.time"
      # Each rank prints its own peak RSS (VmHWM) after compositing.
      rm -rf "$OUT/frames"
      RAYON_NUM_THREADS=1 timeout 600 mpirun --oversubscribe -np 2 "$BIN" movie "${args[@]}" \
        --frames 3 --orbit 0 -o "$OUT/frames" >"$OUT/two-$preset-$term-$i.txt"
    done
  done
done
python3 - "$OUT" "$REPEAT" <<'PY'
import re, statistics, sys
out, repeat = sys.argv[1], int(sys.argv[2])
med = statistics.median
runs = range(1, repeat + 1)
def rss_mib(path):
    kib = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(path).read()).group(1)
    return int(kib) / 1024
rank = (r"rank (\d): (\d+) blocks \((\d+) samples\), set-up [0-9.]+ s, frame ([0-9.]+) s, "
        r"tile loop ([0-9.]+) s \([0-9.]+ Msamples/s\), composite ([0-9.]+) s, sent (\d+) B, received (\d+) B, "
        r"data held ([0-9.]+) MiB \(read [0-9.]+ MiB\), peak RSS ([0-9.]+) MiB")
print("| preset | termination | N | frame s | tile loop s (rank 0 / 1) | composite s | "
      "sent / received MB (rank 0; rank 1) | samples share (rank 0 / 1) | data held MiB | peak RSS MiB |")
print("|---|---|---|---|---|---|---|---|---|---|")
for preset in ("data2", "data3"):
    for term in ("0.99", "1"):
        one = [open(f"{out}/one-{preset}-{term}-{i}.txt").read() for i in runs]
        t1 = med(float(re.search(r" in ([0-9.]+) s \(kD-tree", t).group(1)) for t in one)
        r1 = med(rss_mib(f"{out}/one-{preset}-{term}-{i}.time") for i in runs)
        print(f"| {preset} | {term} | 1 | {t1:.3f} | {t1:.3f} | - | - | 1 | - | {r1:.0f} |")
        two = [open(f"{out}/two-{preset}-{term}-{i}.txt").read() for i in runs]
        rows = [re.findall(rank, t) for t in two]
        per = lambda k, f=float: [med(f(r[j][k]) for r in rows) for j in range(2)]
        frame = max(per(3))
        samples = per(2, int)
        share = [s / sum(samples) for s in samples]
        sent, recv = per(6, int), per(7, int)
        two_f = lambda v, p: " / ".join(f"{x:.{p}f}" for x in v)
        print(f"| {preset} | {term} | 2 | {frame:.3f} | {two_f(per(4), 3)} | {max(per(5)):.3f} | "
              f"{sent[0] / 1e6:.1f} / {recv[0] / 1e6:.1f}; {sent[1] / 1e6:.1f} / {recv[1] / 1e6:.1f} | "
              f"{two_f(share, 2)} | {two_f(per(8), 1)} | {two_f(per(9), 0)} |")
PY
echo "raw output in $OUT"
