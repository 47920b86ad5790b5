#!/usr/bin/env python3
"""The Python module's speed (issue 17): measured here, never in tests.

Run with a Python that has amray (pip install ./crates/amray-py), yt and numpy:
`python bench/python_bench.py [--preset data2] [--rounds 5]`. It writes
bench/results/python-<hostname>.json and bench/python.md.

1. from_yt against yt's own field reads: a preset written as an AMReX plotfile
   (`amray convert`), loaded by yt afresh each round; yt reading one field of every grid
   (`g[field]` for each grid), against `amray.from_yt(ds, [field])` on another fresh
   load (which makes the same reads, then builds the hierarchy). The difference per grid
   is what from_yt adds.
2. A render through Python against the CLI for the same scene file: the whole process
   (`amray render --scene s.toml -o x.npy` against `python -c "amray.Scene.load(s).render()"`,
   both loading, building the kD-tree and bricks, rendering), and the frame alone (the
   time the CLI prints against `Scene.last_stats["seconds"]`, the same measure, of the
   first `render()` of a fresh Scene).

The two sides alternate within each round so that both see the same load on a shared
host; medians over the rounds, ratios taken within the run.
"""

import argparse
import json
import os
import platform
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
SCENE = """field = "density"

[data]
path = "{path}"

[image]
width = 760
height = 700

[camera]
position = {position}
look_at = {look_at}
up = [0.0, 0.0, 1.0]

[camera.lens]
kind = "perspective"
fov_y = 40.0

[transfer_function]
kind = "colormap"
colormap = "inferno"
scale = "log"
"""


def wall(cmd):
    t0 = time.perf_counter()
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    t = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed:\n{r.stdout}{r.stderr}")
    return t, r.stdout


def from_yt_round(plotfile, field):
    import yt

    import amray

    ds = yt.load(str(plotfile))
    grids = ds.index.grids
    t0 = time.perf_counter()
    for g in grids:
        g[field]
    yt_reads = time.perf_counter() - t0
    ds = yt.load(str(plotfile))
    ds.index.grids  # the index is built outside both timings
    t0 = time.perf_counter()
    amray.from_yt(ds, [field])
    ours = time.perf_counter() - t0
    return {"grids": len(grids), "yt_reads_s": yt_reads, "from_yt_s": ours}


CLI_FRAME = re.compile(r"of \S+ in ([0-9.]+) s \(kD-tree")


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", default="data2")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--amray", default=str(REPO / "target/release/amray"))
    args = p.parse_args(argv)
    import yt

    import amray

    yt.set_log_level(40)
    work = Path(tempfile.mkdtemp(prefix="amray-pybench-"))
    plotfile = work / f"{args.preset}.plt"
    wall([args.amray, "convert", "--synth", args.preset, "-o", plotfile])
    h = amray.load(plotfile)
    lo, hi = h.domain
    centre = [(a + b) / 2 for a, b in zip(lo, hi)]
    scene = work / "s.toml"
    position = amray.Scene(h).camera["position"]
    scene.write_text(SCENE.format(path=plotfile, position=position, look_at=centre))
    field = ("boxlib", "density")

    rows = []
    for i in range(args.rounds):
        print(f"round {i + 1}/{args.rounds}", flush=True)
        row = from_yt_round(plotfile, field)
        cli_wall, out = wall([args.amray, "render", "--scene", scene, "-o", work / "x.npy"])
        row["cli_process_s"] = cli_wall
        row["cli_frame_s"] = float(CLI_FRAME.search(out).group(1))
        code = f"import amray; amray.Scene.load({str(scene)!r}).render()"
        row["py_process_s"], _ = wall([sys.executable, "-c", code])
        s = amray.Scene.load(scene)
        t0 = time.perf_counter()
        s.render()
        row["py_call_s"] = time.perf_counter() - t0
        row["py_frame_s"] = s.last_stats["seconds"]
        rows.append(row)

    med = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
    grids = rows[0]["grids"]
    result = {
        "host": socket.gethostname(), "cores": os.cpu_count(),
        "python": platform.python_version(), "yt": yt.__version__,
        "preset": args.preset, "rounds": rows, "median": med,
        "from_yt_overhead_per_grid_us": 1e6 * (med["from_yt_s"] - med["yt_reads_s"]) / grids,
        "yt_read_per_grid_us": 1e6 * med["yt_reads_s"] / grids,
        "process_ratio_py_over_cli": med["py_process_s"] / med["cli_process_s"],
        "frame_ratio_py_over_cli": med["py_frame_s"] / med["cli_frame_s"],
        "load_average": os.getloadavg()[0],
        "command": "python bench/python_bench.py " + " ".join(argv),
    }
    out = BENCH / "results" / f"python-{socket.gethostname()}.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    write_markdown(result)
    print(json.dumps({k: v for k, v in result.items() if k != "rounds"}, indent=1))


def write_markdown(r):
    m = r["median"]
    text = f"""# The Python module's speed

Written by `bench/python_bench.py` from [results/python-{r['host']}.json](results/python-{r['host']}.json); rerun it rather than editing this page.

Machine: {r['host']}, {r['cores']} cores (shared; load average {r['load_average']:.1f} at the end). Python {r['python']}, yt {r['yt']}. Command: `{r['command']}`. Medians of {len(r['rounds'])} rounds; the two sides of each comparison alternate within a round.

## from_yt against yt's own field reads

The `{r['preset']}` preset as an AMReX plotfile ({r['rounds'][0]['grids']} grids), loaded by yt afresh each round; one field (`('boxlib', 'density')`) of every grid.

| | seconds | per grid |
| --- | ---: | ---: |
| yt: `g[field]` for every grid | {m['yt_reads_s']:.3f} | {r['yt_read_per_grid_us']:.0f} µs |
| `amray.from_yt(ds, [field])` (the same reads, then the hierarchy) | {m['from_yt_s']:.3f} | {1e6 * m['from_yt_s'] / r['rounds'][0]['grids']:.0f} µs |
| from_yt's own share | {m['from_yt_s'] - m['yt_reads_s']:.3f} | {r['from_yt_overhead_per_grid_us']:.0f} µs |

from_yt holds yt's arrays as they are (no copy for float32/float64 in native byte order); the hierarchy's checks and the Python walk of the grids are its share.

## A render through Python against the CLI

The same scene file (760×700, the overview camera, inferno colormap on log density, the plotfile above), CPU backend.

| | CLI | Python | Python / CLI |
| --- | ---: | ---: | ---: |
| whole process (start, load, kD-tree, bricks, frame) | {m['cli_process_s']:.3f} s | {m['py_process_s']:.3f} s | {r['process_ratio_py_over_cli']:.3f} |
| the frame alone | {m['cli_frame_s']:.3f} s | {m['py_frame_s']:.3f} s | {r['frame_ratio_py_over_cli']:.3f} |

The frame times are the same measure on both sides: the one the CLI prints (`... in X s (kD-tree ...)`) and `Scene.last_stats["seconds"]` of the first `render()` of a fresh `Scene` (whose whole call, opening the plotfile and building the kD-tree and bricks included, took {m['py_call_s']:.3f} s). The whole-process Python figure includes the interpreter's start and `import amray` (numpy).
"""
    (BENCH / "python.md").write_text(text)


if __name__ == "__main__":
    main(sys.argv[1:])
