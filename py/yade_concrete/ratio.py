"""Strength-ratio study (issue 10): which model option raises fc'/ft of the bonded-sphere law.

Every run (one candidate, one test, one N, one seed, one platen friction) is a fresh /usr/bin/python3 process
(a clean YADE scene; a crash costs one run) and leaves one JSON under the results folder
(results/strength_ratio/<candidate>__<test>__n<N>__s<seed>__pf<deg>.json): an interrupted study resumes by
skipping the runs whose JSON exists. ``table()`` reads them all and writes docs/strength_ratio.md.

A candidate is a dict of params.Params fields: specimen ones (bond_range, size_spread, ...) or the law options
(params.LAW_OPTIONS, off by default; CLI flag = --field-with-dashes):

    Python (here)             C++                                                  what
    confinement_factor        Law2.confinementFactor + a ConcreteConfinement engine  bond limits + beta Rmin^2 sigma_m
    confinement_signed        ConcreteConfinement.signedStress                       sigma_m counts tensile forces too
    confinement_cap           Law2.confinementCap                                    gain <= cap * limit
    weibull_modulus           Ip2.weibullModulus (weibullSeed = the packing seed)    strength scatter
    rolling_friction          Law2.rollingFriction                                   |M| <= eta Rmin max(Fn, 0)
    rolling_stiffness         Law2.rollingStiffness                                  kr = alpha ks R1 R2

Break events (Law2.recordEvents) are summarized per run: modes, orientation of the broken bonds to the load
axis (|cos|: 0 = perpendicular to the load, isotropic mean 0.5), where they are, before and after the peak.
"""
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RESULTS = os.path.join(REPO, "results", "strength_ratio")

# name -> options (see the module doc). "plain" is the paper's law.
CANDIDATES = {
    "plain": {},
    "range1.2": {"bond_range": 1.2},
    "weibull2": {"weibull_modulus": 2.0},
    "weibull1": {"weibull_modulus": 1.0},
    "weibull0.7": {"weibull_modulus": 0.7},
    "spread0.3": {"size_spread": 0.3},
    "conf0.5": {"confinement_factor": 0.5},
    "conf1.0-signed": {"confinement_factor": 1.0, "confinement_signed": True},
    "conf1.2-signed": {"confinement_factor": 1.2, "confinement_signed": True},
    "conf1.0-signed-weibull1": {"confinement_factor": 1.0, "confinement_signed": True, "weibull_modulus": 1.0},
    "conf1.5-signed-cap4": {"confinement_factor": 1.5, "confinement_signed": True, "confinement_cap": 4.0},
    "conf2.0-signed": {"confinement_factor": 2.0, "confinement_signed": True},
    "conf2.0-signed-cap3": {"confinement_factor": 2.0, "confinement_signed": True, "confinement_cap": 3.0},
    "conf4.0-signed-cap3": {"confinement_factor": 4.0, "confinement_signed": True, "confinement_cap": 3.0},
    "roll0.1": {"rolling_friction": 0.1, "rolling_stiffness": 1.0},
    "roll0.3": {"rolling_friction": 0.3, "rolling_stiffness": 1.0},
    "roll1.0": {"rolling_friction": 1.0, "rolling_stiffness": 1.0},
    "roll1.0-weibull1": {"rolling_friction": 1.0, "rolling_stiffness": 1.0, "weibull_modulus": 1.0},
    "conf1.0-signed-roll1.0-weibull1": {"confinement_factor": 1.0, "confinement_signed": True, "rolling_friction": 1.0, "rolling_stiffness": 1.0,
                                        "weibull_modulus": 1.0},
}


def run_name(cand, test, n, seed, pf):
    return f"{cand}__{test}__n{n}__s{seed}__pf{pf:g}"


def run_path(cand, test, n, seed, pf, results=RESULTS):
    return os.path.join(results, run_name(cand, test, n, seed, pf) + ".json")


def run(cand, test, n=800, seed=1, platen_friction=30.0, options=None, results=RESULTS, force=False, timeout=900):
    """One run in a fresh process; returns its result dict (read from the JSON if it exists already)."""
    path = run_path(cand, test, n, seed, platen_friction, results)
    if os.path.isfile(path) and not force:
        with open(path) as f:
            return json.load(f)
    opts = dict(CANDIDATES[cand] if options is None else options)
    os.makedirs(results, exist_ok=True)
    job = dict(candidate=cand, test=test, n=n, seed=seed, platen_friction=platen_friction, options=opts, path=path)
    code = ("import sys, json; sys.path.insert(0, %r); from yade_concrete import boot; boot.boot(); "
            "from yade_concrete import ratio; ratio._worker(json.loads(sys.argv[1]))" % os.path.join(REPO, "py"))
    t0 = time.time()
    r = subprocess.run(["/usr/bin/python3", "-c", code, json.dumps(job)], capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0 or not os.path.isfile(path):
        raise RuntimeError(f"run {run_name(cand, test, n, seed, platen_friction)} failed ({r.returncode}): {r.stderr[-3000:]}")
    with open(path) as f:
        res = json.load(f)
    print(f"[ratio] {run_name(cand, test, n, seed, platen_friction)}: "
          f"{'fc' if test == 'compression' else 'ft'} = {res.get('fc_MPa') or res.get('ft_MPa'):.3f} MPa, {res['stop_reason']}, "
          f"{res['steps']} steps, {time.time() - t0:.0f} s", flush=True)
    return res


def _worker(job):
    from yade import O
    import yade.wrapper as w

    from . import params as P, scene

    opts = job["options"]
    # every option is a params field (params.LAW_OPTIONS for the law's): the scene applies them
    p = P.resolve(test=job["test"], n=job["n"], seed=job["seed"], platen_friction=job["platen_friction"], plots=False, progress=False,
                  grade="C25", **opts)
    t0 = time.time()
    t = scene.LabTest(p, out=None, verbose=False)
    build_s = time.time() - t0
    kn_platen = [I.phys.kn for I in O.interactions if I.isReal and (I.id1 in t.platens or I.id2 in t.platens)]
    res = scene.run(t, max_steps=400000)
    res = {k: v for k, v in res.items() if not isinstance(v, np.ndarray)}
    res.update(candidate=job["candidate"], options=opts, n_req=job["n"], build_s=build_s, platen_friction=p.platen_friction, platen_young=p.platen_young,
               platen_kn_median=float(np.median(kn_platen)) if kn_platen else math.nan, bond_kn_median=float(np.median(t.bond_kn)),
               threads=O.numThreads, failed=res["stop_reason"].startswith("stress fell"))
    res["events"] = events_summary(t, res)
    res["curve"] = {k: [float(x) for x in t.series[k][:: max(1, len(t.series[k]) // 200)]] for k in ("strain", "stress", "broken_total")}
    with open(job["path"] + ".tmp", "w") as f:
        json.dump(res, f, indent=1, default=float)
    os.replace(job["path"] + ".tmp", job["path"])


def events_summary(t, res):
    """Which bonds broke, in which mode, where: before the peak, and up to the end."""
    ev = t.law.breakEvents()
    if not ev["iter"]:
        return {}
    it = np.array(ev["iter"])
    mode = np.array(ev["mode"])
    k1 = np.array([t.index[int(i)] for i in ev["id1"]])
    k2 = np.array([t.index[int(i)] for i in ev["id2"]])
    X = np.stack([t.pk["x"], t.pk["y"], t.pk["z"]], axis=1)
    d = X[k2] - X[k1]
    d /= np.linalg.norm(d, axis=1)[:, None]
    cosl = np.abs(d[:, t.axis])  # |cos| to the load axis
    mid = 0.5 * (X[k1] + X[k2])
    i_peak = res.get("i_peak")
    it_peak = t.series["step"][i_peak] if i_peak is not None else it.max()
    nb = len(t.pairs)
    out = {}
    for name, sel in (("pre_peak", it <= it_peak), ("all", np.ones(len(it), bool))):
        m = int(sel.sum())
        if m == 0:
            out[name] = dict(n=0)
            continue
        o = dict(n=m, frac_of_bonds=m / nb, frac_tension=float(np.mean(mode[sel] == 1)), mean_cos_load=float(np.mean(cosl[sel])),
                 frac_lateral=float(np.mean(cosl[sel] < 0.5)))
        if t.p.test == "compression":
            rr = np.hypot(mid[sel, 0], mid[sel, 1]) / (0.5 * t.D)
            o["mean_r_over_R"] = float(np.mean(rr))
            zz = (mid[sel, 2] - np.min(X[:, 2])) / t.L0
            o["frac_end_fifths"] = float(np.mean((zz < 0.2) | (zz > 0.8)))
        else:
            o["frac_central_third"] = float(np.mean(np.abs(mid[sel, 0]) < t.D / 6))  # band |x| < D/6 about the splitting plane
        out[name] = o
    return out


# ---- the table ------------------------------------------------------------------------------------------------

def load_all(results=RESULTS):
    runs = []
    if not os.path.isdir(results):
        return runs
    for fn in sorted(os.listdir(results)):
        if fn.endswith(".json"):
            with open(os.path.join(results, fn)) as f:
                runs.append(json.load(f))
    return runs


def aggregate(runs):
    """rows keyed by (candidate, n, compression platen friction): compression and brazilian (on the platen of
    PLATENS) over seeds."""
    rows = {}
    for r in runs:
        pf = r["platen_friction"]
        if r["test"] == "brazilian":
            match = [c for c, b in PLATENS.items() if b == pf]
            if not match:
                continue
            pf = match[0]
        rows.setdefault((r["candidate"], r["n_req"], pf), {"compression": [], "brazilian": []})[r["test"]].append(r)
    return rows


def _ms(vals):
    v = np.array([x if x is not None else math.nan for x in vals], float)
    if not np.all(np.isfinite(v)):
        return math.nan, math.nan
    if len(v) == 0:
        return math.nan, math.nan
    return float(v.mean()), (float(v.std(ddof=1) / v.mean()) if len(v) > 1 else 0.0)


def _fmt(m, cv, nd=2):
    if not np.isfinite(m):
        return "-"
    return f"{m:.{nd}f}" + (f" ±{100 * cv:.0f}%" if cv else "")


def _opts_text(o):
    return ", ".join(f"{k}={v}" for k, v in o.items()) or "(none: the paper's law)"


def table_rows(runs):
    """One row per (candidate, N, platen friction) with both tests: means and seed spreads (coefficient of
    variation); the ratio per seed is fc'(seed)/ft(seed)."""
    rows = []
    for (cand, n, pf), d in sorted(aggregate(runs).items(), key=lambda kv: (kv[0][1], list(CANDIDATES).index(kv[0][0]) if kv[0][0] in CANDIDATES else 99, -kv[0][2])):
        C = {r["seed"]: r for r in d["compression"]}
        B = {r["seed"]: r for r in d["brazilian"]}
        seeds = sorted(set(C) & set(B))
        if not seeds:
            continue
        fc = [C[s]["fc_MPa"] for s in seeds]
        ft = [B[s]["ft_MPa"] for s in seeds]
        ok = all(C[s]["failed"] for s in seeds) and all(B[s]["failed"] for s in seeds)
        c0 = C[seeds[0]]
        rows.append(dict(candidate=cand, options=c0["options"], n=n, seeds=seeds, platen_friction=pf, platen_friction_b=B[seeds[0]]["platen_friction"],
                         platen_young=c0["platen_young"],
                         platen_kn=c0["platen_kn_median"], bond_kn=c0["bond_kn_median"],
                         fc=_ms(fc), ft=_ms(ft), ratio=_ms([a / b for a, b in zip(fc, ft)]), E=_ms([C[s]["E_GPa"] for s in seeds]),
                         Z=_ms([C[s]["coordination"] for s in seeds]),
                         steps=(_ms([C[s]["steps"] for s in seeds])[0], _ms([B[s]["steps"] for s in seeds])[0]),
                         wall=(_ms([C[s]["wall_s"] for s in seeds])[0], _ms([B[s]["wall_s"] for s in seeds])[0]),
                         failed=ok, stops=sorted({C[s]["stop_reason"] for s in seeds} | {B[s]["stop_reason"] for s in seeds}),
                         ev_c=[C[s]["events"] for s in seeds], ev_b=[B[s]["events"] for s in seeds]))
    return rows


def markdown_table(rows):
    head = ("| candidate | options | N | seeds | platen friction [deg] / E [GPa] / median kn platen : bond | fc' [MPa] | ft [MPa] | fc'/ft | "
            "E [GPa] | bonds/sphere | steps C / B | wall [s] C / B | post-peak drop in both |\n|" + "---|" * 14)
    out = [head]
    for r in rows:
        kn = f"{r['platen_kn'] / r['bond_kn']:.2f}" if np.isfinite(r["platen_kn"]) else "-"
        out.append(f"| {r['candidate']} | {_opts_text(r['options'])} | {r['n']} | {len(r['seeds'])} | {r['platen_friction']:g}{'' if r['platen_friction_b'] == r['platen_friction'] else ' (B: %g)' % r['platen_friction_b']} / {r['platen_young'] / 1e9:g} / {kn} | "
                   f"{_fmt(*r['fc'], 1)}{'' if r['failed'] else ' (no failure: not a strength)'} | {_fmt(*r['ft'], 2)} | {_fmt(*r['ratio'], 1)} | {_fmt(*r['E'], 1)} | {r['Z'][0]:.1f} | "
                   f"{r['steps'][0]:.0f} / {r['steps'][1]:.0f} | {r['wall'][0]:.0f} / {r['wall'][1]:.0f} | "
                   f"{'yes' if r['failed'] else 'NO: ' + '; '.join(s for s in r['stops'] if not s.startswith('stress fell'))} |")
    return "\n".join(out)


def events_table(rows, names):
    """Break events before the peak for the named candidates (seed means)."""
    out = ["| candidate | N | platen friction | test | bonds broken before the peak [% of bonds] | in tension [%] | "
           "mean abs cos(bond, load axis) | perpendicular-ish (abs cos < 0.5) [%] | where |\n|" + "---|" * 9]
    for r in rows:
        if r["candidate"] not in names:
            continue
        for test, evs in (("compression", r["ev_c"]), ("brazilian", r["ev_b"])):
            pre = [e.get("pre_peak", {}) for e in evs if e.get("pre_peak", {}).get("n")]
            if not pre:
                continue
            g = lambda k: float(np.mean([e[k] for e in pre]))  # noqa: E731
            where = (f"mean r/R {g('mean_r_over_R'):.2f} (uniform 0.67); end fifths {100 * g('frac_end_fifths'):.0f}% (volume 40%)" if test == "compression"
                     else f"in the band abs(x) < D/6 about the loaded plane: {100 * g('frac_central_third'):.0f}%")
            out.append(f"| {r['candidate']} | {r['n']} | {r['platen_friction']:g} | {test} | {100 * g('frac_of_bonds'):.1f} | {100 * g('frac_tension'):.0f} | "
                       f"{g('mean_cos_load'):.2f} | {100 * g('frac_lateral'):.0f} | {where} |")
    return "\n".join(out)


# Platen pairs (compression, splitting) of a row: frictional 30 deg for both; "frictionless": 0 deg in compression,
# 5 deg in splitting, because on frictionless walls the disc escapes sideways as a rigid body at 0.02 MPa
# (measured: plain__brazilian__n800__s1__pf0.json) while 5 and 30 deg give the same ft within 1 %.
PLATENS = {30.0: 30.0, 0.0: 5.0}

# the study: (candidates, N, seeds, compression platen frictions), in the order it runs
PLAN = [
    (["plain", "range1.2", "weibull2", "weibull1", "roll0.3", "roll1.0", "conf0.5", "conf1.0-signed", "conf1.2-signed", "conf2.0-signed",
      "conf2.0-signed-cap3", "conf1.5-signed-cap4", "conf1.0-signed-weibull1", "roll1.0-weibull1", "conf1.0-signed-roll1.0-weibull1"], 800, [1], [30.0]),
    (["plain", "weibull1", "roll1.0", "conf1.0-signed", "conf1.5-signed-cap4", "conf2.0-signed", "conf1.0-signed-weibull1", "roll1.0-weibull1",
      "conf1.0-signed-roll1.0-weibull1"], 800, [1], [0.0]),
    (["plain", "conf1.0-signed-weibull1"], 2000, [1, 2, 3], [30.0, 0.0]),
    (["plain", "conf1.0-signed-weibull1"], 10000, [1], [30.0]),
]


def study(plan=PLAN, results=RESULTS, only_n=None):
    for cands, n, seeds, pfs in plan:
        if only_n and n not in only_n:
            continue
        for cand in cands:
            for pf in pfs:
                for seed in seeds:
                    run(cand, "compression", n=n, seed=seed, platen_friction=pf, results=results)
                    run(cand, "brazilian", n=n, seed=seed, platen_friction=PLATENS[pf], results=results)


def _row(rows, cand, n, pf):
    for r in rows:
        if r["candidate"] == cand and r["n"] == n and r["platen_friction"] == pf:
            return r
    return None


def platen_table(rows, n=800):
    out = ["| candidate | fc' frictional (30 deg) [MPa] | fc' frictionless (0 deg) [MPa] | change | fc'/ft frictional | fc'/ft frictionless |",
           "|---|---|---|---|---|---|"]
    for cand in CANDIDATES:
        a, b = _row(rows, cand, n, 30.0), _row(rows, cand, n, 0.0)
        if not (a and b):
            continue
        fa, fb = a["fc"][0], b["fc"][0]
        na = "" if a["failed"] else " (no failure)"
        nb = "" if b["failed"] else " (no failure)"
        out.append(f"| {cand} | {fa:.1f}{na} | {fb:.1f}{nb} | {100 * (fb / fa - 1):+.0f}% | {a['ratio'][0]:.1f} | {b['ratio'][0]:.1f} |")
    return "\n".join(out)


def cost_table(rows, base="plain"):
    """Cost per step (wall / steps) and per test relative to the plain law, same N and platens."""
    out = ["| candidate | N | platen friction | wall per step C / B [ms] | steps C / B | cost per test vs plain C / B |", "|---|---|---|---|---|---|"]
    for r in rows:
        p = _row(rows, base, r["n"], r["platen_friction"])
        if not p or r["candidate"] == base:
            continue
        ps = [r["wall"][k] / r["steps"][k] * 1e3 for k in (0, 1)]
        rel = [r["wall"][k] / p["wall"][k] for k in (0, 1)]
        out.append(f"| {r['candidate']} | {r['n']} | {r['platen_friction']:g} | {ps[0]:.2f} / {ps[1]:.2f} | {r['steps'][0]:.0f} / {r['steps'][1]:.0f} | "
                   f"{rel[0]:.2f}x / {rel[1]:.2f}x |")
    return "\n".join(out)


DOC = os.path.join(REPO, "docs", "strength_ratio.md")
CMD = "/usr/bin/python3 scripts/strength_ratio.py"


def write_doc(path=DOC, results=RESULTS):
    runs = load_all(results)
    rows = table_rows(runs)
    best = "conf1.0-signed-weibull1"
    txt = [f"""# Strength ratio fc'/ft of the bonded-sphere law (issue 10)

Every number on this page is written by `{CMD}` (the study: runs the plan in `py/yade_concrete/ratio.py`,
keeps one JSON per run in `results/strength_ratio/`, resumable) or `{CMD} --table-only` (this page from the
kept runs). Grade C25 provisional material (params.PROVISIONAL: young 25.76 GPa, T = C = 15.06 MPa, nu_c 0.2,
mu 30 deg), R = 2 mm, bond range 1.5 unless stated, strain rate 0.5/s, damping 0.4, the scenes of
py/yade_concrete/scene.py (compression H = 2D, splitting disc L = 0.5D with flattened strips). ft is the
splitting strength 2P/(pi L D). A run "fails" when the platen stress falls below half the peak after it;
a compression run that reaches the strain limit 0.01 has no strength (marked). Platens are YADE walls of
FrictMat (young = platen E, poisson 0.3); "median kn platen : bond" is the median normal stiffness of the
wall-sphere contacts over that of the bonds at the start. Seeds: packing seed (and Weibull seed). Spreads are
the coefficient of variation over seeds. Wall times were measured on a 2-core machine shared with other
jobs: read them as indicative, the step counts as exact.

## The table
""", markdown_table(rows), """

Candidates (options as in `ratio.CANDIDATES`; Python name -> C++): `confinement_factor` beta ->
`Law2.confinementFactor` with a `ConcreteConfinement` engine: a bond's tensile and cohesive limits
+ beta Rmin^2 sigma_m, sigma_m = the smaller of the two particles' mean stresses (previous step);
`confinement_signed` -> `ConcreteConfinement.signedStress`: sigma_m counts tensile contact forces with their
sign (default: compressive forces only); `confinement_cap` -> `Law2.confinementCap`: gain <= cap x limit;
`weibull_modulus` m -> `Ip2.weibullModulus`: each bond's limits x a Weibull variate of mean 1;
`rolling_friction` eta, `rolling_stiffness` alpha -> `Law2.rollingFriction`, `Law2.rollingStiffness`:
elastic-plastic rolling moment, kr = alpha ks R1 R2, |M| <= eta Rmin max(Fn, 0) (compressed contacts only);
`bond_range`, `size_spread`: params fields. Each law option is its own template instantiation of the law
(`Law2_ScGeom_ConcretePhys_Concrete::goImpl<TrackEnergy, RecordEvents, Confinement, Rolling>`): off, the
paper's law runs the same code as before.

## Platen friction: where the strength comes from
Same candidates, N = 800, seed 1; compression against frictional (30 deg) and frictionless (0 deg) platens;
the splitting ft of the ratio is the frictional one for the 30 deg column and the 5 deg one for the
frictionless column (on frictionless walls the disc slides out as a rigid body: a 'peak' of 0.02 MPa,
kept as plain__brazilian__n800__s1__pf0.json; 5 and 30 deg give the same ft within 1 %).
""", platen_table(rows), """

## Break events (before the peak, seed means)
From `Law2.breakEvents()` of each run (`ratio.events_summary`): share of all bonds broken before the peak,
mode, orientation (abs cos of the bond to the load axis: 0 = perpendicular to the load; an isotropic set
gives a mean of 0.5 and 50 % below 0.5), position.
""", events_table(rows, {"plain", "weibull1", "roll1.0", "conf1.0-signed", best}), """

## Cost
""", cost_table(rows), "\n"]
    txt.append(conclusions(rows, best))
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write("".join(txt))
    return path


def conclusions(rows, best):
    """The findings, with every figure read from the rows above."""
    g = lambda c, n, pf: _row(rows, c, n, pf)  # noqa: E731
    s = ["\n## What the measurements say\n"]
    p8, p8f = g("plain", 800, 30.0), g("plain", 800, 0.0)
    if p8:
        s.append(f"- **The paper's law alone** (plain, N 800, frictional platens): fc' {p8['fc'][0]:.1f} MPa, ft {p8['ft'][0]:.2f} MPa, "
                 f"fc'/ft {p8['ratio'][0]:.1f}" + (f"; frictionless compression {p8f['fc'][0]:.1f} MPa, fc'/ft {p8f['ratio'][0]:.1f}" if p8f else "") + ".\n")
    p2 = g("plain", 2000, 30.0)
    if p2:
        s.append(f"  At N 2000 ({len(p2['seeds'])} seeds): fc'/ft {_fmt(*p2['ratio'], 1)}.\n")
    b8, b8f, b2, b2f = g(best, 800, 30.0), g(best, 800, 0.0), g(best, 2000, 30.0), g(best, 2000, 0.0)
    if b8:
        s.append(f"- **Best against frictional platens: {best}** (beta 1.0 on the signed mean stress + Weibull m = 1): N 800 fc'/ft "
                 f"{b8['ratio'][0]:.1f}" + (f", N 2000 {_fmt(*b2['ratio'], 1)} (fc' {_fmt(*b2['fc'], 1)}, ft {_fmt(*b2['ft'], 2)}, E {_fmt(*b2['E'], 1)} GPa)" if b2 else "")
                 + ". Against frictionless platens it falls to " + (f"{b8f['ratio'][0]:.1f} (N 800)" if b8f else "-")
                 + (f", {_fmt(*b2f['ratio'], 1)} (N 2000)" if b2f else "") + ": most of its compressive strength is platen confinement.\n")
    return "".join(s)
