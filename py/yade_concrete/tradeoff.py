"""Speed against accuracy: one-at-a-time sweeps around a base point, errors against the most accurate run.

Each point is one compression or splitting run (scene.build + scene.run) whose summary is kept as one JSON file
in the results folder (a sweep that is stopped resumes where it was). Errors are relative to the reference
point, the most accurate one (finest resolution, slowest rate, smallest step), with the spread over seeds of
the base and the reference points, so that noise is not read as a trend.
"""
import json
import math
import os
import statistics
import time

from . import output, params as P

# the swept axes and their values; the other fields keep BASE. Resolution as D/R: compression (H = 2D) n 500 /
# 1000 / 2000 / 4000 / 10000 -> D/R ~ 13 / 17 / 21 / 27 / 36 (the paper's ~10,000 spheres); splitting (L = D/2)
# n 500 / 1000 / 2000 / 4000 -> D/R ~ 21 / 27 / 33 / 42.
AXES = {
    "n": [500, 1000, 2000, 4000],
    "dt_safety": [0.2, 0.5, 0.8, 0.95],
    "strain_rate": [0.1, 0.25, 0.5, 1.0, 2.0],
    "damping": [0.0, 0.2, 0.4, 0.6, 0.8],
}
# extra points, run last (the most expensive): none by default. D/R 36 of compression (n 10000, the paper's
# ~10,000 spheres) is measured by the size-scaling series below (seed 1, rate 0.29/s: quasi-static, see the
# strain-rate axis); AXES_EXTRA = {"compression": {"n": [10000]}} adds it at the base rate over all seeds.
AXES_EXTRA = {}
# the two slowest axis ends (4-5x the base's steps) run the first seed only: they show where the time step and
# the rate stop mattering; the seed noise there is that of the neighbouring points
ONE_SEED = {("dt_safety", 0.2), ("strain_rate", 0.1)}
BASE = {"n": 2000, "dt_safety": 0.8, "strain_rate": 0.5, "damping": 0.4}
# the most accurate point affordable here (a run of ~5 min on 2 cores): twice the base resolution, half its rate,
# 0.5 of its step; the sweep itself shows how far each axis still moves the results from it
REFERENCE = {"n": 4000, "dt_safety": 0.5, "strain_rate": 0.25, "damping": 0.4}
SPEED_PRESETS = ("fast", "balanced", "accurate")
# combinations of two axes, measured over all seeds: the smaller specimen at the faster rate
COMPOSITES = [dict(BASE, n=1000, strain_rate=1.0)]
KEYS = {"compression": ("fc_MPa", "E_GPa"), "brazilian": ("ft_MPa",)}
# wall time against particle count at the quasi-static rate of each size: the loading time is kept a fixed
# multiple of the wave transit time across the specimen (D ~ n^(1/3)), i.e. rate = BASE rate (2000 / n)^(1/3)
SCALING_N = [1000, 2000, 4000, 10000]


# the quasi-static rate of each size, measured rather than assumed: compression of every size of the scaling series
# at each of its rates qs_rates(n) (the same seeds at every rate); q(n) is the fastest rate whose fc' and every slower
# rate's are within QS_TOL_PCT (the balanced preset's tolerance) of the slowest rate's, as means over the seeds
QS_RATES = [0.125, 0.25, 0.5, 1.0, 2.0]
QS_TOL_PCT = 2.0
# its sizes: the scaling series and one above the cache transition (bench/README.md, session 10)
QS_N = SCALING_N + [20000]
# the slowest rate of each size: 0.25/s, or half that where the peak had not stopped changing there, i.e. where
# 0.25 and 0.5/s differed by more than half the tolerance (qs_unsettled): 10,000 and 20,000 spheres, in both tests
# (sessions 8, 11, 12: +1.8 / +2.6 % in compression, +1.8 / +2.1 % in splitting; 4,000 spheres: +0.8 / +0.9 %)
QS_SLOWEST_DEFAULT = 0.25  # every size has it: a size is in the table once it is run
QS_SLOWEST = {10000: 0.125, 20000: 0.125}


# the study again with the damping of the velocity fluctuation (Params.damping_frame "affine", ConcreteAffineDamping;
# session 16): its base point, its rates (up to 4/s: 2/s was within the tolerance at 1,000-2,000 spheres, so the
# grid would have capped their quasi-static rate; it still caps them at 4/s) and its slowest rate, 0.25/s, and 0.125/s
# at 10,000 spheres (session 17), where 0.5/s was +1.0 % against 0.25/s, at the edge of qs_unsettled's half tolerance
# The running-mean damping (Params.damping_frame "running", ConcreteRunningDamping; session 34) on the affine study's grid
# and up to 16/s (at 4,000 spheres compression's 4/s was within 0.1 % of 0.25/s on seed 1: 4/s would cap every size's rate), with
# damping_transits in every run's fields (its time scale; --damping-transits: a study of its own)
QS_RATES_FRAME = {"absolute": QS_RATES, "affine": [0.125, 0.25, 0.5, 1.0, 2.0, 4.0], "running": [0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0]}
QS_SLOWEST_FRAME = {"absolute": QS_SLOWEST, "affine": {10000: 0.125}, "running": {}}
# a study at another alpha than BASE's starts at QS_SLOWEST_DEFAULT, except where its own runs showed the peak still
# moving there (qs_unsettled), keyed (frame, alpha, test): splitting at alpha 0.2 with the affine damping, where 0.5/s was
# +1.3 % against 0.25/s at 20,000 spheres (three seeds, session 19), past half the tolerance (0.125/s since session 33)
QS_SLOWEST_STUDY = {("affine", 0.2, "brazilian"): {20000: 0.125}}


def qs_base(frame="absolute", damping=BASE["damping"], transits=None):
    """The fields every run of the study shares: BASE, with damping_frame where it is not the default and the damping
    alpha where it is not BASE's (a study of the damping's part in the rate effect, session 17); the running frame's
    damping_transits (None: Params'), always, so that a run's key says which time scale it ran."""
    f = dict(BASE, damping=damping)
    if frame == "running":
        return dict(f, damping_frame=frame, damping_transits=float(P.Params.damping_transits if transits is None else transits))
    return f if frame == "absolute" else dict(f, damping_frame=frame)


def qs_rates(n, frame="absolute", damping=BASE["damping"], test="compression"):
    """The rates of the study of `test` at size n, slowest first (QS_SLOWEST_FRAME's slower rates belong to BASE's
    damping: a study at another damping starts at QS_SLOWEST_DEFAULT, or at its own QS_SLOWEST_STUDY rate)."""
    if damping == BASE["damping"]:
        slowest = QS_SLOWEST_FRAME[frame].get(n, QS_SLOWEST_DEFAULT)
    else:
        slowest = QS_SLOWEST_STUDY.get((frame, damping, test), {}).get(n, QS_SLOWEST_DEFAULT)
    return [r for r in QS_RATES_FRAME[frame] if r >= slowest]


def qs_points(seeds=(1, 2), sizes=QS_N, test="compression", frame="absolute", damping=BASE["damping"], transits=None):
    """(test, fields, seed) of the quasi-static-rate study, cheapest first (the largest size at its slowest rate last)."""
    return sorted(((test, dict(qs_base(frame, damping, transits), n=n, strain_rate=r), s) for n in sizes for r in qs_rates(n, frame, damping, test) for s in seeds), key=cost_estimate)


def quasi_static(recs, tol_pct=QS_TOL_PCT, sizes=QS_N, test="compression", frame="absolute", damping=BASE["damping"], transits=None):
    """{n: {"seeds", "rates": {rate: {<strength>, "diff_pct", "steps", "wall_s"}}, "rate"}} from the study's runs of
    `test`; its strength is KEYS[test][0] (fc_MPa, ft_MPa). Means are over the seeds run at every rate of that size
    (paired: the same packings), diff_pct against the slowest rate kept (qs_rates(n)[0] once it is run); "rate" is
    q(n), or None while a rate up to the first one out of the tolerance is missing, or the slowest one (a size
    without 0.25/s is left out); "fit" the rate effect's fit (qs_rate_fit) and "fit_rate" q(n) read off it
    (qs_fit_rate), both None until q(n) is known."""
    k_s = KEYS[test][0]
    out = {}
    for n in sizes:
        rs = [r for r in recs if r["test"] == test and r["fields"] == dict(qs_base(frame, damping, transits), n=n, strain_rate=r["fields"]["strain_rate"])
              and r["fields"]["strain_rate"] in qs_rates(n, frame, damping, test) and r.get(k_s)]
        rates = sorted({r["fields"]["strain_rate"] for r in rs})
        if QS_SLOWEST_DEFAULT not in rates:
            continue
        seeds = sorted(set.intersection(*({r["seed"] for r in rs if r["fields"]["strain_rate"] == v} for v in rates)))
        if not seeds:
            continue
        row = {}
        for v in rates:
            sel = [r for r in rs if r["fields"]["strain_rate"] == v and r["seed"] in seeds]
            row[v] = {k: statistics.mean(r[k] for r in sel) for k in (k_s, "steps", "wall_s")}
        out[n] = {"seeds": seeds, **qs_rule(row, k_s, qs_rates(n, frame, damping, test), tol_pct)}
    return out


def qs_rule(row, k_s, ours, tol_pct=QS_TOL_PCT):
    """The study's rule on one size's seed-mean strengths by rate (row: {rate: {k_s, ...}}; ours: the rates its study
    runs, slowest first): {"rates": row with each rate's "diff_pct" against the slowest run, "rate": q(n), the fastest
    of `ours` within tol_pct with every slower one (None until the slowest of `ours` and every rate up to the first out
    of the tolerance are run), "fit": qs_rate_fit, "fit_rate": q(n) read off the fit (qs_fit_rate), both None until q(n)
    is known}. quasi_static's, and scripts/crack_timing.py's for the sizes it runs beyond the study."""
    rates = sorted(row)
    for v in rates:
        row[v]["diff_pct"] = 100 * (row[v][k_s] / row[rates[0]][k_s] - 1)
    q = None  # until the size's slowest rate is run, no answer
    if rates[0] == ours[0]:
        for v in ours:
            if v not in row:  # a rate not run yet: no answer (it might fail the tolerance)
                q = None
                break
            if abs(row[v]["diff_pct"]) > tol_pct:
                break
            q = v
    fit = qs_rate_fit(row, k_s) if q is not None else None
    return {"rates": row, "rate": q, "fit": fit, "fit_rate": qs_fit_rate(row, fit, tol_pct)}


def qs_unsettled(qs, tol_pct=QS_TOL_PCT):
    """The sizes of quasi_static(...) whose two slowest rates differ by more than half the tolerance: the peak has not
    stopped changing there, so the study needs a slower rate (QS_SLOWEST)."""
    out = []
    for n, v in qs.items():
        r = sorted(v["rates"])
        if len(r) > 1 and abs(v["rates"][r[1]]["diff_pct"]) > tol_pct / 2:
            out.append(n)
    return out


# the rate effect's shape, fitted per size: strength = f0 + a rate^p, p within QS_FIT_P (below 4 rates no fit)
QS_FIT_P = (0.2, 2.0)


def qs_rate_fit(row, k_s):
    """Least squares of strength = f0 + a r^p over the rates of one size of quasi_static(...) (its "rates"; k_s the
    strength key), with scipy.optimize.curve_fit, p bounded to QS_FIT_P: {"f0", "a", "p", "slowest_pct"}, the last the
    slowest run's strength against f0 in % (how far it still is from the zero-rate limit). None below 4 rates."""
    import numpy as np
    from scipy.optimize import curve_fit

    rates = sorted(row)
    if len(rates) < 4:
        return None
    r, y = np.array(rates, float), np.array([row[v][k_s] for v in rates], float)
    span = max(y[-1] - y[0], 1e-9 * abs(y[0]))
    (f0, a, p), _ = curve_fit(lambda x, f0, a, p: f0 + a * x**p, r, y, p0=(y[0], span / r[-1], 1.0),
                              bounds=([-np.inf, -np.inf, QS_FIT_P[0]], [np.inf, np.inf, QS_FIT_P[1]]), maxfev=20000)
    return {"f0": float(f0), "a": float(a), "p": float(p), "slowest_pct": float(100 * (y[0] / f0 - 1))}


def qs_fit_rate(row, fit, tol_pct=QS_TOL_PCT):
    """The rate at which the fitted strength f0 + a r^p (qs_rate_fit) is tol_pct above the fitted strength at the slowest
    rate of `row`: q(n) on a continuous rate axis, by the rule of quasi_static() (which picks from the rates run), so not
    quantized by their factor-2 grid. Capped at the fastest rate run; None without a fit or a rate effect (a <= 0)."""
    if fit is None or fit["a"] <= 0:
        return None
    r0, r1 = min(row), max(row)
    f_ref = fit["f0"] + fit["a"] * r0 ** fit["p"]
    r = ((f_ref * (1 + tol_pct / 100) - fit["f0"]) / fit["a"]) ** (1 / fit["p"])
    return float(min(r, r1))


# the fast start (loading.py, Params.fast_start): the platens FS_FACTORS times faster until damage begins, each run
# paired with the same point and seed at a constant rate. Its points: the speed presets' own (3 seeds) and the slowest
# rate of the quasi-static study at 4,000 spheres (2 seeds); FS_LARGE adds the larger sizes, where the rate matters
# most, at some factors only (the costliest runs).
FS_FACTORS = [4, 8, 16]
FS_LARGE = {10000: [8], 20000: [8]}
FS_TOL_SHARE = 0.5  # a preset's fast start may take at most this share of its tolerance (fs_choice)
# later ends of the fast start (Params.fast_start_until, a fraction of the bonds broken), run at FAST_START at every point
FS_UNTIL = [2e-3]


def fs_points(test="compression", seeds=(1, 2, 3)):
    """{label: (fields at a constant rate, seeds, factors)} of the fast-start study of `test`."""
    out = {}
    for name in SPEED_PRESETS:
        out[name] = ({k: P.preset_fields(name, test)[k] for k in BASE}, tuple(seeds), FS_FACTORS)
    out["n4000"] = (dict(BASE, n=4000, strain_rate=qs_rates(4000)[0]), tuple(seeds[:2]), FS_FACTORS)
    for n, factors in FS_LARGE.items():
        out[f"n{n}"] = (dict(BASE, n=n, strain_rate=qs_rates(n)[0]), tuple(seeds[:2]), factors)
    return out


def fs_runs(test="compression", seeds=(1, 2, 3), labels=None):
    """(test, fields, seed) of the study: each point at a constant rate and with each fast start, cheapest first."""
    out = []
    for lab, (f, ss, factors) in fs_points(test, seeds).items():
        if labels and lab not in labels:
            continue
        for s in ss:
            out.append((test, dict(f), s))
            out += [(test, fs_fields(f, x, u), s) for x, u in fs_variants(factors)]
    return sorted(out, key=lambda p: cost_estimate(p) / (p[1].get("fast_start", 1.0) ** 0.5))


def fs_variants(factors):
    """(factor, until) of the study at a point: each factor at the default end (until None), and FAST_START at each
    of FS_UNTIL."""
    return [(float(x), None) for x in factors] + [(P.FAST_START, u) for u in FS_UNTIL]


def fs_fields(f, factor, until=None):
    """A point's fields with a fast start (and its end, fast_start_until, where not the default)."""
    out = dict(f, fast_start=float(factor))
    if until is not None:
        out["fast_start_until"] = float(until)
    return out


def fs_paired(test, pairs):
    """The measures of runs paired by seed, [(seed, constant-rate record, fast-start record)]: {seeds, <strength>
    (constant, fast: means), steps_constant, steps_fast, diff_pct (of the means), spread_pct (the constant runs' seed
    spread), E_diff_pct (compression), steps_saved_pct, end_pct (where the fast start ended, in % of the peak strain,
    mean), strain_per_transit}."""
    k_s = KEYS[test][0]

    def m(k, i):
        v = [p[i][k] for p in pairs if p[i].get(k) is not None]
        return statistics.mean(v) if v else None

    row = dict(seeds=[s for s, _, _ in pairs], constant=m(k_s, 1), fast=m(k_s, 2), steps_constant=m("steps", 1), steps_fast=m("steps", 2))
    row["diff_pct"] = 100 * (row["fast"] / row["constant"] - 1)
    row["spread_pct"] = 100 * statistics.stdev([c[k_s] for _, c, _ in pairs]) / row["constant"] if len(pairs) > 1 else None
    if "E_GPa" in KEYS[test]:
        row["E_diff_pct"] = 100 * (m("E_GPa", 2) / m("E_GPa", 1) - 1)
    row["steps_saved_pct"] = 100 * (1 - row["steps_fast"] / row["steps_constant"])
    ends = [f["fast_start_end_strain"] / f["eps_peak"] for _, _, f in pairs if f.get("fast_start_end_strain") and f.get("eps_peak")]
    row["end_pct"] = 100 * statistics.mean(ends) if ends else None
    row["strain_per_transit"] = m("fast_start_strain_per_transit", 2)
    return row


def fast_start_study(recs, test="compression", seeds=(1, 2, 3)):
    """[{label, fields, fast_start, until, and fs_paired's measures}] from the kept runs: paired means over the seeds run
    both ways. A point without both runs is left out."""
    k_s = KEYS[test][0]
    rows = []
    for lab, (f, ss, factors) in fs_points(test, seeds).items():
        const = {r["seed"]: r for r in recs if r["test"] == test and r["fields"] == f and r.get(k_s)}
        for x, u in fs_variants(factors):
            fast = {r["seed"]: r for r in recs if r["test"] == test and r["fields"] == fs_fields(f, x, u) and r.get(k_s)}
            both = sorted(set(const) & set(fast))
            if both:
                rows.append(dict(label=lab, fields=f, fast_start=float(x), until=P.Params.fast_start_until if u is None else float(u),
                                 **fs_paired(test, [(s, const[s], fast[s]) for s in both])))
    return rows


def fs_ok(r, tol_pct):
    """A row of the study within FS_TOL_SHARE x tol_pct on the strength and FS_TOL_SHARE x max(tol_pct, 5 %) on E."""
    return abs(r["diff_pct"]) <= FS_TOL_SHARE * tol_pct and abs(r.get("E_diff_pct") or 0) <= FS_TOL_SHARE * max(tol_pct, 5.0)


def fs_until_choice(rows, test, tol_pct):
    """The latest end of FS_UNTIL (the largest fraction of bonds broken) at which FAST_START, run at every point of
    `test` in `rows`, kept each within the tolerance (fs_ok); Params.fast_start_until (the default end) if none."""
    default = P.Params.fast_start_until
    points = {r["label"] for r in rows if r["test"] == test and r.get("until", default) == default}
    ok = [u for u in FS_UNTIL
          if {r["label"] for r in rows if r["test"] == test and r["fast_start"] == P.FAST_START and r.get("until") == u} == points
          and all(fs_ok(r, tol_pct) for r in rows if r["test"] == test and r["fast_start"] == P.FAST_START and r.get("until") == u)]
    return max(ok) if ok else default


def fs_choice(rows, tol_pct):
    """The largest factor of the study that was run at every point of `rows` (every test's) and moved the strength by at
    most FS_TOL_SHARE x tol_pct, and E by at most FS_TOL_SHARE x max(tol_pct, 5 %), at each; 1.0 (no fast start) if none.
    Rows at the default end of the fast start only (the rows of fs_until_choice are left out)."""
    rows = [r for r in rows if r.get("until", P.Params.fast_start_until) == P.Params.fast_start_until]
    points = {(r["test"], r["label"]) for r in rows}
    ok = [x for x in FS_FACTORS
          if {(r["test"], r["label"]) for r in rows if r["fast_start"] == x} == points
          and all(fs_ok(r, tol_pct) for r in rows if r["fast_start"] == x)]
    return float(max(ok)) if ok else 1.0


# the speed presets' rate under another damping frame (Params.damping_frame "affine", session 17): the balanced preset's
# point (n, dt_safety, damping) at each of PF_RATES, 3 seeds, at a constant rate and with the presets' fast start, against
# the same REFERENCE (NewtonIntegrator's damping: the most accurate point measured); a preset's rate is the cheapest
# constant-rate point within its tolerance (cheapest_within) whose fast start then moves the strength and E by at most
# FS_TOL_SHARE of it (fs_ok), as the presets themselves were chosen (sessions 4, 14-15)
PF_RATES = [1.0, 2.0, 4.0]
PF_TOL_PCT = {"balanced": 2.0, "fast": 5.0}
# the platens' rate of the study's fast start, the balanced preset's 1/s x 8: a faster rate starts fast by PF_FAST_RATE /
# rate only (4 at 2/s, 2 at 4/s). The fast preset's 2/s x 8 (16/s) moved E by -11.5 % in compression with the affine
# damping (-2.2 % with NewtonIntegrator's, bench/tradeoff/fast_start.md), most likely because the affine fit leaves the
# specimen's slowest, nearly affine vibration undamped for the faster platens to excite (bench/README.md, session 17)
PF_FAST_RATE = 8.0


def pf_fast_start(rate):
    """The fast start of the study's point at `rate`: the presets' P.FAST_START, at most PF_FAST_RATE / rate."""
    return float(min(P.FAST_START, PF_FAST_RATE / rate))


def pf_fields(test, frame, rate):
    """The balanced preset's point at `rate` in damping frame `frame`, at a constant rate."""
    return dict({k: P.preset_fields("balanced", test)[k] for k in BASE}, strain_rate=float(rate), damping_frame=frame)


def pf_runs(test="compression", frame="affine", seeds=(1, 2, 3)):
    """(test, fields, seed) of the study: the reference, and each rate at a constant rate and with the presets' fast start."""
    out = [(test, dict(REFERENCE), s) for s in seeds]
    for r in PF_RATES:
        f = pf_fields(test, frame, r)
        out += [(test, f, s) for s in seeds] + [(test, fs_fields(f, pf_fast_start(r), P.FAST_START_UNTIL), s) for s in seeds]
    return sorted(out, key=cost_estimate)


def pf_scaled_ok(rate, test, frame, qs, tol_pct, n_basis):
    """{n: (scaled rate, the study's quasi-static rate at tol_pct)} for each size of the quasi-static study `qs` (as
    quasi_static(...) returns it, in `frame`) above n_basis, and whether `rate`, scaled to every such size by
    params.size_scaled_rate (as a larger specimen gets it), stays at or below that size's rate read off its fit at
    tol_pct (qs_fit_rate): a preset must keep its tolerance where it is scaled to."""
    sizes = {}
    for n, v in sorted(qs.items()):
        if n <= n_basis or v.get("fit") is None:
            continue
        q = qs_fit_rate(v["rates"], v["fit"], tol_pct)
        if q is not None:
            sizes[n] = (P.size_scaled_rate(rate, n_basis, n, test, frame), q)
    return sizes, all(r <= q for r, q in sizes.values())


def preset_frame_study(recs, test="compression", frame="affine", seeds=(1, 2, 3), qs=None):
    """{"rows": [{rate, <table row's measures at a constant rate>, fast_start_factor, fast_start: fs_paired's measures,
    "scaled": {preset: pf_scaled_ok's sizes}}], "<preset>": {"strain_rate", "fast_start"} or None} for the presets of
    PF_TOL_PCT, from the kept runs of pf_runs; with `qs` (the frame's quasi-static study of `test`) a rate must also
    pass pf_scaled_ok at the preset's tolerance."""
    points = [REFERENCE] + [pf_fields(test, frame, v) for v in PF_RATES]
    consts = [r for r in recs if r["test"] == test and r["seed"] in seeds and r["fields"] in points]
    rows = [r for r in table(consts) if r["axis"] != "seed spread" and r["fields"] != REFERENCE]
    k_s = KEYS[test][0]
    n_basis = P.preset_fields("balanced", test)["n"]
    out = {"rows": []}
    for row in sorted(rows, key=lambda r: r["fields"]["strain_rate"]):
        f = row["fields"]
        const = {r["seed"]: r for r in consts if r["fields"] == f and r.get(k_s)}
        fs = fs_fields(f, pf_fast_start(f["strain_rate"]), P.FAST_START_UNTIL)
        fast = {r["seed"]: r for r in recs if r["test"] == test and r["fields"] == fs and r.get(k_s)}
        both = sorted(set(const) & set(fast))
        scaled = {name: pf_scaled_ok(f["strain_rate"], test, frame, qs or {}, tol, n_basis) for name, tol in PF_TOL_PCT.items()}
        out["rows"].append(dict(row, rate=f["strain_rate"], fast_start_factor=fs["fast_start"],
                                fast_start=fs_paired(test, [(s, const[s], fast[s]) for s in both]) if both else None,
                                scaled={name: {"sizes": {str(n): v for n, v in sz.items()}, "ok": ok} for name, (sz, ok) in scaled.items()}))
    for name, tol in PF_TOL_PCT.items():
        ok = [r for r in out["rows"] if r["fast_start"] is not None and fs_ok(r["fast_start"], tol) and r["scaled"][name]["ok"]]
        best = cheapest_within(ok, test, tol)
        out[name] = None if best is None else {"strain_rate": best["rate"], "fast_start": best["fast_start_factor"]}
    return out


# the fast start of a calibrated grade (calibration/<grade>.json), whose bonds' strengths scatter (Weibull) so that a
# stress ends it (loading.onset_stress): the grade's validation seeds, whose constant-rate runs are kept in
# calibration/runs/ (calibrate.validate), each paired with the same fields and the presets' fast start
FS_GRADE_SEEDS = tuple(range(31, 41))


def fs_grade_pairs(grade, test, seeds=FS_GRADE_SEEDS, fast_start=P.FAST_START, load=None, cal_dir=None):
    """[(seed, fields at a constant rate, fields with the fast start)] of a calibrated grade's test. The constant
    fields are calibrate's (their grade name is C25 whatever the grade: the material is given); the fast ones name the
    grade, whose lab strength sets the stress that ends the fast start, and its fraction `load` (None: the default,
    Params.fast_start_load)."""
    from . import calibrate

    with open(os.path.join(cal_dir or calibrate.CAL_DIR, f"{grade}.json")) as f:
        res = json.load(f)
    setup, mat = calibrate._grade_setup(res), res["material"]
    out = []
    for s in seeds:
        f = setup.fields(test, s, mat["young"], mat["tensile_strength"])
        ff = dict(f, grade=grade, fast_start=float(fast_start))
        if load is not None and load != P.Params.fast_start_load:  # at the default, its run key has no fast_start_load
            ff["fast_start_load"] = float(load)
        out.append((s, f, ff))
    return out


def fs_grade_row(grade, test, pairs, fast_start=P.FAST_START, load=None):
    """{grade, test, fast_start, load, paired_pct, paired_se_pct (mean and standard error of the per-seed changes), and
    fs_paired's measures (E_diff_pct None in splitting)} from [(seed, constant result, fast result)] (calibrate.run_one's);
    None without a pair."""
    pairs = [(s, c, f) for s, c, f in pairs if c and f]
    if not pairs:
        return None
    k_s = KEYS[test][0]
    d = [100 * (f[k_s] / c[k_s] - 1) for _, c, f in pairs]
    return dict(grade=grade, test=test, fast_start=float(fast_start), load=float(P.Params.fast_start_load if load is None else load),
                paired_pct=statistics.mean(d), paired_se_pct=statistics.stdev(d) / math.sqrt(len(d)) if len(d) > 1 else None,
                **dict(dict(E_diff_pct=None), **fs_paired(test, pairs)))


def fs_grade_choice(rows, tol_pct, fast_start=P.FAST_START, load=None):
    """The tests (sorted) in which a calibrated grade may start fast, from fs_grade_row's rows: those where this fast
    start (the presets' factor, at the default load) was run at every grade of the rows and moved the strength by at most
    FS_TOL_SHARE x tol_pct (the mean of the paired changes, and the change of the means), and E by at most
    FS_TOL_SHARE x max(tol_pct, 5 %), at each (fs_choice's rule)."""
    load = P.Params.fast_start_load if load is None else load
    grades = {r["grade"] for r in rows}
    out = []
    for test in sorted({r["test"] for r in rows}):
        rs = [r for r in rows if r["test"] == test and r["fast_start"] == fast_start and r["load"] == load]
        if {r["grade"] for r in rs} == grades and all(
                max(abs(r["paired_pct"]), abs(r["diff_pct"])) <= FS_TOL_SHARE * tol_pct
                and abs(r.get("E_diff_pct") or 0) <= FS_TOL_SHARE * max(tol_pct, 5.0) for r in rs):
            out.append(test)
    return out


def qs_name(test, frame="absolute", damping=BASE["damping"], transits=None):
    """The study's file name in bench/tradeoff/ (without .json / .md): quasi_static (compression), quasi_static_<test>,
    _<frame> for a damping frame other than the default, _damping<alpha> for a damping other than BASE's, and
    _transits<T> for the running frame at a damping_transits other than Params'."""
    return ("quasi_static" + ("" if test == "compression" else f"_{test}") + ("" if frame == "absolute" else f"_{frame}")
            + ("" if damping == BASE["damping"] else f"_damping{damping:g}")
            + ("" if frame != "running" or transits is None or transits == P.Params.damping_transits else f"_transits{transits:g}"))


def qs_rate_exponent(qs, key="rate"):
    """Least-squares slope of log q(n) against log n over the sizes of quasi_static(...) that have q(n) (key "rate":
    the rates run; "fit_rate": read off the fit): the quasi-static rate ~ n^slope; None below two sizes."""
    import numpy as np

    pts = [(n, v[key]) for n, v in qs.items() if v.get(key)]
    if len(pts) < 2:
        return None
    n, q = np.array(pts, float).T
    return float(np.polyfit(np.log(n), np.log(q), 1)[0])


def scaling_rate(n, rate0=BASE["strain_rate"]):
    """The quasi-static rate of size n: rate0 at BASE's n, scaled as 1 / D ~ n^(-1/3) (loading time / transit time fixed)."""
    return round(rate0 * (BASE["n"] / n) ** (1 / 3), 4)


def scaling_fields(n):
    return dict(BASE, n=n, strain_rate=scaling_rate(n))


def points(tests=("compression", "brazilian"), seeds=(1, 2, 3), axes=None, scaling=True):
    """(test, fields, seed) of the sweep: base and reference, then every axis value, each over all seeds; the
    expensive extra points (AXES_EXTRA) and the size-scaling series (compression, first seed) last."""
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
                    out += [(test, f, s) for s in (seeds[:1] if (ax, v) in ONE_SEED else seeds)]
    if scaling and "compression" in tests:
        out += [("compression", scaling_fields(n), seeds[0]) for n in SCALING_N if scaling_fields(n) != BASE]
    for test in tests:
        for ax, vals in AXES_EXTRA.get(test, {}).items():
            out += [(test, dict(BASE, **{ax: v}), s) for v in vals for s in seeds]
    for test in tests:  # measured combinations of two axes
        out += [(test, dict(f), s) for f in COMPOSITES for s in seeds]
    # the presets themselves (params.PRESETS), measured over all seeds: balanced and accurate are points of the
    # sweep (base and reference); a composite preset (fast) is a point of its own
    for test in tests:
        for name in SPEED_PRESETS:
            f = {k: P.preset_fields(name, test)[k] for k in BASE}
            out += [(test, f, s) for s in seeds if (test, f, s) not in out]
    # cheapest first (an interrupted sweep has the most points), the extra points always last
    extra = [p for p in out if p[1]["n"] in AXES_EXTRA.get(p[0], {}).get("n", []) and p[1]["strain_rate"] == BASE["strain_rate"]]
    rest = [p for p in out if p not in extra]
    return sorted(rest, key=cost_estimate) + extra


def cost_estimate(point):
    """Relative cost of a point: particles x steps ~ n / (dt_safety strain_rate); splitting runs are ~1/3 as long."""
    test, f, _ = point
    return f["n"] / (f["dt_safety"] * f["strain_rate"]) * (1 if test == "compression" else 0.35)


def scaling_exponent(recs, key="wall_s"):
    """Least-squares slope of log(key) against log(n_particles) over the size-scaling series (and the base run
    of the same seed): wall time ~ N^slope."""
    import numpy as np

    pts = {}
    for r in recs:
        if r["test"] != "compression":
            continue
        n = r["fields"]["n"]
        if r["fields"] == scaling_fields(n) and r.get(key):
            pts.setdefault(n, []).append((r["n_particles"], r[key]))
    if len(pts) < 2:
        return None
    xy = [(math.log(np_), math.log(v)) for n in sorted(pts) for np_, v in pts[n][:1]]
    x, y = np.array(xy).T
    return float(np.polyfit(x, y, 1)[0])


def key(test, fields, seed, grade):
    return f"{test}-{grade}-" + "-".join(f"{k}{fields[k]}" for k in sorted(fields)) + f"-s{seed}"


def run_point(test, fields, seed, grade="C25", results="bench/tradeoff"):
    path = os.path.join(results, key(test, fields, seed, grade) + ".json")
    if os.path.isfile(path):
        with open(path) as f:
            return json.load(f)
    from . import scene

    t0 = time.time()
    # the sweep measures the provisional set (the paper's law): a calibration/<grade>.json must not change its points
    # a point without fast_start runs at a constant rate (as every point did before it existed), whatever the presets say
    # (and one without fast_start_until ends it at the default, whatever a preset says)
    t = scene.build(test=test, grade=grade, seed=seed, plots=False, progress=False, verbose=False, calibration=P.PROVISIONAL_NAME,
                    **dict({"fast_start": 1.0, "fast_start_until": P.Params.fast_start_until}, **fields))
    s = scene.run(t)
    rec = dict(test=test, grade=grade, seed=seed, fields=fields, wall_total_s=time.time() - t0,
               **{k: s.get(k) for k in ("fc_MPa", "ft_MPa", "E_GPa", "eps_peak", "steps", "wall_s", "n_particles", "stop_reason")})
    if fields.get("fast_start", 1.0) > 1:
        rec.update({k: s.get(k) for k in ("fast_start_end_strain", "fast_start_strain_per_transit")})
    os.makedirs(results, exist_ok=True)
    output.write_json(path, rec)
    return rec


def label(test, f):
    """(axis, value) naming a point: base, reference, a preset, a size-scaling point, or the one axis it moves."""
    if f == REFERENCE:
        return "reference", None
    if f == BASE:
        return "base", None
    for name in SPEED_PRESETS:
        if f == {k: P.preset_fields(name, test)[k] for k in BASE}:
            return "preset", name
    if test == "compression" and f == scaling_fields(f["n"]):
        return "scaling", f["n"]
    moved = [k for k in f if f[k] != BASE.get(k)]
    return (moved[0], f[moved[0]]) if len(moved) == 1 else ("+".join(moved), None)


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
            axis, value = label(test, f)
            row = dict(test=test, axis=axis, value=value, fields=f, seeds=len(rs), wall_s=mean(rs, "wall_s"), steps=mean(rs, "steps"),
                       n_particles=mean(rs, "n_particles"), mpsteps=mean([dict(x=r["steps"] * r["n_particles"] / 1e6) for r in rs], "x"))
            for k in KEYS[test]:
                m, mr = mean(rs, k), mean(ref, k)
                row[k] = m
                row[f"err_{k}_pct"] = 100 * (m - mr) / mr if m is not None and mr else None
                row[f"spread_{k}_pct"] = spread(rs, k)
            rows.append(row)
        for k in KEYS[test]:
            rows.append(dict(test=test, axis="seed spread", value=k, base_pct=spread(base, k), reference_pct=spread(ref, k)))
    return rows


def cheapest_within(rows, test, tol_pct):
    """The measured point of `test` with the fewest particle-steps whose strength (fc' or ft) is within tol_pct of
    the reference (mean over its seeds) and E within max(tol_pct, 5 %): how the presets are chosen (balanced: 2 %,
    fast: 5 %)."""
    def tol(k):
        return max(tol_pct, 5.0) if k == "E_GPa" else tol_pct

    # and measured over >= 2 seeds whose spread is itself within the tolerance: a 2 % match inside a 5 % seed
    # spread is noise
    ok = [r for r in rows if r.get("test") == test and r["axis"] not in ("seed spread", "reference", "scaling") and r["seeds"] >= 2
          and all(r.get(f"err_{k}_pct") is not None and abs(r[f"err_{k}_pct"]) <= tol(k) and (r.get(f"spread_{k}_pct") or 0) <= tol(k)
                  for k in KEYS[test])]
    return min(ok, key=lambda r: r["mpsteps"]) if ok else None
