#!/usr/bin/env python3
"""Plots and tables from the JSON that scripts/bench.sh writes.

Reads RESULTS/relief.json (relief_bench), RESULTS/opencl.json (its OpenCL benchmarks, run in a
process of their own; optional), RESULTS/pcl.json (relief_bench_pcl; optional) and
RESULTS/machine.txt; writes PNG plots into PLOTS and, with --doc, replaces every block
<!-- bench:NAME --> ... <!-- /bench:NAME --> of that Markdown file with a freshly generated one.

Benchmark names (see bench/*.cpp), '/real_time' dropped:
  stage/<stage>/<backend>/<sensor>/threads:<n>        frame/<backend>/<sensor>/threads:<n>
  map_sweep/<stage>/<backend>/map:<m>/threads:<n>     point_sweep/<stage>/<backend>/points:<n>/threads:<n>
  reference/scan_copy/<sensor|points:n>/threads:<n>  reference/map_touch/map:<m>/threads:<n>
  pcl/frame/<sensor>/threads:1
"""
import argparse
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SENSORS = ["vlp16", "os1-64", "os1-64-2048", "os1-128"]
SENSOR_LABEL = {"vlp16": "VLP-16 (16x1800)", "os1-64": "OS1-64 (64x1024)",
                "os1-64-2048": "OS1-64 (64x2048)", "os1-128": "OS1-128 (128x1024)"}
STAGES = ["movement", "empty_scan", "measurement", "load", "ground", "cluster", "positive", "negative"]
FRAME_STAGES = ["mapping", "load", "ground", "cluster", "positive", "negative", "crossing"]
POINT_STAGES = {"measurement"}  # compared with copying the scan; the others with touching the map
DEFAULT_MAP = 20
UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}

# Targets of the benchmark issue.
FRAME_TARGET_MS = 1.5
PAPER_FRAME_MS = 22.2
MEASUREMENT_TARGET_PPS = 60e6
BANDWIDTH_TARGET_X = 5.0
OPENCL_TARGET_X = 1.5
PCL_TARGET_X = 10.0


def load(path):
    """Median (or single-run) entries by name, and skipped ones with their message."""
    if not os.path.exists(path):
        return {}, {}, {}
    with open(path) as f:
        data = json.load(f)
    medians, skipped, singles = {}, {}, {}
    for b in data.get("benchmarks", []):
        name = b.get("run_name", b["name"]).replace("/real_time", "")
        if b.get("error_occurred"):
            skipped[name] = b.get("error_message", "skipped")
            continue
        entry = dict(b)
        entry["ms"] = b["real_time"] * UNIT_MS[b.get("time_unit", "ns")]
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                medians[name] = entry
        else:
            singles.setdefault(name, entry)
    for name, entry in singles.items():  # runs without repetitions have no aggregates
        medians.setdefault(name, entry)
    return medians, skipped, data.get("context", {})


class Results:
    def __init__(self, results_dir):
        self.r, self.skipped, self.context = load(os.path.join(results_dir, "relief.json"))
        for extra in ("opencl.json", "pcl.json", "sim.json"):
            more, more_skipped, _ = load(os.path.join(results_dir, extra))
            self.r.update(more)
            self.skipped.update(more_skipped)
        self.machine = []
        path = os.path.join(results_dir, "machine.txt")
        if os.path.exists(path):
            with open(path) as f:
                self.machine = [line.rstrip() for line in f if line.strip()]

    def get(self, name):
        return self.r.get(name)

    def ms(self, name):
        e = self.r.get(name)
        return e["ms"] if e else None

    def backends(self):
        position = {"frame": 1, "stage": 2, "map_sweep": 2, "point_sweep": 2}
        found = {n.split("/")[position[n.split("/")[0]]] for n in self.r if n.split("/")[0] in position}
        return [b for b in ("cpu", "opencl") if b in found]

    def opencl_skip(self):
        for n, msg in self.skipped.items():
            if "/opencl/" in n:
                return msg
        return None

    def scan_ref(self, sensor, threads):
        return self.ms(f"reference/scan_copy/{sensor}/threads:{threads}")

    def map_ref(self, length, threads):
        return self.ms(f"reference/map_touch/map:{length}/threads:{threads}")

    def stage_ref(self, stage, sensor, threads, length=DEFAULT_MAP):
        if stage in POINT_STAGES:
            return self.scan_ref(sensor, threads)
        if stage == "frame":
            a, b = self.scan_ref(sensor, threads), self.map_ref(length, threads)
            return a + b if a and b else None
        return self.map_ref(length, threads)


# ---- formatting -------------------------------------------------------------------------------

def fmt_ms(v):
    if v is None:
        return "–"
    if v >= 100:
        return f"{v:.0f}"
    if v >= 10:
        return f"{v:.1f}"
    if v >= 1:
        return f"{v:.2f}"
    if v >= 0.01:
        return f"{v:.3f}"
    return f"{v:.4f}"


def fmt_rate(v):
    if v is None:
        return "–"
    for div, suffix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if v >= div:
            return f"{v / div:.3g} {suffix}"
    return f"{v:.3g}"


def fmt_x(v):
    return "–" if v is None else (f"{v:.1f}x" if v < 100 else f"{v:.0f}x")


def ratio(a, b):
    return a / b if a is not None and b else None


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


# ---- tables -----------------------------------------------------------------------------------

def machine_block(res):
    ctx = res.context
    lines = [f"- {line}" for line in res.machine]
    if ctx:
        caches = ", ".join(f"L{c['level']} {c['type'].lower()} {c['size'] // 1024} KiB" for c in ctx.get("caches", []))
        lines.append(f"- Google Benchmark context: {ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz"
                     + (f", caches {caches}" if caches else "") +
                     f"; libbenchmark itself reports a {ctx.get('library_build_type', '?')} build (Debian's "
                     "package; it only times, relief is built Release)")
    return "\n".join(lines) if lines else "(no machine information recorded)"


def frame_name(backend, sensor, threads):
    return f"frame/{backend}/{sensor}/threads:{threads}"


def frame_table(res):
    rows = []
    for backend in res.backends():
        for threads in (1, 2):
            for sensor in SENSORS:
                e = res.get(frame_name(backend, sensor, threads))
                if not e:
                    continue
                ref = res.stage_ref("frame", sensor, threads)
                rows.append([backend, threads, SENSOR_LABEL[sensor], f"{e.get('scan_points', 0):.0f}",
                             f"**{fmt_ms(e['ms'])}**"] + [fmt_ms(e.get(f"{s}_ms")) for s in FRAME_STAGES] +
                            [fmt_rate(e.get("points/s")), fmt_x(ratio(e["ms"], ref))])
    return table(["backend", "threads", "sensor", "points", "frame ms"] + [f"{s} ms" for s in FRAME_STAGES] +
                 ["points/s", "x bandwidth"], rows)


def stage_table(res, backend, threads):
    rows = []
    for stage in STAGES:
        row = [stage]
        for sensor in SENSORS:
            e = res.get(f"stage/{stage}/{backend}/{sensor}/threads:{threads}")
            if not e:
                row.append("–")
                continue
            rate = fmt_rate(e.get("points/s")) + " pts/s" if stage in POINT_STAGES else \
                fmt_rate(e.get("cells/s")) + " cells/s"
            row.append(f"{fmt_ms(e['ms'])} ms · {rate} · {fmt_x(ratio(e['ms'], res.stage_ref(stage, sensor, threads)))}")
        rows.append(row)
    return table(["stage"] + [SENSOR_LABEL[s] for s in SENSORS], rows)


def stage_tables(res):
    parts = []
    for backend in res.backends():
        for threads in (1, 2):
            if not any(n.startswith(f"stage/") and f"/{backend}/" in n and n.endswith(f"threads:{threads}")
                       for n in res.r):
                continue
            parts.append(f"**{backend}, {threads} thread{'s' if threads > 1 else ''}** "
                         "(median time · rate · time over the bandwidth reference)\n\n" +
                         stage_table(res, backend, threads))
    return "\n\n".join(parts) if parts else "(no stage results)"


def reference_table(res):
    rows = []
    for threads in (1, 2):
        for sensor in SENSORS:
            e = res.get(f"reference/scan_copy/{sensor}/threads:{threads}")
            if e:
                rows.append([f"copy scan, {SENSOR_LABEL[sensor]}", threads,
                             f"{e.get('scan_points', 0) * 16 / 1024:.0f} KiB", fmt_ms(e["ms"]),
                             fmt_rate(e.get("bytes_per_second")) + "B/s"])
        for length in (10, 20, 40, 60, 80, 100):
            e = res.get(f"reference/map_touch/map:{length}/threads:{threads}")
            if e:
                rows.append([f"touch map, {length} m", threads, f"{e.get('map_cells', 0) * 20 / 1024:.0f} KiB",
                             fmt_ms(e["ms"]), fmt_rate(e.get("bytes_per_second")) + "B/s"])
    return table(["reference", "threads", "bytes", "ms", "bandwidth"], rows)


def sim_table(res):
    rows = []
    for sensor in SENSORS:
        for threads in (1, 2):
            e = res.get(f"sim/scan/{sensor}/threads:{threads}")
            if e:
                rows.append([SENSOR_LABEL[sensor], threads, f"{e.get('rays', 0):,.0f}",
                             f"{e.get('scan_points', 0):,.0f}", fmt_ms(e["ms"]), fmt_rate(e.get("rays/s"))])
    return table(["sensor", "threads", "rays", "points", "ms per scan", "rays/s"], rows)


def point_sweep_table(res):
    rows = []
    for backend in res.backends():
        for threads in (1, 2):
            for shift in range(14, 21):
                n = 1 << shift
                m = res.get(f"point_sweep/measurement/{backend}/points:{n}/threads:{threads}")
                f = res.get(f"point_sweep/frame/{backend}/points:{n}/threads:{threads}")
                if not m and not f:
                    continue
                ref = res.ms(f"reference/scan_copy/points:{n}/threads:{threads}")
                map_ref = res.map_ref(DEFAULT_MAP, threads)
                rows.append([backend, threads, f"{n:,}", f"{m.get('points_used', 0):,.0f}" if m else "–",
                             fmt_ms(m["ms"]) if m else "–", fmt_rate(m.get("points/s")) if m else "–",
                             fmt_x(ratio(m["ms"], ref)) if m else "–",
                             fmt_ms(f["ms"]) if f else "–", fmt_rate(f.get("points/s")) if f else "–",
                             fmt_x(ratio(f["ms"], ref + map_ref if ref and map_ref else None)) if f else "–"])
    return table(["backend", "threads", "points", "in map", "measurement ms", "points/s", "x bandwidth",
                  "frame ms", "frame points/s", "frame x bandwidth"], rows)


MAP_STAGES = ["movement", "measurement", "load", "ground", "cluster", "negative", "frame"]


def map_sweep_table(res):
    rows = []
    for backend in res.backends():
        for threads in (1, 2):
            for length in (10, 20, 40, 60, 80, 100):
                row, found = [backend, threads, f"{length} m", f"{(length * 10) ** 2:,}"], False
                for stage in MAP_STAGES:
                    e = res.get(f"map_sweep/{stage}/{backend}/map:{length}/threads:{threads}")
                    found |= e is not None
                    row.append(fmt_ms(e["ms"]) if e else "–")
                ref = res.map_ref(length, threads)
                row.append(fmt_ms(ref))
                if found:
                    rows.append(row)
    return table(["backend", "threads", "map", "cells"] + [f"{s} ms" for s in MAP_STAGES] + ["touch map ms"], rows)


def pcl_table(res):
    rows = []
    for sensor in SENSORS:
        p = res.get(f"pcl/frame/{sensor}/threads:1")
        if not p:
            continue
        steps = " / ".join(fmt_ms(p.get(f"{s}_ms")) for s in PCL_STEPS)
        r1 = res.ms(frame_name("cpu", sensor, 1))
        r2 = res.ms(frame_name("cpu", sensor, 2))
        rows.append([SENSOR_LABEL[sensor], fmt_ms(p["ms"]), steps, fmt_ms(r1), fmt_x(ratio(p["ms"], r1)),
                     fmt_ms(r2), fmt_x(ratio(p["ms"], r2))])
    if not rows:
        return "(the PCL peer was not run: PCL not installed, see scripts/setup.sh --with-pcl)"
    return table(["sensor", "PCL ms", "crop / voxel / ransac / cluster / obb ms", "relief cpu 1 thread ms",
                  "PCL / relief", "relief cpu 2 threads ms", "PCL / relief"], rows)


def opencl_table(res):
    if "opencl" not in res.backends():
        msg = res.opencl_skip()
        return ("No OpenCL results in this run" + (f": every opencl benchmark was skipped with “{msg}”." if msg else
                                                   "."))
    rows = []
    for threads in (1, 2):
        for sensor in SENSORS:
            row = [threads, SENSOR_LABEL[sensor]]
            for stage in STAGES + ["frame"]:
                a = res.ms(frame_name("opencl", sensor, threads) if stage == "frame"
                           else f"stage/{stage}/opencl/{sensor}/threads:{threads}")
                b = res.ms(frame_name("cpu", sensor, threads) if stage == "frame"
                           else f"stage/{stage}/cpu/{sensor}/threads:{threads}")
                row.append(fmt_x(ratio(a, b)))
            rows.append(row)
    return table(["threads", "sensor"] + STAGES + ["frame"], rows)


def targets_table(res):
    rows = []
    best = None
    for threads in (1, 2):
        f = res.ms(frame_name("cpu", "os1-64", threads))
        if f is None:
            continue
        best = f if best is None else min(best, f)
        rows.append([f"whole frame, OS1-64 64x1024, default map, cpu, {threads} thread{'s' if threads > 1 else ''}",
                     f"<= {FRAME_TARGET_MS} ms (paper {PAPER_FRAME_MS} ms)", f"{fmt_ms(f)} ms",
                     "met" if f <= FRAME_TARGET_MS else f"missed by {f / FRAME_TARGET_MS:.1f}x",
                     f"{PAPER_FRAME_MS / f:.1f}x faster than the paper" if f <= PAPER_FRAME_MS
                     else f"{f / PAPER_FRAME_MS:.1f}x slower than the paper"])
    for threads in (1, 2):
        e = res.get(f"stage/measurement/cpu/os1-64/threads:{threads}")
        if not e:
            continue
        pps = e.get("points/s")
        rows.append([f"measurement update, OS1-64, cpu, {threads} thread{'s' if threads > 1 else ''}",
                     f">= {MEASUREMENT_TARGET_PPS / 1e6:.0f} M points/s", f"{fmt_rate(pps)} points/s",
                     "met" if pps >= MEASUREMENT_TARGET_PPS else f"missed by {MEASUREMENT_TARGET_PPS / pps:.1f}x", ""])
        x = ratio(e["ms"], res.scan_ref("os1-64", threads))
        if x is not None:
            rows.append([f"measurement update over copying the scan, {threads} thread{'s' if threads > 1 else ''}",
                         f"<= {BANDWIDTH_TARGET_X:.0f}x", fmt_x(x),
                         "met" if x <= BANDWIDTH_TARGET_X else f"missed by {x / BANDWIDTH_TARGET_X:.0f}x", ""])
    if "opencl" in res.backends():
        worst = []
        for stage in STAGES:
            a = res.ms(f"stage/{stage}/opencl/os1-64/threads:2")
            b = res.ms(f"stage/{stage}/cpu/os1-64/threads:2")
            if a and b:
                worst.append((a / b, stage))
        if worst:
            x, stage = max(worst)
            rows.append(["PoCL per stage over OpenMP, OS1-64, 2 threads", f"<= {OPENCL_TARGET_X}x every stage",
                         f"worst {fmt_x(x)} ({stage})", "met" if x <= OPENCL_TARGET_X else "missed", ""])
    else:
        rows.append(["PoCL per stage over OpenMP", f"<= {OPENCL_TARGET_X}x", "not measured",
                     "not measured: " + (res.opencl_skip() or "no opencl results"), ""])
    p = res.ms("pcl/frame/os1-64/threads:1")
    if p is not None:
        for threads in (1, 2):
            f = res.ms(frame_name("cpu", "os1-64", threads))
            if f:
                x = p / f
                rows.append([f"PCL pipeline over relief's frame, OS1-64, relief {threads} thread{'s' if threads > 1 else ''}",
                             f">= {PCL_TARGET_X:.0f}x", fmt_x(x),
                             "met" if x >= PCL_TARGET_X else f"missed by {PCL_TARGET_X / x:.1f}x", ""])
    else:
        rows.append(["PCL pipeline over relief's frame", f">= {PCL_TARGET_X:.0f}x", "not measured",
                     "not measured: PCL not installed", ""])
    return table(["target", "wanted", "measured (median)", "verdict", "note"], rows)


# ---- plots ------------------------------------------------------------------------------------

PCL_STEPS = ["crop", "voxel", "ransac", "cluster", "obb"]


def plot_frame(res, path):
    bars = []  # (label, entry, steps, prefix)
    for backend in res.backends():
        for threads in (1, 2):
            for sensor in SENSORS:
                e = res.get(frame_name(backend, sensor, threads))
                if e:
                    bars.append((f"{sensor}\n{backend} {threads}t", e, FRAME_STAGES, ""))
    for sensor in SENSORS:
        p = res.get(f"pcl/frame/{sensor}/threads:1")
        if p:
            bars.append((f"{sensor}\nPCL 1t", p, PCL_STEPS, "PCL "))
    if not bars:
        return False
    fig, ax = plt.subplots(figsize=(max(8, 0.75 * len(bars)), 5))
    keys = [s for s in FRAME_STAGES] + [f"PCL {s}" for s in PCL_STEPS]
    colors = {k: plt.cm.tab20.colors[i % 20] for i, k in enumerate(keys)}
    labelled = set()
    for x, (_, e, steps, prefix) in enumerate(bars):
        bottom = 0.0
        for s in steps:
            v = e.get(f"{s}_ms") or 0.0
            key = prefix + s
            ax.bar(x, v, bottom=bottom, color=colors[key], label=None if key in labelled else key)
            labelled.add(key)
            bottom += v
    ax.set_xticks(range(len(bars)))
    ax.set_xticklabels([b[0] for b in bars], fontsize=7)
    ax.set_ylabel("ms per frame (median)")
    ax.axhline(FRAME_TARGET_MS, color="k", ls="--", lw=0.8, label=f"target {FRAME_TARGET_MS} ms")
    ax.set_title("Time per frame by stage, backend and threads (complex scene, 20 m map at 0.1 m)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def plot_points(res, path):
    fig, ax = plt.subplots(figsize=(8, 5))
    drawn = False
    for backend in res.backends():
        for threads in (1, 2):
            for stage, style in (("measurement", "-o"), ("frame", "--s")):
                xs, ys = [], []
                for shift in range(14, 21):
                    e = res.get(f"point_sweep/{stage}/{backend}/points:{1 << shift}/threads:{threads}")
                    if e and e.get("points/s"):
                        xs.append(1 << shift)
                        ys.append(e["points/s"])
                if xs:
                    ax.plot(xs, ys, style, label=f"{stage}, {backend}, {threads} thread(s)")
                    drawn = True
    for threads in (1, 2):
        xs, ys = [], []
        for shift in range(14, 21):
            e = res.get(f"reference/scan_copy/points:{1 << shift}/threads:{threads}")
            if e and e.get("points/s"):
                xs.append(1 << shift)
                ys.append(e["points/s"] / BANDWIDTH_TARGET_X)
        if xs:
            ax.plot(xs, ys, ":", color="gray", label=f"copy of the scan / {BANDWIDTH_TARGET_X:.0f}, {threads} thread(s)")
    if not drawn:
        plt.close(fig)
        return False
    ax.axhline(MEASUREMENT_TARGET_PPS, color="k", ls="--", lw=0.8, label="target 60 M points/s")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("points per scan (merged OS1-128 scans, fixed pose)")
    ax.set_ylabel("points/s (median)")
    ax.set_title("Throughput vs point count (20 m map at 0.1 m)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def plot_map(res, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    drawn = False
    for ax, threads in zip(axes, (1, 2)):
        for backend in res.backends():
            for stage in MAP_STAGES:
                xs, ys = [], []
                for length in (10, 20, 40, 60, 80, 100):
                    e = res.get(f"map_sweep/{stage}/{backend}/map:{length}/threads:{threads}")
                    if e:
                        xs.append(length)
                        ys.append(e["ms"])
                if xs:
                    ax.plot(xs, ys, "-o" if backend == "cpu" else "--x", label=f"{stage} ({backend})",
                            lw=2 if stage == "frame" else 1)
                    drawn = True
        xs, ys = [], []
        for length in (10, 20, 40, 60, 80, 100):
            v = res.map_ref(length, threads)
            if v:
                xs.append(length)
                ys.append(v)
        if xs:
            ax.plot(xs, ys, ":", color="gray", label="touch map (reference)")
        ax.set_xlabel("map side (m), 0.1 m cells")
        ax.set_yscale("log")
        ax.set_title(f"{threads} thread{'s' if threads > 1 else ''}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("ms (median), OS1-64 drive")
    axes[1].legend(fontsize=7)
    fig.suptitle("Time vs map size")
    fig.tight_layout()
    if drawn:
        fig.savefig(path, dpi=110)
    plt.close(fig)
    return drawn


# ---- document ---------------------------------------------------------------------------------

def replace_blocks(doc_path, blocks):
    with open(doc_path) as f:
        text = f.read()
    missing = []
    for name, body in blocks.items():
        pattern = re.compile(rf"(<!-- bench:{name} -->\n).*?(<!-- /bench:{name} -->)", re.S)
        if not pattern.search(text):
            missing.append(name)
            continue
        text = pattern.sub(lambda m: m.group(1) + body.rstrip() + "\n" + m.group(2), text)
    with open(doc_path, "w") as f:
        f.write(text)
    if missing:
        print(f"plot_bench: {doc_path} has no block for: {', '.join(missing)}", file=sys.stderr)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", default="docs/bench", help="folder with relief.json, pcl.json, machine.txt")
    parser.add_argument("--plots", default="docs/bench", help="folder for the PNG plots")
    parser.add_argument("--doc", help="Markdown file whose bench blocks are regenerated")
    args = parser.parse_args()
    res = Results(args.results)
    if not res.r:
        sys.exit(f"plot_bench: no results in {args.results}/relief.json")
    os.makedirs(args.plots, exist_ok=True)
    plots = {"frame_by_stage.png": plot_frame, "throughput_vs_points.png": plot_points,
             "time_vs_map_size.png": plot_map}
    for name, fn in plots.items():
        if fn(res, os.path.join(args.plots, name)):
            print(f"plot_bench: wrote {os.path.join(args.plots, name)}")
    if args.doc:
        replace_blocks(args.doc, {
            "machine": machine_block(res),
            "targets": targets_table(res),
            "frame": frame_table(res),
            "stages": stage_tables(res),
            "reference": reference_table(res),
            "points": point_sweep_table(res),
            "map": map_sweep_table(res),
            "pcl": pcl_table(res),
            "opencl": opencl_table(res),
            "sim": sim_table(res),
        })
        print(f"plot_bench: regenerated the tables of {args.doc}")


if __name__ == "__main__":
    main()
