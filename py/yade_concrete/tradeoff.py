"""Speed against accuracy: one-at-a-time sweeps around a base point, errors against the most accurate run.

Each point is one compression or splitting run (scene.build + scene.run) whose summary is kept as one JSON file
in the results folder (a sweep that is stopped resumes where it was). Errors are relative to the reference
point, the most accurate one (finest resolution, slowest rate, smallest step), with the spread over seeds of
the base and the reference points, so that noise is not read as a trend.
"""
import json
import os
import statistics
import time

from . import output, params as P

# the swept axes and their values; the other fields keep BASE
AXES = {
    "n": [500, 1000, 2000, 4000],
    "dt_safety": [0.2, 0.5, 0.8, 0.95],
    "strain_rate": [0.1, 0.25, 0.5, 1.0, 2.0],
    "damping": [0.0, 0.2, 0.4, 0.6, 0.8],
}
BASE = {"n": 2000, "dt_safety": 0.8, "strain_rate": 0.5, "damping": 0.4}
# the most accurate point affordable here (a run of ~5 min on 2 cores): twice the base resolution, half its rate,
# 0.5 of its step; the sweep itself shows how far each axis still moves the results from it
REFERENCE = {"n": 4000, "dt_safety": 0.5, "strain_rate": 0.25, "damping": 0.4}
KEYS = {"compression": ("fc_MPa", "E_GPa"), "brazilian": ("ft_MPa",)}


def points(tests=("compression", "brazilian"), seeds=(1, 2, 3), axes=None):
    """(test, fields, seed) of the sweep: every axis value once (seed 1), base and reference over all seeds."""
    axes = axes or AXES
    out = []
    for test in tests:
        for s in seeds:
            out.append((test, dict(BASE), s))
            out.append((test, dict(REFERENCE), s))
        for ax, vals in axes.items():
            for v in vals:
                f = dict(BASE, **{ax: v})
                if f != BASE:
                    out.append((test, f, seeds[0]))
    return out


def key(test, fields, seed, grade):
    return f"{test}-{grade}-" + "-".join(f"{k}{fields[k]}" for k in sorted(fields)) + f"-s{seed}"


def run_point(test, fields, seed, grade="C25", results="bench/tradeoff"):
    path = os.path.join(results, key(test, fields, seed, grade) + ".json")
    if os.path.isfile(path):
        with open(path) as f:
            return json.load(f)
    from . import scene

    t0 = time.time()
    t = scene.build(test=test, grade=grade, seed=seed, plots=False, progress=False, verbose=False, **fields)
    s = scene.run(t)
    rec = dict(test=test, grade=grade, seed=seed, fields=fields, wall_total_s=time.time() - t0,
               **{k: s.get(k) for k in ("fc_MPa", "ft_MPa", "E_GPa", "eps_peak", "steps", "wall_s", "n_particles", "stop_reason")})
    os.makedirs(results, exist_ok=True)
    output.write_json(path, rec)
    return rec


def table(recs):
    """Rows: test, axis, value, wall_s, steps, error of each measure against the reference mean (%), and the seed
    spread (std/mean %) of base and reference."""
    rows = []
    by = {}
    for r in recs:
        by.setdefault((r["test"], json.dumps(r["fields"], sort_keys=True)), []).append(r)

    def mean(rs, k):
        v = [r[k] for r in rs if r.get(k) is not None]
        return statistics.mean(v) if v else None

    def spread(rs, k):
        v = [r[k] for r in rs if r.get(k) is not None]
        return 100 * statistics.stdev(v) / statistics.mean(v) if len(v) > 1 else None

    for test in sorted({r["test"] for r in recs}):
        ref = by.get((test, json.dumps(REFERENCE, sort_keys=True)), [])
        base = by.get((test, json.dumps(BASE, sort_keys=True)), [])
        for (t, fj), rs in sorted(by.items()):
            if t != test:
                continue
            f = json.loads(fj)
            axis = "reference" if f == REFERENCE else "base" if f == BASE else next(k for k in f if f[k] != BASE[k])
            row = dict(test=test, axis=axis, value=f.get(axis) if axis in f else None, fields=f, seeds=len(rs),
                       wall_s=mean(rs, "wall_s"), steps=mean(rs, "steps"), n_particles=mean(rs, "n_particles"))
            for k in KEYS[test]:
                m, mr = mean(rs, k), mean(ref, k)
                row[k] = m
                row[f"err_{k}_pct"] = 100 * (m - mr) / mr if m is not None and mr else None
                row[f"spread_{k}_pct"] = spread(rs, k)
            rows.append(row)
        for k in KEYS[test]:
            rows.append(dict(test=test, axis="seed spread", value=k, base_pct=spread(base, k), reference_pct=spread(ref, k)))
    return rows
