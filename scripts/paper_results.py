#!/usr/bin/env python3
"""Run the paper's learning studies over N seeds and write RESULTS.md (issue 7, item 5).

    scripts/paper_results.py [--seeds 1-10] [--threads 2] [--out out/paper] [--only P4,P5]
                             [--studies scenarios/paper/studies.json] [--no-run]

For every study in the studies file (id, title, scenario, figures with the paper's values) it
runs `ttsim run SCENARIO --seeds A-B --threads T --out OUT/ID` (unless --no-run, or the seed's
summary.json already exists), then reads each seed's summary.json and trials.csv and reports
every figure as mean ± 95 % CI over the seeds (Student t, the same table as engine/sweep.cc),
beside the paper's number. It also writes OUT/ID/curve.csv and OUT/ID/curve.svg: the success
rate per block of trials, averaged over the seeds with its 95 % CI (the learning curve).

A study whose scenario file does not exist is listed in RESULTS.md as not run, with the reason,
so the table always shows every study of the paper.

Figure sources (the "source" object of a figure):
  {"phase": NAME, "field": FIELD}          summary.json phase[NAME].FIELD (success_rate,
                                           mean_landing_error_m, mean_reward)
  {"trials": COLUMN, "phase": NAME,        mean of a trials.csv column over the first/last
   "window": "first"|"last"|"all",         `fraction` of that phase's trials
   "fraction": F}
  {"metric": NAME, "phase": NAME,          a per-trial metric the agent reported
   "window": ..., "fraction": F,           (EngineContext::reportMetric), read from log.ttlog
   "reduce": "mean"|"max"|"last"}          with build/bin/viewer_log_dump
  {"result": "momp.mix_error_rad_s"}      a field of the seed's result.json (primitive studies)
  "scale": S multiplies the value (100 for percentages).
A study's "curve_metric" (with "curve_phase") draws the learning curve from that per-trial metric
instead of the referee's success.

A study's "prepare" object ({"creates": PATH, "run": [[arg, ...], ...]}) lists commands run first
when PATH is missing, e.g. the teacher run and `ttsim library` that make a study's movement
library ({ttsim} and {out} in them stand for --ttsim and --out). The paper's scenarios name their
libraries relative to their own folder as ../../out/paper/libraries/, i.e. the default --out.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

T975 = [0, 12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
        2.2010, 2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860, 2.0796,
        2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423]


def t975(dof):
    if dof <= 30:
        return T975[dof]
    z, n = 1.959963984540054, float(dof)
    return z + (z ** 3 + z) / (4 * n) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * n * n)


def mean_ci(values):
    """Mean and 95 % CI half-width (0 for a single value)."""
    n = len(values)
    if n == 0:
        return float("nan"), float("nan")
    m = sum(values) / n
    if n == 1:
        return m, 0.0
    ss = sum((v - m) ** 2 for v in values)
    return m, t975(n - 1) * math.sqrt(ss / (n - 1) / n)


def parse_seeds(text):
    if "-" in text:
        a, b = text.split("-", 1)
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def read_trials(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


LOG_DUMP = "build/bin/viewer_log_dump"
_metric_cache = {}


def trial_metrics(seed_dir):
    """{trial index: {metric name: value}} from the seed's log.ttlog."""
    if seed_dir not in _metric_cache:
        out = subprocess.run([LOG_DUMP, os.path.join(seed_dir, "log.ttlog")], check=True,
                             capture_output=True, text=True).stdout
        _metric_cache[seed_dir] = {t["i"]: t["metric"] for t in json.loads(out)["trials"]}
    return _metric_cache[seed_dir]


def select(rows, source):
    rows = [r for r in rows if "phase" not in source or r["phase"] == source["phase"]]
    if not rows:
        raise KeyError("no trials in phase %r" % source.get("phase"))
    window = source.get("window", "all")
    k = max(1, int(round(len(rows) * source.get("fraction", 1.0))))
    if window == "first":
        return rows[:k]
    if window == "last":
        return rows[-k:]
    return rows


def figure_value(source, summary, trials, seed_dir):
    scale = source.get("scale", 1.0)
    if "result" in source:
        with open(os.path.join(seed_dir, "result.json")) as f:
            v = json.load(f)
        for key in source["result"].split("."):
            v = v[int(key)] if isinstance(v, list) else v[key]
        return scale * float(v)
    if "metric" in source:
        metrics = trial_metrics(seed_dir)
        name = source["metric"]
        vals = [metrics.get(int(r["trial"]), {}).get(name) for r in select(trials, source)]
        vals = [v for v in vals if v is not None]
        if not vals:
            raise KeyError("metric %r not reported" % name)
        reduce = source.get("reduce", "mean")
        v = max(vals) if reduce == "max" else vals[-1] if reduce == "last" else sum(vals) / len(vals)
        return scale * v
    if "field" in source:
        for ph in summary.get("phase", []):
            if ph.get("name") == source["phase"]:
                return scale * float(ph.get(source["field"], 0.0))
        raise KeyError("phase %r not in summary.json" % source["phase"])
    vals = [float(r[source["trials"]]) for r in select(trials, source) if r[source["trials"]] != ""]
    return scale * sum(vals) / len(vals)


def write_curve(study_dir, per_seed_trials, blocks):
    n = min(len(t) for t in per_seed_trials)
    if n == 0:
        return None
    size = max(1, n // blocks)
    points = []
    for start in range(0, n - size + 1, size):
        vals = [100.0 * sum(float(r["success"]) for r in t[start:start + size]) / size
                for t in per_seed_trials]
        m, h = mean_ci(vals)
        points.append((start + size / 2.0, m, h, per_seed_trials[0][start]["phase"]))
    with open(os.path.join(study_dir, "curve.csv"), "w") as f:
        f.write("trial_centre,phase,success_pct_mean,success_pct_ci95,seeds\n")
        for x, m, h, ph in points:
            f.write("%g,%s,%.6g,%.6g,%d\n" % (x, ph, m, h, len(per_seed_trials)))
    # A small self-contained SVG: mean line and CI band over trial index.
    w, hgt, pad = 640, 320, 48
    sx = lambda x: pad + (w - 2 * pad) * x / max(1.0, float(n))
    sy = lambda y: hgt - pad - (hgt - 2 * pad) * y / 100.0
    upper = " ".join("%.1f,%.1f" % (sx(x), sy(min(100, m + h))) for x, m, h, _ in points)
    lower = " ".join("%.1f,%.1f" % (sx(x), sy(max(0, m - h))) for x, m, h, _ in reversed(points))
    line = " ".join("%.1f,%.1f" % (sx(x), sy(m)) for x, m, _, _ in points)
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">' % (w, hgt),
           '<rect width="100%" height="100%" fill="white"/>',
           '<polygon points="%s %s" fill="#9ecae1" opacity="0.6"/>' % (upper, lower),
           '<polyline points="%s" fill="none" stroke="#08519c" stroke-width="2"/>' % line,
           '<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (pad, hgt - pad, w - pad, hgt - pad),
           '<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (pad, pad, pad, hgt - pad)]
    for y in (0, 25, 50, 75, 100):
        svg.append('<text x="%d" y="%.1f" text-anchor="end">%d</text>' % (pad - 4, sy(y) + 4, y))
    svg.append('<text x="%d" y="%d" text-anchor="middle">trial (%d seeds, blocks of %d)</text>' % (w / 2, hgt - 12, len(per_seed_trials), size))
    svg.append('<text x="14" y="%d" transform="rotate(-90 14 %d)" text-anchor="middle">success [%%], mean and 95 %% CI</text>' % (hgt / 2, hgt / 2))
    svg.append("</svg>")
    with open(os.path.join(study_dir, "curve.svg"), "w") as f:
        f.write("\n".join(svg) + "\n")
    return points


def main():
    global LOG_DUMP
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="out/paper")
    ap.add_argument("--only", default="")
    ap.add_argument("--studies", default="scenarios/paper/studies.json")
    ap.add_argument("--ttsim", default="build/bin/ttsim")
    ap.add_argument("--results", default="RESULTS.md")
    ap.add_argument("--log-dump", default="build/bin/viewer_log_dump")
    ap.add_argument("--no-run", action="store_true")
    args = ap.parse_args()
    LOG_DUMP = args.log_dump

    with open(args.studies) as f:
        studies = json.load(f)["study"]
    only = set(filter(None, args.only.split(",")))
    seeds = parse_seeds(args.seeds)
    # The command that regenerates the table from scratch: --no-run only re-reads outputs
    # already on disk, so it is left out.
    command = " ".join(["scripts/paper_results.py"] + [a for a in sys.argv[1:] if a != "--no-run"])
    lines = ["# Results of the paper's learning studies", "",
             "Generated by `%s` (do not edit by hand)." % command,
             "Every figure is the mean ± 95 %% CI (Student t) over %d seeds (%s); the paper's value "
             "is beside it. Learning curves: `%s/<id>/curve.svg`." % (len(seeds), args.seeds, args.out), "",
             "| id | study | figure | ttsim | paper |", "|---|---|---|---|---|"]
    for st in studies:
        if only and st["id"] not in only:
            continue
        sid, scen = st["id"], st["scenario"]
        if not os.path.exists(scen):
            for fig in st["figures"]:
                lines.append("| %s | %s | %s | not run: %s missing (%s) | %s |" % (
                    sid, st["title"], fig["label"], scen, st.get("missing_reason", "scenario not written yet"), fig["paper"]))
            continue
        prep = st.get("prepare")
        if prep and not args.no_run:
            fill = lambda a: a.replace("{ttsim}", args.ttsim).replace("{out}", args.out)
            if not os.path.exists(fill(prep["creates"])):
                for cmd in prep["run"]:
                    cmd = [fill(a) for a in cmd]
                    print("+", " ".join(cmd), flush=True)
                    subprocess.run(cmd, check=True)
        study_dir = os.path.join(args.out, sid)
        todo = [s for s in seeds if not os.path.exists(os.path.join(study_dir, "seed-%d" % s, "summary.json"))]
        if todo and not args.no_run:
            if len(todo) == len(seeds):  # all seeds in parallel, in OUT/ID/seed-N
                cmds = [[args.ttsim, "run", scen, "--seeds", args.seeds, "--threads", str(args.threads), "--out", study_dir]]
            else:  # only the missing ones; finished seeds stay untouched
                cmds = [[args.ttsim, "run", scen, "--seed", str(s), "--out", os.path.join(study_dir, "seed-%d" % s)] for s in todo]
            for cmd in cmds:
                print("+", " ".join(cmd), flush=True)
                subprocess.run(cmd, check=False)
        summaries, trials, dirs = [], [], []
        for s in seeds:
            d = os.path.join(study_dir, "seed-%d" % s)
            if os.path.exists(os.path.join(d, "summary.json")):
                dirs.append(d)
                with open(os.path.join(d, "summary.json")) as f:
                    summaries.append(json.load(f))
                tp = os.path.join(d, "trials.csv")
                trials.append(read_trials(tp) if os.path.exists(tp) else [])
        if not summaries:
            for fig in st["figures"]:
                lines.append("| %s | %s | %s | no finished seed in %s | %s |" % (sid, st["title"], fig["label"], study_dir, fig["paper"]))
            continue
        if all(trials) and st.get("curve_metric"):
            # The curve of an agent's per-trial metric (e.g. crkr.hit) over one phase instead of
            # the referee's success.
            curves = []
            for tr, d in zip(trials, dirs):
                m = trial_metrics(d)
                curves.append([{"phase": r["phase"], "success": m[int(r["trial"])][st["curve_metric"]]}
                               for r in tr if r["phase"] == st.get("curve_phase", r["phase"])
                               and st["curve_metric"] in m.get(int(r["trial"]), {})])
            if all(curves):
                write_curve(study_dir, curves, st.get("curve_blocks", 30))
        elif all(trials):
            write_curve(study_dir, trials, st.get("curve_blocks", 30))
        for fig in st["figures"]:
            try:
                vals = [figure_value(fig["source"], sm, tr, d) for sm, tr, d in zip(summaries, trials, dirs)]
                m, h = mean_ci(vals)
                cell = "%.*f ± %.*f%s (n = %d)" % (fig.get("digits", 1), m, fig.get("digits", 1), h, fig.get("unit", ""), len(vals))
            except (KeyError, ValueError, ZeroDivisionError, OSError, subprocess.CalledProcessError) as e:
                cell = "not measured: %s" % e
            lines.append("| %s | %s | %s | %s | %s |" % (sid, st["title"], fig["label"], cell, fig["paper"]))
    notes = [(st["id"], st["note"]) for st in studies if st.get("note") and (not only or st["id"] in only)]
    if notes:
        lines += ["", "Notes:", ""] + ["- %s: %s" % n for n in notes]
    lines.append("")
    with open(args.results, "w") as f:
        f.write("\n".join(lines))
    print("wrote", args.results)


if __name__ == "__main__":
    main()
