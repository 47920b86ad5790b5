#!/usr/bin/env python3
"""amray next to yt on the same plotfile (issue 15, section 4).

Run as `python3 bench/yt_compare.py [--preset data2] [--amray target/release/amray]`.

1. Makes its own virtual environment (default bench/.venv-yt, git-ignored) with yt and
   matplotlib pinned, and runs itself again inside it (numpy and yt come from there).
2. Writes the preset as an AMReX plotfile with `amray convert --synth PRESET`.
3. Times the whole process (start, load, render, save; wall and CPU time of the child)
   of `amray render` and of a yt volume rendering of the same plotfile at the same size,
   alternating the two so that both see the same load, and takes the medians.
4. Compares `amray render --tf projection --view z` (.npy) with yt's `ds.proj("density",
   "z")` made into a fixed-resolution buffer over the domain on the same pixels.
5. Writes bench/results/yt-<hostname>.json (presets run earlier on this host are kept)
   and bench/yt.md from it.

Each child process gets a timeout: a yt render that runs past it is recorded as such.
"""

import argparse
import json
import os
import platform
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
# The versions this script was written and measured with; a venv that has them is reused.
PINS = ["yt==4.4.3", "matplotlib==3.11.2"]
WIDTH, HEIGHT = 760, 700
# amray's default camera is `Camera::overview`, the bench view (amray::render::bench_view).
FOV_Y = 40.0
OVERVIEW_DIR = (1.0, 0.8, 0.6)


# ---------------------------------------------------------------- the environment


def venv_python(venv):
    return Path(venv) / "bin" / "python"


def venv_ready(venv):
    py = venv_python(venv)
    if not py.exists():
        return False
    check = "import yt, matplotlib, numpy; print(yt.__version__, matplotlib.__version__)"
    got = subprocess.run([py, "-c", check], capture_output=True, text=True)
    want = " ".join(p.split("==")[1] for p in PINS)
    return got.returncode == 0 and got.stdout.strip() == want


def ensure_venv(venv):
    """Create the venv and install the pins unless a previous run did."""
    if venv_ready(venv):
        return
    print(f"setting up {venv} ({', '.join(PINS)}); this takes a few minutes", flush=True)
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = [str(venv_python(venv)), "-m", "pip", "install", "--quiet"]
    subprocess.run(pip + ["--upgrade", "pip"], check=True)
    subprocess.run(pip + PINS, check=True)
    if not venv_ready(venv):
        sys.exit(f"{venv}: yt or matplotlib still not importable after pip install")


# ---------------------------------------------------------------- timing children


def shown(cmd, work):
    """A command as the page shows it: the work folder as $WORK, paths from the repo."""
    text = " ".join(map(str, cmd))
    return text.replace(str(work), "$WORK").replace(str(REPO) + "/", "")


def run_timed(cmd, timeout, log):
    """Run `cmd`; its wall time and the CPU time (user + sys) of it and its children.

    Returns a dict with `wall_s`, `cpu_s`, `rc`, or `timed_out` when it ran past
    `timeout` seconds (it is killed then). Its output goes to `log`.
    """
    cmd = [str(c) for c in cmd]
    with open(log, "ab") as out:
        out.write(("$ " + " ".join(cmd) + "\n").encode())
        out.flush()
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)
        deadline = start + timeout
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() > deadline:
                proc.kill()
                os.wait4(proc.pid, 0)
                proc.returncode = -9  # reaped here; Popen must not wait again
                return {"timed_out": True, "wall_s": timeout}
            time.sleep(0.02)
        wall = time.perf_counter() - start
    rc = os.waitstatus_to_exitcode(status)
    proc.returncode = rc
    return {"wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime, "rc": rc}


def check_ok(result, what, log):
    """False when `what` timed out (yt's renders may: the caller records it); exits when
    it failed."""
    if result.get("timed_out"):
        return False
    if result["rc"] != 0:
        sys.exit(f"{what} failed with exit status {result['rc']}; see {log}")
    return True


def must_finish(result, what, log):
    """amray's steps have no fallback: a timeout ends the comparison with a message."""
    if not check_ok(result, what, log):
        sys.exit(f"{what} timed out; see {log} (raise --timeout)")


def write_atomically(path, text):
    """Write `text` to `path` through a temporary file and a rename, so that an
    interrupted run leaves the old file or the new one, never half of one."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def summarise(runs):
    ok = [r for r in runs if not r.get("timed_out")]
    summary = {"runs": runs, "timed_out": len(ok) < len(runs)}
    if ok:
        summary["median_wall_s"] = statistics.median(r["wall_s"] for r in ok)
        summary["median_cpu_s"] = statistics.median(r["cpu_s"] for r in ok)
    return summary


# ---------------------------------------------------------------- yt children


def yt_render(plotfile, png, width, height):
    """The yt side of the timing: load, volume-render and save, as a user would."""
    import numpy as np
    import yt

    yt.set_log_level(40)
    t0 = time.perf_counter()
    ds = yt.load(plotfile)
    field = ("gas", "density")
    sc = yt.create_scene(ds, field, lens_type="perspective")
    source = sc[0]
    source.set_log(True)
    lo, hi = (float(v) for v in ds.all_data().quantities.extrema(field))
    llo, lhi = np.log10(lo), np.log10(hi)
    # amray's default colormap TF with --log: inferno over log10 of the field's range,
    # opacity rising linearly from 0 at the minimum to 1 at the maximum.
    tf = yt.ColorTransferFunction((llo, lhi))
    tf.map_to_colormap(llo, lhi, colormap="inferno", scale_func=linear_ramp)
    source.tfh.tf = tf
    source.tfh.bounds = (lo, hi)
    cam = sc.camera
    cam.resolution = (width, height)
    # amray's Camera::overview: look at the centre from the direction (1, 0.8, 0.6), far
    # enough that the bounding sphere fills the 40° vertical field of view; up is +z.
    left, right = ds.domain_left_edge.d, ds.domain_right_edge.d
    centre = 0.5 * (left + right)
    direction = np.array(OVERVIEW_DIR) / np.linalg.norm(OVERVIEW_DIR)
    radius = 0.5 * np.linalg.norm(right - left)
    distance = radius / np.sin(np.radians(0.5 * FOV_Y))
    cam.set_position(ds.arr(centre + distance * direction, "code_length"), [0, 0, 1])
    cam.focus = ds.arr(centre, "code_length")
    # yt's perspective lens: a ray's direction is east*w0*px + north*w1*py + normal*w2,
    # px, py in [-1/2, 1/2], so tan(fov_y / 2) = (w1 / 2) / w2; w1 = w0 * height / width.
    depth = 1.0
    tall = 2.0 * depth * np.tan(np.radians(0.5 * FOV_Y))
    cam.width = ds.arr([tall * width / height, tall, depth], "code_length")
    t1 = time.perf_counter()
    sc.render()
    t2 = time.perf_counter()
    sc.save(png, sigma_clip=4, render=False)
    t3 = time.perf_counter()
    phases = {"load_setup_s": t1 - t0, "render_s": t2 - t1, "save_s": t3 - t2}
    print("phases " + json.dumps(phases))


def linear_ramp(vals, minval, maxval):
    return (vals - minval) / (maxval - minval)


def yt_project(plotfile, npy, resolution):
    """`ds.proj("density", "z")` on a resolution² buffer over the whole domain."""
    import numpy as np
    import yt

    yt.set_log_level(40)
    ds = yt.load(plotfile)
    field = ("gas", "density")
    proj = ds.proj(field, "z")
    width = ds.domain_width[0]
    frb = proj.to_frb(width, (resolution, resolution), center=ds.domain_center)
    image = frb[field]
    np.save(npy, np.asarray(image, dtype=np.float64))
    info = {
        "units": str(image.units),
        "length_unit": str(ds.length_unit),
        "field_units": str(ds.all_data()[field].units),
        "antialias": bool(frb.antialias),
    }
    write_atomically(str(npy) + ".json", json.dumps(info))


# ---------------------------------------------------------------- the comparison


def compare_projection(amray_npy, yt_npy):
    """Pixel by pixel: max and RMS of (amray - yt) / max(yt)."""
    import numpy as np

    a = np.load(amray_npy).astype(np.float64)
    channels_equal = bool((a[..., 0] == a[..., 1]).all() and (a[..., 0] == a[..., 2]).all())
    # amray's row 0 is the top of the image; yt's buffer has row 0 at the lowest y.
    a = a[::-1, :, 0]
    y = np.load(yt_npy)
    if a.shape != y.shape:
        sys.exit(f"{amray_npy} is {a.shape}, {yt_npy} is {y.shape}")
    scale = float(y.max())
    d = (a - y) / scale
    rel = np.abs(a - y) / np.maximum(np.abs(y), 1e-300)
    return {
        "pixels": list(y.shape),
        "max_rel_diff": float(np.abs(d).max()),
        "rms_rel_diff": float(np.sqrt(np.mean(d * d))),
        "median_pixel_rel_diff": float(np.median(rel)),
        "frac_pixels_within_1e-5": float(np.mean(rel < 1e-5)),
        "sum_ratio": float(a.sum() / y.sum()),
        "amray_max": float(a.max()),
        "yt_max": scale,
        "amray_channels_equal": channels_equal,
    }


def finest_cells(plotfile):
    """Cells per side of the finest level, from the plotfile's Header (its domain boxes)."""
    lines = (Path(plotfile) / "Header").read_text().splitlines()
    nfields = int(lines[1])
    finest = int(lines[4 + nfields])
    boxes = lines[8 + nfields].replace("(", " ").replace(")", " ").replace(",", " ")
    numbers = [int(v) for v in boxes.split()]
    # Each box is lo(3) hi(3) type(3); the last one is the finest level's domain.
    box = numbers[9 * finest : 9 * finest + 9]
    return box[3] - box[0] + 1


# ---------------------------------------------------------------- the Markdown page


def fmt(v, spec=".2f"):
    return "—" if v is None else format(v, spec)


def write_markdown(record, json_path, md_path):
    """bench/yt.md from the host's record: every preset it holds."""
    m, v = record["machine"], record["versions"]
    presets = record["presets"]
    link = os.path.relpath(json_path, md_path.parent)
    lines = [
        "# amray next to yt",
        "",
        "Written by `bench/yt_compare.py` from "
        f"[{link}]({link}); rerun it rather "
        "than editing this page.",
        "",
        f"Machine: {m['host']}, {m['cpu']}, {m['cores']} cores, {m['os']}. yt {v['yt']}, "
        f"matplotlib {v['matplotlib']}, numpy {v['numpy']}, Python {v['python']}; amray "
        f"commit {v['amray_commit']} (release build). Last command: `{record['command']}`.",
        "",
        "## Whole process: load, render 760×700, save",
        "",
        "Wall time of each command, and its CPU time (user + system of the process and its "
        "children), median of the rounds; the two commands alternate within each round, so "
        "both see the same load on a shared host. Both may use every core: amray through "
        "rayon, yt through OpenMP (the yt wheel links libgomp, and its lens leaves the "
        "thread count at OpenMP's default). Where the load average exceeds the core count, "
        "wall times stretch with the load and the CPU times are the steadier measure.",
        "",
        "| preset | amray wall s | yt wall s | yt / amray (wall) | amray CPU s | yt CPU s "
        "| yt / amray (CPU) | yt: load+setup / render / save s | load avg |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |",
    ]
    for name, p in sorted(presets.items()):
        t = p["timing"]
        a, y = t["amray"], t["yt"]
        phases = [r["phases"] for r in y["runs"] if r.get("phases")]
        ph = "—"
        if phases:
            ph = " / ".join(fmt(statistics.median(q[k] for q in phases), ".1f")
                            for k in ("load_setup_s", "render_s", "save_s"))
        yt_wall = fmt(y.get("median_wall_s"))
        if y["timed_out"] and "median_wall_s" not in y:
            yt_wall = f"> {max(r['wall_s'] for r in y['runs']):.0f} (timed out)"
        elif y["timed_out"]:
            yt_wall += " (a run timed out)"
        load = f"{fmt(p['load_average_start'], '.1f')} → {fmt(p['load_average_end'], '.1f')}"
        ratio = fmt(t.get("yt_over_amray_wall"), ".1f")
        if "median_wall_s" not in y and y["runs"]:
            ratio = f"> {max(r['wall_s'] for r in y['runs']) / a['median_wall_s']:.0f}"
        lines.append(
            f"| {name} | {fmt(a.get('median_wall_s'))} | {yt_wall} "
            f"| {ratio} | {fmt(a.get('median_cpu_s'))} "
            f"| {fmt(y.get('median_cpu_s'))} | {fmt(t.get('yt_over_amray_cpu'), '.1f')} "
            f"| {ph} | {load} |")
    any_t = next(iter(presets.values()))["timing"]
    lines += [
        "",
        f"amray: `{any_t['amray_command']}` (`$WORK/PRESET.plt` from "
        "`amray convert --synth PRESET -o $WORK/PRESET.plt`).",
        f"yt: `{any_t['yt_command']}`, i.e. `yt.load`, `yt.create_scene(ds, ('gas', "
        "'density'), lens_type='perspective')`, `sc.render()`, `sc.save(png, sigma_clip=4, "
        "render=False)`.",
        "",
        "What is matched:",
        "- **Camera.** amray's default camera is the bench view (`amray::render::bench_view`,"
        " `Camera::overview`): perspective, 40° vertical field of view, looking at the "
        "domain's centre from the direction (1, 0.8, 0.6), far enough that the bounding "
        "sphere fills the view, up +z. yt's default lens is orthographic; the script uses "
        "yt's perspective lens with the same position, focus and north vector, and a camera "
        "width (w0, w1, w2) with w1 / w2 = 2 tan 20° and w0 / w1 = 760 / 700, which is how "
        "yt's `PerspectiveLens` sets the opening angle. The framing agrees to a few pixels "
        "(yt's rays span pixel centre to pixel centre, not the image edges).",
        "- **Transfer function.** amray `--tf colormap --cmap inferno --log`: inferno over "
        "log10 density from the field's minimum to maximum, opacity rising linearly from 0 "
        "to 1 over that range (`opacity_scale` 10: a domain-wide slab at opacity 1 has "
        "optical depth 10), trilinear samples every half cell, early termination at 99%. yt:"
        " `ColorTransferFunction` over the same log range, `map_to_colormap` with inferno "
        "and a linear alpha ramp. The two integrate differently (yt's alpha per sample is "
        "not amray's extinction per length, and yt has no early termination), so the "
        "images are alike in geometry and colour, not in brightness: this is a speed "
        "comparison of the same task, not of the same image.",
        "",
        "## Projection: amray `--tf projection --view z` against `ds.proj(\"density\", \"z\")`",
        "",
        "yt's projection made into a buffer over the whole domain, `proj.to_frb(width, "
        "(n, n))` (yt's default, area-weighted pixels: each pixel is the mean of the "
        "projected cells over its area), against amray's orthographic axis view of the same "
        "n × n pixels (`.npy`, rows flipped: amray's row 0 is the top). Differences are "
        "relative to the yt image's maximum: max |a − y| / max y and RMS over all pixels; "
        "\"within 1e-5\" is the share of pixels whose own relative difference is below "
        "1e-5; \"sum\" the ratio of the image totals.",
        "",
        "| preset | pixels | amray interp | max rel diff | RMS rel diff | within 1e-5 | sum "
        "a / y | max: amray / yt |",
        "| --- | ---: | --- | ---: | ---: | ---: | ---: | --- |",
    ]
    units = None
    for name, p in sorted(presets.items()):
        for e in p["projection"]:
            n = e["resolution"]
            if e.get("yt_timed_out"):
                lines.append(f"| {name} | {n}² | — | yt timed out | | | | |")
                continue
            units = e["yt"]
            for interp in ("nearest", "trilinear"):
                c = e[interp]
                lines.append(
                    f"| {name} | {n}² | {interp} | {c['max_rel_diff']:.2e} "
                    f"| {c['rms_rel_diff']:.2e} | {100 * c['frac_pixels_within_1e-5']:.1f}% "
                    f"| {c['sum_ratio']:.5f} | {c['amray_max']:.4g} / {c['yt_max']:.4g} |")
    lines += [
        "",
        "Units. yt reads the plotfile's lengths as code lengths of "
        f"{units['length_unit'] if units else '1 cm'} (an AMReX plotfile carries no units; "
        "this is yt's default for the frontend) and its `density` as "
        f"{units['field_units'] if units else 'g/cm**3'}, so its projection is a column "
        f"density in {units['units'] if units else 'g/cm**2'}. amray's projection "
        "(docs/design.md §5: emission equal to the field, no absorption) is the line "
        "integral of the field in the plotfile's own units times the plotfile's length "
        "unit; with yt's 1 cm code length the two are the same numbers, which the sums "
        "confirm. Neither is rescaled here.",
        "",
        "Where they differ. At n equal to the finest level's cells per side (when that row "
        "is there) each pixel is one finest cell, so yt's area mean and amray's one ray "
        "through the pixel centre see the same cells: what is left is float32 "
        "accumulation in amray (yt accumulates in float64) and, for trilinear, the "
        "reconstruction. At 760² a pixel covers several fine cells near the refined "
        "centre and straddles cell faces elsewhere (760 is not a multiple of the root "
        "grid), so a point sample and an area mean differ by the field's variation inside "
        "the pixel: the largest differences sit at the density peak.",
        "",
    ]
    write_atomically(md_path, "\n".join(lines))


# ---------------------------------------------------------------- the run


def amray_commit():
    def git(*a):
        return subprocess.run(["git", *a], cwd=REPO, capture_output=True, text=True).stdout

    commit = git("rev-parse", "--short", "HEAD").strip()
    dirty = git("status", "--porcelain", "--untracked-files=no").strip()
    return commit + ("-dirty" if dirty else "")


def machine():
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"host": socket.gethostname(), "cpu": cpu or platform.processor(),
            "cores": os.cpu_count(), "os": platform.platform()}


def load_average():
    try:
        return os.getloadavg()[0]
    except OSError:
        return None


def run_preset(args, work, log):
    amray = str(Path(args.amray).resolve())
    me = [sys.executable, str(Path(__file__).resolve())]
    plotfile = work / f"{args.preset}.plt"
    made = run_timed([amray, "convert", "--synth", args.preset, "-o", plotfile],
                     args.timeout, log)
    must_finish(made, "amray convert", log)
    result = {"load_average_start": load_average()}

    # Timing: amray and yt alternate, so that both see the same load on this shared host.
    amray_cmd = [amray, "render", plotfile, "-o", work / "amray.png", "--tf", "colormap",
                 "--cmap", "inferno", "--log", "--width", WIDTH, "--height", HEIGHT]
    yt_cmd = me + ["--yt-render", plotfile, work / "yt.png"]
    amray_runs, yt_runs = [], []
    for i in range(args.runs):
        print(f"{args.preset}: timing round {i + 1}/{args.runs}", flush=True)
        r = run_timed(amray_cmd, args.timeout, log)
        must_finish(r, "amray render", log)
        amray_runs.append(r)
        if yt_runs and yt_runs[-1].get("timed_out"):
            continue  # one yt timeout is enough to say so
        r = run_timed(yt_cmd, args.timeout, log)
        if check_ok(r, "yt render", log):
            r["phases"] = last_phases(log)
        yt_runs.append(r)
    amray_t, yt_t = summarise(amray_runs), summarise(yt_runs)
    timing = {"amray": amray_t, "yt": yt_t, "width": WIDTH, "height": HEIGHT,
              "amray_command": shown(amray_cmd, work), "yt_command": shown(yt_cmd, work)}
    if "median_wall_s" in yt_t:
        timing["yt_over_amray_wall"] = yt_t["median_wall_s"] / amray_t["median_wall_s"]
        timing["yt_over_amray_cpu"] = yt_t["median_cpu_s"] / amray_t["median_cpu_s"]
    result["timing"] = timing

    # Projection: at the render's width, and where it is affordable at the finest level's
    # resolution, where every pixel is one finest cell (yt's area-weighted pixels and
    # amray's one ray per pixel centre then see the same cells).
    resolutions = [WIDTH]
    fine = finest_cells(plotfile)
    if fine <= args.max_aligned and fine != WIDTH:
        resolutions.append(fine)
    projections = []
    for n in resolutions:
        print(f"{args.preset}: projection at {n}²", flush=True)
        yt_npy = work / f"yt_proj_{n}.npy"
        y = run_timed(me + ["--yt-proj", plotfile, yt_npy, str(n)], args.timeout, log)
        if not check_ok(y, "yt projection", log):
            projections.append({"resolution": n, "yt_timed_out": True})
            continue
        entry = {"resolution": n, "yt_wall_s": y["wall_s"],
                 "yt": json.loads(Path(str(yt_npy) + ".json").read_text())}
        for interp in ("nearest", "trilinear"):
            npy = work / f"amray_proj_{n}_{interp}.npy"
            cmd = [amray, "render", plotfile, "-o", npy, "--tf", "projection", "--view", "z",
                   "--width", n, "--interp", interp]
            a = run_timed(cmd, args.timeout, log)
            must_finish(a, "amray projection", log)
            entry[interp] = compare_projection(npy, yt_npy)
            entry[interp]["amray_wall_s"] = a["wall_s"]
            entry[interp]["amray_command"] = shown(cmd, work)
        projections.append(entry)
    result["projection"] = projections
    result["load_average_end"] = load_average()
    return result


def last_phases(log):
    for line in reversed(Path(log).read_text().splitlines()):
        if line.startswith("phases "):
            return json.loads(line[len("phases "):])
    return None


def versions():
    import matplotlib
    import numpy
    import yt

    return {"yt": yt.__version__, "matplotlib": matplotlib.__version__,
            "numpy": numpy.__version__, "python": platform.python_version(),
            "amray_commit": amray_commit()}


def main(args):
    out = Path(args.results) / f"yt-{socket.gethostname()}.json"
    if args.report_only:
        write_markdown(json.loads(out.read_text()), out, Path(args.markdown))
        print(f"wrote {args.markdown} from {out}")
        return
    work = Path(tempfile.mkdtemp(prefix=f"yt-compare-{args.preset}-"))
    log = work / "log.txt"
    print(f"working in {work} (child output in {log})", flush=True)
    preset = run_preset(args, work, log)
    record = json.loads(out.read_text()) if out.exists() else {"presets": {}}
    record.update(machine=machine(), versions=versions(), command=args.command)
    # Each preset keeps the versions and command it ran with; the page shows the latest.
    preset.update(versions=record["versions"], command=args.command)
    record["presets"][args.preset] = preset
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(out, json.dumps(record, indent=1) + "\n")
    print(f"wrote {out}")
    write_markdown(record, out, Path(args.markdown))
    print(f"wrote {args.markdown}")
    if args.keep:
        print(f"kept {work}")
    else:
        shutil.rmtree(work)  # the 4096² buffers alone are some 350 MB


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", default="data2", choices=["data1", "data2", "data3"],
                   help="synthetic dataset written as the plotfile (default data2)")
    p.add_argument("--amray", default=str(REPO / "target/release/amray"),
                   help="the amray binary (default target/release/amray)")
    p.add_argument("--venv", default=str(BENCH / ".venv-yt"),
                   help="virtual environment for yt, made when missing")
    p.add_argument("--runs", type=int, default=3, help="timing rounds (median)")
    p.add_argument("--timeout", type=float, default=900, help="seconds per child process")
    p.add_argument("--max-aligned", type=int, default=4096,
                   help="largest finest-level resolution to compare the projection at")
    p.add_argument("--results", default=str(BENCH / "results"),
                   help="folder of yt-<hostname>.json")
    p.add_argument("--markdown", default=str(BENCH / "yt.md"), help="page written")
    p.add_argument("--keep", action="store_true",
                   help="keep the work folder (plotfile, images, projections, log)")
    p.add_argument("--report-only", action="store_true",
                   help="only rewrite the Markdown page from this host's JSON")
    p.add_argument("--in-venv", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--command", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.runs < 1:
        p.error(f"--runs must be at least 1, got {args.runs}")
    if not (args.timeout > 0 and args.timeout < float("inf")):
        p.error(f"--timeout must be a positive number of seconds, got {args.timeout}")
    if args.command is None:
        args.command = " ".join(["python3 bench/yt_compare.py", *argv])
    return args


if __name__ == "__main__":
    argv = sys.argv[1:]
    if argv[:1] == ["--yt-render"]:
        yt_render(argv[1], argv[2], WIDTH, HEIGHT)
    elif argv[:1] == ["--yt-proj"]:
        yt_project(argv[1], argv[2], int(argv[3]))
    else:
        args = parse(argv)
        if not args.in_venv:
            ensure_venv(args.venv)
            py = str(venv_python(args.venv))
            os.execv(py, [py, __file__, *argv, "--in-venv", "--command", args.command])
        main(args)
