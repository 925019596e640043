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
    joint_elements, _radius   Law2.jointElements, Law2.jointRadius                   flat-joint-like bond of N sectors
    clump, clump_overlap      (specimen: params.CLUMP_TEMPLATES)                     each particle a clump of 2-4 spheres
    dense_packing             (specimen: specimen.DENSE)                             slower growth towards close packing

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

from . import measure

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
    # session 3: the platen contacts counted in the particles' mean stress (ConcreteConfinement.allContacts)
    "conf1.0-signed-allc-weibull1": {"confinement_factor": 1.0, "confinement_signed": True, "confinement_all_contacts": True,
                                     "weibull_modulus": 1.0},
    # session 4: the particles' mean stress as their mean contact term times the mean coordination (ConcreteConfinement.perContact)
    "conf1.0-signed-pc-weibull1": {"confinement_factor": 1.0, "confinement_signed": True, "confinement_per_contact": True,
                                   "weibull_modulus": 1.0},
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
    "conf0.8-signed-roll0.3-weibull1": {"confinement_factor": 0.8, "confinement_signed": True, "rolling_friction": 0.3, "rolling_stiffness": 1.0,
                                        "weibull_modulus": 1.0},
    "conf1.0-signed-roll0.3-weibull1": {"confinement_factor": 1.0, "confinement_signed": True, "rolling_friction": 0.3, "rolling_stiffness": 1.0,
                                        "weibull_modulus": 1.0},
    # particle shape (session 2): each particle a rigid clump of overlapping spheres, same volume (params.clump)
    "dimer0.5": {"clump": "dimer", "clump_overlap": 0.5},
    "trimer0.5": {"clump": "trimer", "clump_overlap": 0.5},
    "tetra0.5": {"clump": "tetra", "clump_overlap": 0.5},
    "dimer0.5-weibull1": {"clump": "dimer", "clump_overlap": 0.5, "weibull_modulus": 1.0},
    "tetra0.5-weibull1": {"clump": "tetra", "clump_overlap": 0.5, "weibull_modulus": 1.0},
    "dimer0.5-conf1.0-signed-weibull1": {"clump": "dimer", "clump_overlap": 0.5, "confinement_factor": 1.0, "confinement_signed": True,
                                         "weibull_modulus": 1.0},
    # packing density (session 2): a slower growth towards random close packing (params.dense_packing)
    "dense": {"dense_packing": True},
    # flat-joint-like bonds (session 2): N-sector interfaces carrying moment, breaking element by element, keeping
    # compression and friction after breaking (params.joint_elements, Law2.jointElements)
    "joint4": {"joint_elements": 4, "joint_radius": 1.0},
    "joint8": {"joint_elements": 8, "joint_radius": 1.0},
    "joint4-r0.5": {"joint_elements": 4, "joint_radius": 0.5},
    "joint4-weibull1": {"joint_elements": 4, "joint_radius": 1.0, "weibull_modulus": 1.0},
    # checks of the periodic test only (periodic.py): half the strain rate; the frictionless growth (denser packing)
    "conf1.0-signed-weibull1-rate0.25": {"confinement_factor": 1.0, "confinement_signed": True, "weibull_modulus": 1.0, "strain_rate": 0.25},
    "conf1.0-signed-weibull1-grow0": {"confinement_factor": 1.0, "confinement_signed": True, "weibull_modulus": 1.0, "growth_friction": 0.0},
    "plain-grow0": {"growth_friction": 0.0},
    # session 6: capped ends (params.end_cap): the end layers' bonds never break
    "plain-cap2": {"end_cap": 2.0},
    "conf1.0-signed-weibull1-cap2": {"confinement_factor": 1.0, "confinement_signed": True, "weibull_modulus": 1.0, "end_cap": 2.0},
    "conf1.0-signed-weibull1-cap4": {"confinement_factor": 1.0, "confinement_signed": True, "weibull_modulus": 1.0, "end_cap": 4.0},
}


STUDY_LOADING = {"strain_rate": 0.5, "dt_safety": 0.8, "damping": 0.4, "fast_start": 1.0}


PERIODIC_TESTS = ("compression_periodic", "tension_periodic")  # periodic.TESTS: no platens, so no __pf in the run name


def run_name(cand, test, n, seed, pf):
    return f"{cand}__{test}__n{n}__s{seed}" + ("" if pf is None else f"__pf{pf:g}")


def run_path(cand, test, n, seed, pf, results=RESULTS):
    return os.path.join(results, run_name(cand, test, n, seed, pf) + ".json")


def test_candidate(cand, test):
    """The candidate whose run stands for cand in this test: capped ends (params.end_cap) belong to the compression
    test only, so the splitting run of "<base>-capN" is the base candidate's (same material, same law options)."""
    from . import params as P

    opts = CANDIDATES.get(cand, {})
    rest = P.for_test(opts, test)
    return cand if rest == opts else next(c for c, o in CANDIDATES.items() if o == rest)


def run(cand, test, n=800, seed=1, platen_friction=30.0, options=None, results=RESULTS, force=False, timeout=3600):
    """One run in a fresh process; returns its result dict (read from the JSON if it exists already)."""
    if options is None:
        cand = test_candidate(cand, test)
    if test in PERIODIC_TESTS:
        platen_friction = None  # no platens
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
    env = dict(os.environ, OMP_NUM_THREADS="1")  # one thread: the machine is shared (and runs are reproducible)
    r = subprocess.run(["/usr/bin/python3", "-c", code, json.dumps(job)], capture_output=True, text=True, timeout=timeout, env=env)
    if r.returncode != 0 or not os.path.isfile(path):
        raise RuntimeError(f"run {run_name(cand, test, n, seed, platen_friction)} failed ({r.returncode}): {r.stderr[-3000:]}")
    with open(path) as f:
        res = json.load(f)
    key = next(k for k in ("fc_MPa", "ft_MPa", "ft_direct_MPa") if k in res)
    print(f"[ratio] {run_name(cand, test, n, seed, platen_friction)}: "
          f"{key[:-4]} = {res[key]:.3f} MPa, {res['stop_reason']}, "
          f"{res['steps']} steps, {time.time() - t0:.0f} s", flush=True)
    return res


def _worker(job):
    from yade import O
    import yade.wrapper as w

    from . import params as P, scene

    opts = job["options"]
    # every option is a params field (params.LAW_OPTIONS for the law's): the scene applies them
    # the material is pinned to the provisional C25 set: a calibration/C25.json written meanwhile must not change
    # the material in the middle of a study (measured: it did, at 08:28, and those runs were redone)
    mat = dict(P.PROVISIONAL["C25"], **P.COMMON)
    mat.update({k: v for k, v in opts.items() if k in mat})
    # the study's loading is pinned (strain rate 0.5/s, dt_safety 0.8, damping 0.4: every run of the table), not taken
    # from the default preset, which may change with the speed-accuracy study
    loading = {k: opts.get(k, v) for k, v in STUDY_LOADING.items()}
    if job["test"] == "surface_stress":
        return surface_worker(job, mat, loading)
    if job["test"] in PERIODIC_TESTS:  # the platen-free material test (periodic.py), the same material and loading
        from . import periodic

        return periodic.study_worker(job, mat, loading)
    p = P.resolve(test=job["test"], n=job["n"], seed=job["seed"], platen_friction=job["platen_friction"], plots=False, progress=False,
                  grade="C25", calibration=P.PROVISIONAL_NAME, **dict(dict(opts, **loading), **mat))
    t0 = time.time()
    t = scene.LabTest(p, out=None, verbose=False)
    build_s = time.time() - t0
    kn_platen = [I.phys.kn for I in O.interactions if I.isReal and (I.id1 in t.platens or I.id2 in t.platens)]
    res = scene.run(t, max_steps=400000)
    res = {k: v for k, v in res.items() if not isinstance(v, np.ndarray)}
    res.update(candidate=job["candidate"], options=opts, n_req=job["n"], material=mat, calibrated=False, build_s=build_s, platen_friction=p.platen_friction, platen_young=p.platen_young,
               platen_kn_median=float(np.median(kn_platen)) if kn_platen else math.nan, bond_kn_median=float(np.median(t.bond_kn)),
               threads=O.numThreads, failed=measure.dropped(res["stop_reason"]), capped_bonds=int(t.capped), bonds0=int(len(t.pairs)))
    res["events"] = events_summary(t, res)
    res["curve"] = {k: [float(x) for x in t.series[k][:: max(1, len(t.series[k]) // 200)]] for k in ("strain", "stress", "broken_total")}
    with open(job["path"] + ".tmp", "w") as f:
        json.dump(res, f, indent=1, default=float)
    os.replace(job["path"] + ".tmp", job["path"])


SURFACE_MARGIN = 2.5  # radii: a sphere whose centre is this close to the lateral surface / an end face is "side" / "end"


def surface_worker(job, mat, loading):
    """The confinement engine's mean stress by region of a loaded cylinder (compression): every 1000 steps up to the
    end, the mean over the core / side / end spheres of sigma_m / (sigma_axial / 3) and of the contacts counted
    (ConcretePhys interactions). In a continuum under uniaxial compression sigma_m = sigma / 3 everywhere."""
    from yade import O

    from . import params as P, scene

    opts = job["options"]
    p = P.resolve(test="compression", n=job["n"], seed=job["seed"], platen_friction=job["platen_friction"], plots=False, progress=False,
                  grade="C25", calibration=P.PROVISIONAL_NAME, **dict(dict(opts, **loading), **mat))
    t = scene.LabTest(p, out=None, verbose=False)
    ids = np.array(t.ids)
    pos = np.array([O.bodies[int(i)].state.pos for i in ids])
    R = p.radius
    side = np.hypot(pos[:, 0], pos[:, 1]) > t.D / 2 - SURFACE_MARGIN * R
    end = (pos[:, 2] < SURFACE_MARGIN * R) | (pos[:, 2] > t.H - SURFACE_MARGIN * R)
    groups = {"core": ~side & ~end, "side": side & ~end, "end": end}
    samples = []
    while not t.finished and O.iter < 400000:
        O.run(1000, True)
        stress = t.series["stress"][-1]
        if t.finished or not stress > 0:
            continue
        ms = np.array(t.confinement.meanStress)[ids]
        z = np.zeros(len(O.bodies))
        for I in O.interactions:
            if type(I.phys).__name__ == "ConcretePhys":
                z[I.id1] += 1
                z[I.id2] += 1
        z = z[ids]
        samples.append(dict(step=O.iter, stress_MPa=stress / 1e6, peak_MPa=t.peak / 1e6,
                            sigma_m_over_third={g: float(ms[m].mean() / (stress / 3)) for g, m in groups.items()},
                            contacts={g: float(z[m].mean()) for g, m in groups.items()}))
    if not t.finished:
        t.finish("step limit 400000")
    res = dict(candidate=job["candidate"], options=opts, n_req=job["n"], seed=job["seed"], platen_friction=p.platen_friction, material=mat,
               margin_radii=SURFACE_MARGIN, spheres={g: int(m.sum()) for g, m in groups.items()}, samples=samples,
               fc_MPa=t.peak / 1e6, stop_reason=t.result["stop_reason"], steps=O.iter)
    with open(job["path"] + ".tmp", "w") as f:
        json.dump(res, f, indent=1, default=float)
    os.replace(job["path"] + ".tmp", job["path"])


def surface_stress(cands=("conf1.0-signed-weibull1", "conf1.0-signed-pc-weibull1"), n=2000, seed=1, platen_friction=0.0, results=RESULTS):
    """surface_worker for these candidates (results/strength_ratio/<cand>__surface_stress__n..__s..__pf...json)."""
    return [run(c, "surface_stress", n=n, seed=seed, platen_friction=platen_friction, results=results) for c in cands]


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
                r = json.load(f)
            if "candidate" in r and "samples" not in r:  # runs only (not bench.json, not surface_worker's)
                runs.append(r)
    return runs


def aggregate(runs):
    """rows keyed by (candidate, n, compression platen friction): compression and brazilian (on the platen of
    PLATENS) over seeds."""
    rows = {}
    for r in runs:
        if r["test"] not in ("compression", "brazilian"):  # the periodic tests have their own table (periodic_rows)
            continue
        pf = r["platen_friction"]
        if r["test"] == "brazilian":
            match = [c for c, b in PLATENS.items() if b == pf]
            if not match:
                continue
            pf = match[0]
        rows.setdefault((r["candidate"], r["n_req"], pf), {"compression": [], "brazilian": []})[r["test"]].append(r)
    for (cand, n, pf), d in rows.items():  # capped ends: the splitting runs are the base candidate's (test_candidate)
        base = test_candidate(cand, "brazilian")
        if base != cand and not d["brazilian"]:
            d["brazilian"] = rows.get((base, n, pf), {}).get("brazilian", [])
    return rows


def _ms(vals):
    v = np.array([x if x is not None else math.nan for x in vals], float)
    if not np.all(np.isfinite(v)):
        return math.nan, math.nan
    if len(v) == 0:
        return math.nan, math.nan
    return float(v.mean()), (float(v.std(ddof=1) / v.mean()) if len(v) > 1 else 0.0)


def _se(values):
    """Standard error of the mean (nan for fewer than two values)."""
    v = np.asarray(values, float)
    return float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan


def _fmt(m, cv, nd=2):
    if not np.isfinite(m):
        return "-"
    return f"{m:.{nd}f}" + (f" ±{100 * cv:.0f}%" if cv else "")


def _opts_text(o):
    return ", ".join(f"{k}={v}" for k, v in o.items()) or "(none: the paper's law)"


def _drop(r):
    """Lowest stress after the peak / peak (from the kept, thinned curve): 1 = no drop."""
    st = np.asarray(r["curve"]["stress"], float)
    k = int(np.argmax(st))
    return float(st[k:].min() / st[k]) if st[k] > 0 else math.nan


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
                         phi=_ms([1 - C[s]["porosity"] for s in seeds]),
                         spp=C[seeds[0]].get("spheres_per_particle", 1.0), bpp=_ms([C[s].get("bonds_per_particle", C[s]["coordination"]) for s in seeds]),
                         steps=(_ms([C[s]["steps"] for s in seeds])[0], _ms([B[s]["steps"] for s in seeds])[0]),
                         wall=(_ms([C[s]["wall_s"] for s in seeds])[0], _ms([B[s]["wall_s"] for s in seeds])[0]),
                         failed=ok, failed_c=all(C[s]["failed"] for s in seeds), failed_b=all(B[s]["failed"] for s in seeds), drop=(_ms([_drop(C[s]) for s in seeds])[0], _ms([_drop(B[s]) for s in seeds])[0]), stops=sorted({C[s]["stop_reason"] for s in seeds} | {B[s]["stop_reason"] for s in seeds}),
                         ev_c=[C[s]["events"] for s in seeds], ev_b=[B[s]["events"] for s in seeds]))
    return rows


def markdown_table(rows):
    head = ("| candidate | options | N | seeds | platen friction [deg] / E [GPa] / median kn platen : bond | fc' [MPa] | ft [MPa] | fc'/ft | "
            "E [GPa] | bonds/sphere (per particle; spheres per particle) | solid fraction C | steps C / B | wall [s] C / B | lowest post-peak stress / peak C / B | post-peak drop in both |\n|" + "---|" * 16)
    out = [head]
    for r in rows:
        kn = f"{r['platen_kn'] / r['bond_kn']:.2f}" if np.isfinite(r["platen_kn"]) else "-"
        out.append(f"| {r['candidate']} | {_opts_text(r['options'])} | {r['n']} | {len(r['seeds'])} | {r['platen_friction']:g}{'' if r['platen_friction_b'] == r['platen_friction'] else ' (B: %g)' % r['platen_friction_b']} / {r['platen_young'] / 1e9:g} / {kn} | "
                   f"{_fmt(*r['fc'], 1)}{'' if r['failed_c'] else ' (no failure: not a strength)'} | {_fmt(*r['ft'], 2)}{'' if r['failed_b'] else ' (no failure)'} | {_fmt(*r['ratio'], 1)} | {_fmt(*r['E'], 1)} | {r['Z'][0]:.1f}{'' if r['spp'] == 1 else ' (%.1f; %g)' % (r['bpp'][0], r['spp'])} | {r['phi'][0]:.3f} | "
                   f"{r['steps'][0]:.0f} / {r['steps'][1]:.0f} | {r['wall'][0]:.0f} / {r['wall'][1]:.0f} | {r['drop'][0]:.2f} / {r['drop'][1]:.2f} | "
                   f"{'yes' if r['failed'] else 'NO: ' + '; '.join(s for s in r['stops'] if not measure.dropped(s))} |")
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
    (["conf0.8-signed-roll0.3-weibull1", "conf1.0-signed-roll0.3-weibull1"], 800, [1], [30.0, 0.0]),
    (["plain", "conf1.0-signed-weibull1"], 2000, [1, 2, 3], [30.0, 0.0]),
    (["plain", "conf1.0-signed-weibull1"], 10000, [1], [30.0]),
    # session 2: particle shape (clumps), screened at N 800, one seed, both platens
    (["dimer0.5"], 800, [1], [30.0, 0.0]),
    (["joint4", "dense", "dimer0.5-conf1.0-signed-weibull1"], 800, [1], [30.0, 0.0]),
    (["dimer0.5"], 2000, [1, 2, 3], [30.0, 0.0]),
    (["spread0.3", "tetra0.5"], 800, [1], [30.0, 0.0]),
    # session 4: the mean-field mean stress (perContact), against the surface bias of surface_stress()
    (["conf1.0-signed-pc-weibull1"], 800, [1], [30.0, 0.0]),
    # session 6: capped ends (params.end_cap), the guard of issue 10 (frictional against frictionless platens)
    (["plain-cap2", "conf1.0-signed-weibull1-cap2", "conf1.0-signed-weibull1-cap4"], 800, [1], [30.0, 0.0]),
    (["plain-cap2", "conf1.0-signed-weibull1-cap2"], 2000, [1, 2, 3], [30.0, 0.0]),
    (["conf1.0-signed-weibull1-cap2"], 10000, [1], [0.0, 30.0]),
    (["conf1.0-signed-weibull1-cap2"], 2000, [4, 5, 6], [30.0, 0.0]),
    # session 7: the capped best candidate at N 10,000 on two more seeds (the seed spread at the paper's resolution)
    (["conf1.0-signed-weibull1-cap2"], 10000, [2, 3], [0.0, 30.0]),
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


# the platen-free material test (periodic.py): (candidates, N, seeds, tests), in the order it runs
PERIODIC_PLAN = [
    (["plain", "conf1.0-signed-weibull1"], 2000, [1, 2, 3], ["compression_periodic"]),
    # the other candidates have cylinder runs at N 800 only (seed 1): compared there, with plain and the best at N 800 too
    (["plain", "weibull1", "conf1.0-signed", "roll1.0-weibull1", "conf1.0-signed-weibull1"], 800, [1], ["compression_periodic"]),
    # direct tension (ft_direct) of the same cells
    (["plain", "conf1.0-signed-weibull1"], 2000, [1, 2, 3], ["tension_periodic"]),
    # checks: seed spread at N 800, cell size (N 10000), strain rate, packing density (frictionless growth)
    (["conf1.0-signed-weibull1"], 800, [2, 3], ["compression_periodic"]),
    (["plain"], 10000, [1], ["compression_periodic"]),
    (["conf1.0-signed-weibull1-rate0.25"], 800, [1], ["compression_periodic"]),
    (["plain-grow0", "conf1.0-signed-weibull1-grow0"], 2000, [1], ["compression_periodic"]),
]


def study_periodic(plan=PERIODIC_PLAN, results=RESULTS, only_n=None):
    core_bonds(results=results)
    for cands, n, seeds, tests in plan:
        if only_n and n not in only_n:
            continue
        for cand in cands:
            for test in tests:
                for seed in seeds:
                    run(cand, test, n=n, seed=seed, results=results)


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
        na = "" if a["failed_c"] else " (no failure)"
        nb = "" if b["failed_c"] else " (no failure)"
        out.append(f"| {cand} | {fa:.1f}{na} | {fb:.1f}{nb} | {100 * (fb / fa - 1):+.0f}% | {a['ratio'][0]:.1f} | {b['ratio'][0]:.1f} |")
    return "\n".join(out)


def cost_table(rows, base="plain"):
    """Cost per step (wall / steps) and per test relative to the plain law, same N and platens."""
    out = ["| candidate | N | platen friction | wall per step C / B [ms] | per step vs plain C / B | steps C / B | cost per test vs plain C / B |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        p = _row(rows, base, r["n"], r["platen_friction"])
        if not p or r["candidate"] == base:
            continue
        ps = [r["wall"][k] / r["steps"][k] * 1e3 for k in (0, 1)]
        rel = [r["wall"][k] / p["wall"][k] for k in (0, 1)]
        pp = [ps[k] / (p["wall"][k] / p["steps"][k] * 1e3) for k in (0, 1)]
        out.append(f"| {r['candidate']} | {r['n']} | {r['platen_friction']:g} | {ps[0]:.2f} / {ps[1]:.2f} | {pp[0]:.2f}x / {pp[1]:.2f}x | "
                   f"{r['steps'][0]:.0f} / {r['steps'][1]:.0f} | "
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
(`Law2_ScGeom_ConcretePhys_Concrete::goImpl<TrackEnergy, RecordEvents, Confinement, Rolling>`, and
`goJoint<TrackEnergy, RecordEvents>` for `joint_elements`): off, the paper's law runs the same code as before.
Session 2's options (`clump`, `dense_packing`, `joint_elements`) are described in the section at the end.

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
""", events_table(rows, {"plain", "weibull1", "roll1.0", "conf1.0-signed", best, "dimer0.5", "tetra0.5", "joint4", "dense"}), """

## Cost
""", bench_table(results), """

From the study runs themselves (wall times on the shared machine, noisy: read the bench above for the
per-step cost):
""", cost_table(rows), "\n"]
    txt.append(conclusions(rows, best))
    txt.append(session2(rows))
    txt.append(periodic_section(runs, rows, results, best))
    txt.append(session3(rows, best))
    txt.append(session4(rows, best, results))
    txt.append(session6(runs, rows))
    txt.append(session7(runs, rows))
    txt.append(grade_goal(cal_dir=SESSION9_GRADES))
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write("".join(txt))
    return path


def session3(rows, best):
    """Session 3: the end-layer hypothesis (allContacts) and where issue 10 stands; figures read from the rows."""
    def fc(c, pf):
        r = _row(rows, c, 800, pf)
        return None if r is None else r["fc"][0]

    def ends(c, pf):
        r = _row(rows, c, 800, pf)
        return None if r is None else 100 * float(np.mean([e["pre_peak"]["frac_end_fifths"] for e in r["ev_c"]]))

    allc = "conf1.0-signed-allc-weibull1"
    a, b = fc(allc, 0.0), fc(best, 0.0)
    ea, eb = ends(allc, 0.0), ends(best, 0.0)
    if None in (a, b, ea, eb):
        return "\n## Session 3\n(the allContacts run is missing)\n"
    return f"""
## Session 3: the end layer, and where issue 10 stands

**Is the frictionless loss our confinement's blind spot at the ends?** `ConcreteConfinement` counted only
ConcretePhys contacts, so a sphere touching a platen missed its largest force and looked less confined than its
neighbours. `confinement_all_contacts` (`ConcreteConfinement.allContacts`, test
`test_mean_stress_counts_the_platen_when_asked`) counts the platen contacts too (branch R - u). Against
frictionless platens (N 800, seed 1) {allc} gives fc' {a:.1f} MPa against {b:.1f} without it, with
{ea:.0f} % of the pre-peak breaks in the end fifths against {eb:.0f} %: the breaks move a little away from the ends,
the strength does not move. The end layer's weakness is not in how its stress is counted; it is the rough, free end
of a bonded packing under a rigid frictionless plate, which the platen-free cell above does not have.

**Where this leaves issue 10.** The periodic cell is the platen-free measure of the material: for the paper's law
and for {best} it is at or above the frictional cylinder, far above the frictionless one, so the frictional
cylinder does not owe its strength to platen confinement and the frictionless cylinder under-measures by end
crushing. The issue's guard in its letter (the same fc' against frictional and frictionless platens within a stated
spread) is still not met: the two cylinders differ by the amounts in the table above. With frictional platens as
in the lab, {best} is the model the calibration uses (calibration/README.md, session 3), and the README says which
model matches which numbers.
"""


def _surface_runs(results):
    out = {}
    if os.path.isdir(results):
        for fn in sorted(os.listdir(results)):
            if "__surface_stress__" in fn and fn.endswith(".json"):
                with open(os.path.join(results, fn)) as f:
                    r = json.load(f)
                out[r["candidate"]] = r
    return out


def _pre_peak_samples(r):
    """The samples up to the peak (a sample's peak_MPa stops growing once it is passed)."""
    s = r["samples"]
    i = max(range(len(s)), key=lambda k: s[k]["stress_MPa"]) if s else -1
    return s[: i + 1]


def session4(rows, best, results=RESULTS):
    """Session 4: the mean stress of the confinement engine by region (surface_stress) and the mean-field estimate
    (perContact); figures read from the runs."""
    pc = "conf1.0-signed-pc-weibull1"
    surf = _surface_runs(results)
    lines = ["", "## Session 4: is the frictionless loss a surface bias of the mean stress?", "",
             f"`{CMD} --surface-stress` (`ratio.surface_stress`: compression, N 2000, seed 1, frictionless platens, the study's "
             f"material and loading) records the confinement engine's sigma_m by region every 1000 steps: spheres within "
             f"{SURFACE_MARGIN:g} R of the lateral surface (side) or of an end face (end), the rest (core). In a continuum under "
             "uniaxial compression sigma_m = sigma/3 everywhere; the table gives sigma_m / (sigma/3) averaged over the samples up to "
             "the peak (each sphere's sigma_m is its contact sum over its own volume, so the bulk value is about 1/solid fraction), "
             "and the contacts counted per sphere at the first sample.", "",
             "| candidate | spheres core / side / end | sigma_m/(sigma/3) core | side | end | side / core | end / core | contacts core / side / end | fc' [MPa] |",
             "|---|---|---|---|---|---|---|---|---|"]
    ratios = {}
    for cand in (best, pc):
        r = surf.get(cand)
        if not r:
            continue
        pre = _pre_peak_samples(r)
        if not pre:
            continue
        m = {g: float(np.mean([s["sigma_m_over_third"][g] for s in pre])) for g in ("core", "side", "end")}
        z = pre[0]["contacts"]
        ratios[cand] = m
        sp = r["spheres"]
        lines.append(f"| {cand} | {sp['core']} / {sp['side']} / {sp['end']} | {m['core']:.2f} | {m['side']:.2f} | {m['end']:.2f} | "
                     f"{m['side'] / m['core']:.2f} | {m['end'] / m['core']:.2f} | {z['core']:.1f} / {z['side']:.1f} / {z['end']:.1f} | {r['fc_MPa']:.1f} |")
    a30, a0, b30, b0 = _row(rows, pc, 800, 30.0), _row(rows, pc, 800, 0.0), _row(rows, best, 800, 30.0), _row(rows, best, 800, 0.0)
    if best not in ratios or None in (a30, a0, b30, b0):
        lines.append("\n(runs missing: `--surface-stress` and the N 800 rows of " + pc + ")\n")
        return "\n".join(lines) + "\n"
    m = ratios[best]
    lines += ["", f"**What it says.** With the particle's own contact sum, the spheres of the lateral surface look "
              f"{100 * (1 - m['side'] / m['core']):.0f} % and those of the ends {100 * (1 - m['end'] / m['core']):.0f} % less confined than the core at the "
              "same macroscopic stress: they have fewer contacts, and each carries more force but not enough to make up for the missing ones. "
              "`confinement_per_contact` (`ConcreteConfinement.perContact`, test `test_per_contact_mean_stress_is_the_mean_field_value`) uses "
              "the mean-field estimate instead, the particle's mean contact term times the mean coordination (Rothenburg & Bathurst): "
              + (f"side / core {ratios[pc]['side'] / ratios[pc]['core']:.2f}, end / core {ratios[pc]['end'] / ratios[pc]['core']:.2f}, i.e. the surfaces now "
                 "look more confined than the core. " if pc in ratios else "")
              + f"The strengths (N 800, seed 1): {pc} gives fc' {a30['fc'][0]:.1f} MPa against frictional and {a0['fc'][0]:.1f} against frictionless platens "
              f"({best}: {b30['fc'][0]:.1f} / {b0['fc'][0]:.1f}), ft {a30['ft'][0]:.2f} ({b30['ft'][0]:.2f}), fc'/ft {a30['ratio'][0]:.1f} / {a0['ratio'][0]:.1f} "
              f"({b30['ratio'][0]:.1f} / {b0['ratio'][0]:.1f})"
              + (f"; at N 2000 against frictionless platens {surf[pc]['fc_MPa']:.1f} against {surf[best]['fc_MPa']:.1f} MPa" if pc in surf else "")
              + f". Removing the surface bias moves the frictionless fc' by {100 * (a0['fc'][0] / b0['fc'][0] - 1):+.0f} % and the frictional one by "
              f"{100 * (a30['fc'][0] / b30['fc'][0] - 1):+.0f} %: the frictionless loss is not in how the engine estimates the stress of the "
              "surface spheres"
              + (f"; the frictional fc' falls with the core's sigma_m, which the option lowers ({ratios[pc]['core']:.2f} against "
                 f"{m['core']:.2f}: the core has more contacts than the mean)" if pc in ratios else "")
              + ". The option stays off by default; the guard of issue 10 is not met by it either.", ""]
    return "\n".join(lines) + "\n"


def conclusions(rows, best):
    """The findings, with every figure read from the rows above (a missing run prints '?')."""
    def v(c, n, pf, key, k=0, nd=1, pct=False):
        r = _row(rows, c, n, pf)
        if r is None:
            return "?"
        x = r[key][k] if isinstance(r[key], tuple) else r[key]
        return f"{x:.{nd}f}"

    def ch(c, key, n=800, pf=30.0, base="plain"):
        a, b = _row(rows, c, n, pf), _row(rows, base, n, pf)
        return "?" if not (a and b) else f"{100 * (a[key][0] / b[key][0] - 1):+.0f}%"

    def ev(c, test, key, n=800, pf=30.0, scale=100, nd=0):
        r = _row(rows, c, n, pf)
        if r is None:
            return "?"
        e = [x.get("pre_peak", {}) for x in (r["ev_c"] if test == "c" else r["ev_b"])]
        e = [x[key] for x in e if key in x]
        return "?" if not e else f"{scale * float(np.mean(e)):.{nd}f}"

    b2, b2f = _row(rows, best, 2000, 30.0), _row(rows, best, 2000, 0.0)
    p2 = _row(rows, "plain", 2000, 30.0)
    s = [f"""
## What the measurements say

**The paper's law alone** (plain) gives fc'/ft = {v('plain', 800, 30.0, 'ratio')} at N 800 and
{v('plain', 2000, 30.0, 'ratio')} at N 2000 against frictional platens ({v('plain', 800, 0.0, 'ratio')} and
{v('plain', 2000, 0.0, 'ratio')} against frictionless ones): a quarter to a third of the lab's 24.2.

**How the two tests fail (break events of the plain law).** Compression: before the peak
{ev('plain', 'c', 'frac_of_bonds', nd=0)} % of all bonds break, {ev('plain', 'c', 'frac_tension')} % of them in
tension, nearly all perpendicular to the load (mean abs cos to the load axis {ev('plain', 'c', 'mean_cos_load', scale=1, nd=2)}; an
isotropic set gives 0.5), spread over the whole specimen (mean r/R {ev('plain', 'c', 'mean_r_over_R', scale=1, nd=2)}, uniform 0.67):
axial micro-cracking, the columns between the cracks then buckle and slide. The compressive load reaches the
lateral bonds as tension by wedging of the spheres, and the peak is the percolation of that distributed
damage. Splitting: only {ev('plain', 'b', 'frac_of_bonds', nd=1)} % of the bonds break before the peak,
{ev('plain', 'b', 'frac_tension')} % in tension, perpendicular to the load, {ev('plain', 'b', 'frac_central_third')} % of
them in the central band: one crack on the loaded plane, a weakest-link failure. The ratio is therefore set by
how much lateral tension the packing makes out of axial compression (the plain packing: 1 / {v('plain', 800, 30.0, 'ratio')}
relative to the splitting test), and a mechanism raises it only if it treats "lateral tension under axial
compression" differently from "tension across the splitting plane".

**Each mechanism, how far it gets and why it stops** (N 800, seed 1, frictional platens unless stated; the
frictionless column of the platen table is the guard against false strength):
- *Bond range 1.2* (fewer bonds per sphere): fc'/ft {v('range1.2', 800, 30.0, 'ratio')}; fewer bonds make the
  wedging worse. MEASURED.md: ranges 1.2-2.5 stay at 3.2-5.4 for CohFrictMat.
- *Weibull strength scatter* (m 2, 1): fc' {ch('weibull2', 'fc')}, {ch('weibull1', 'fc')}; ft {ch('weibull2', 'ft')},
  {ch('weibull1', 'ft')}; fc'/ft {v('weibull2', 800, 30.0, 'ratio')}, {v('weibull1', 800, 30.0, 'ratio')} (frictionless:
  {v('weibull1', 800, 0.0, 'ratio')} against plain {v('plain', 800, 0.0, 'ratio')}). The splitting crack is weakest-link and
  finds the weak bonds; the distributed compressive damage averages over them. It stops because m = 1 is
  already an extreme scatter (coefficient of variation 100 %) and E falls ({v('weibull1', 800, 30.0, 'E')} GPa against
  {v('plain', 800, 30.0, 'E')}).
- *Rolling resistance* (eta 0.3, 1.0, alpha 1): fc' {ch('roll0.3', 'fc')}, {ch('roll1.0', 'fc')}; ft {ch('roll0.3', 'ft')},
  {ch('roll1.0', 'ft')}; fc'/ft {v('roll0.3', 800, 30.0, 'ratio')}, {v('roll1.0', 800, 30.0, 'ratio')}. It is the most
  platen-independent gain (frictionless fc'/ft {v('roll1.0', 800, 0.0, 'ratio')}), but small: the columns resist rolling,
  yet the bonds still fail laterally in tension first (pre-peak breaks {ev('roll1.0', 'c', 'frac_tension')} % tension),
  and the compressed contacts on the loaded diameter of the disc resist rolling too, so ft rises with fc'.
- *Confinement on the compressive-only mean stress* (beta 0.5): fc'/ft {v('conf0.5', 800, 30.0, 'ratio')}, ft
  {ch('conf0.5', 'ft')}: on the loaded diameter of the disc the vertical compression (three times the
  splitting stress) raises the limits of exactly the bonds that split.
- *Confinement on the signed mean stress* (tensile forces count): the splitting plane's mean stress is much
  smaller (horizontal tension offsets vertical compression), so ft grows less: beta 1.0 gives fc'/ft
  {v('conf1.0-signed', 800, 30.0, 'ratio')} (ft {ch('conf1.0-signed', 'ft')}, fc' {ch('conf1.0-signed', 'fc')}). It stops by
  running away: the gain grows with the local mean stress, which grows with the load; in the end zones confined
  by frictional platens the stress is triaxial and at beta 1.2 the specimen never fails (strain limit, no
  drop: not a strength), as the unsigned version at beta 1.0 (coordinator's runs). A cap (cap 3-4 x the limit)
  stops the runaway but then ft gains as much as fc' near the cap: {v('conf2.0-signed-cap3', 800, 30.0, 'ratio')},
  {v('conf1.5-signed-cap4', 800, 30.0, 'ratio')}.
- *Signed confinement + Weibull m 1* ({best}): fc'/ft {v(best, 800, 30.0, 'ratio')} at N 800,
  {_fmt(*b2['ratio'], 1) if b2 else '?'} at N 2000 ({len(b2['seeds']) if b2 else '?'} seeds; fc' {_fmt(*b2['fc'], 1) if b2 else '?'} MPa,
  ft {_fmt(*b2['ft'], 2) if b2 else '?'} MPa, E {_fmt(*b2['E'], 1) if b2 else '?'} GPa), post-peak drop in both tests:
  the two effects add, scatter lowering ft, confinement raising fc'.
- *Rolling resistance + Weibull m 1* (roll1.0-weibull1): fc' {v('roll1.0-weibull1', 800, 30.0, 'fc')} MPa frictional,
  {v('roll1.0-weibull1', 800, 0.0, 'fc')} frictionless, ft {v('roll1.0-weibull1', 800, 30.0, 'ft', nd=2)}: together they double
  fc' (each alone: {ch('roll1.0', 'fc')}, {ch('weibull1', 'fc')}), fc'/ft {v('roll1.0-weibull1', 800, 30.0, 'ratio')}
  / {v('roll1.0-weibull1', 800, 0.0, 'ratio')}, but the splitting test turns ductile: it keeps
  {v('roll1.0-weibull1', 800, 30.0, 'drop', k=1, nd=2)} of its peak at the strain limit 0.004 (no drop to half: no
  failure by the rule). The weak bonds break everywhere and the rolling-resistant contacts keep the broken network
  carrying load, in both tests.
- *Confinement + rolling + Weibull*: conf1.0-signed-roll1.0-weibull1 runs away against frictional platens (no failure)
  and reaches fc'/ft {v('conf1.0-signed-roll1.0-weibull1', 800, 0.0, 'ratio')} against frictionless ones, with a ductile
  splitting test; with eta 0.3: beta 0.8 gives {v('conf0.8-signed-roll0.3-weibull1', 800, 30.0, 'ratio')} /
  {v('conf0.8-signed-roll0.3-weibull1', 800, 0.0, 'ratio')} (frictional / frictionless), beta 1.0
  {v('conf1.0-signed-roll0.3-weibull1', 800, 30.0, 'ratio')} / {v('conf1.0-signed-roll0.3-weibull1', 800, 0.0, 'ratio')}
  (see the table for which of them fail with a drop).

**The guard fails.** Against frictionless platens the same model gives fc' {v(best, 800, 0.0, 'fc')} MPa
(N 800; {_fmt(*b2f['fc'], 1) if b2f else '?'} at N 2000) instead of {v(best, 800, 30.0, 'fc')}, fc'/ft {v(best, 800, 0.0, 'ratio')}
({_fmt(*b2f['ratio'], 1) if b2f else '?'} at N 2000), while the plain law keeps {v('plain', 800, 0.0, 'fc')} of its
{v('plain', 800, 30.0, 'fc')} MPa against frictionless platens. Every
confinement variant loses most of its gain there (platen table): the extra compressive strength is platen
confinement amplified by the pressure-dependent bonds, not a material strength. With frictionless platens
the confinement gain is ~beta sigma_m / T with sigma_m ~ fc'/3 in the whole specimen and ~(2/3) ft on the
splitting plane, which cannot exceed fc'/(2 ft) of the plain law before the same runaway.

**Verdict on issue 10's goal.** fc'/ft >= 20 with E 20-35 GPa and a post-peak drop in both tests is reached
only against frictional (30 deg) platens, by {best}; it does not hold against frictionless platens (spread far
beyond any stated tolerance), so by the issue's guard it is not reached. The best platen-robust gain measured
is from rolling resistance and strength scatter (frictionless fc'/ft {v('roll1.0', 800, 0.0, 'ratio')},
{v('weibull1', 800, 0.0, 'ratio')} against {v('plain', 800, 0.0, 'ratio')}). For the calibration (issue 6): the lab's platens
are unlubricated steel, i.e. frictional; {best} against frictional platens is the only model measured here
that can match fc' and ft of one grade at once, and the README must say that its fc' relies on platen
friction. All options keep fc' and ft linear in T (the gains are proportional to forces), so the scaling
method of the calibration stays valid.

**Cost.** Per step the options add the ConcreteConfinement pass (one loop over the interactions); the table
above gives wall per step and per test. A test of {best} takes more steps than the plain law at the same
material because its fc' is higher at the same E: the strain to the peak is fc'/E. At equal fc' and E (after
calibration, T scaled down) the step count is the plain law's, and the cost per test is the per-step ratio.
Wall times are from a machine shared with other jobs.
"""]
    return "".join(s)


NEW2 = ["dimer0.5", "tetra0.5", "trimer0.5", "joint4", "dense", "spread0.3", "dimer0.5-conf1.0-signed-weibull1"]


def session2(rows):
    """Particle shape, packing density, flat-joint bonds (session 2): figures read from the rows ('?' = not run)."""
    def r_(c, n=800, pf=30.0):
        return _row(rows, c, n, pf)

    def v(c, key, n=800, pf=30.0, k=0, nd=1):
        r = r_(c, n, pf)
        if r is None:
            return "?"
        x = r[key][k] if isinstance(r[key], tuple) else r[key]
        return f"{x:.{nd}f}"

    def ch(c, key, n=800, pf=30.0, base="plain"):
        a, b = r_(c, n, pf), r_(base, n, pf)
        return "?" if not (a and b) else f"{100 * (a[key][0] / b[key][0] - 1):+.0f}%"

    def pfch(c, n=800):
        a, b = r_(c, n, 30.0), r_(c, n, 0.0)
        return "?" if not (a and b) else f"{100 * (b['fc'][0] / a['fc'][0] - 1):+.0f}%"

    def ev(c, test, key, n=800, pf=30.0, scale=100, nd=0):
        r = r_(c, n, pf)
        if r is None:
            return "?"
        e = [x.get("pre_peak", {}) for x in (r["ev_c"] if test == "c" else r["ev_b"])]
        e = [x[key] for x in e if key in x]
        return "?" if not e else f"{scale * float(np.mean(e)):.{nd}f}"

    def bondx(c, n=800, pf=30.0):
        a, b = r_(c, n, pf), r_("plain", n, pf)
        return "?" if not (a and b) else f"{a['bpp'][0] / b['Z'][0]:.1f}x"  # bonds of the specimen / the spheres' (same number of particles)

    def workx(c, n=800, pf=30.0):
        a, b = r_(c, n, pf), r_("plain", n, pf)
        if not (a and b):
            return "?"
        return f"{(a['bpp'][0] / 2) / (b['Z'][0] / 2) * a['steps'][0] / b['steps'][0]:.0f}x"

    def cost(c, n=800, pf=30.0, k=0):
        a, b = r_(c, n, pf), r_("plain", n, pf)
        return "?" if not (a and b) else f"{a['wall'][k] / b['wall'][k]:.1f}x"

    def single(c, test, pf, n=800, seed=1):
        path = run_path(c, test, n, seed, pf)
        if not os.path.isfile(path):
            return "(not run)"
        with open(path) as fh:
            r = json.load(fh)
        k = "fc_MPa" if test == "compression" else "ft_MPa"
        return f"{r[k]:.1f} MPa, {r['stop_reason']} after {r['steps']} steps, {r['wall_s']:.0f} s (results/strength_ratio/{run_name(c, test, n, seed, pf)}.json)"

    cpath = os.path.join(RESULTS, "core_density.json")
    cd = json.load(open(cpath))["fractions"] if os.path.isfile(cpath) else {}
    core = lambda c: f"{cd[c]['core']:.3f}" if c in cd else "?"  # noqa: E731
    core_text = "; ".join(f"{c} {x['total']:.3f} / {x['core']:.3f}" for c, x in cd.items()) or "not measured"

    spread_text = (f"A size spread of 0.3 packs to {v('spread0.3', 'phi', nd=3)}: fc'/ft {v('spread0.3', 'ratio')} / {v('spread0.3', 'ratio', pf=0.0)}."
                   if r_("spread0.3") else "A size spread (candidate spread0.3, in the plan) was not measured in this session.")
    d2, d2f, p2, p2f = r_("dimer0.5", 2000, 30.0), r_("dimer0.5", 2000, 0.0), r_("plain", 2000, 30.0), r_("plain", 2000, 0.0)
    f = lambda r, k, nd=1: _fmt(*r[k], nd) if r else "?"  # noqa: E731
    out = [f"""
## Session 2: particle shape, packing density, flat-joint bonds

Options (all off by default; each measured by the plan rows of `ratio.PLAN`, N 800 seed 1 both platens first):
- `clump` (params; `dimer`, `trimer`, `tetra`) with `clump_overlap` (1 - centre distance / member diameter, 0.5 here):
  each particle is a rigid YADE clump of 2 / 3 / 4 equal overlapping spheres on a segment / triangle / tetrahedron,
  random orientation (seeded), the union's volume that of the sphere it replaces (member radius 0.84 / 0.77 / 0.72 R at
  overlap 0.5; the clump's mass set to density x that volume). The clumps are placed at a third of their size and grown
  jammed in the container exactly like the spheres (specimen.py), so the ends are flat and no two clumps overlap beyond
  jamming; members of one clump never interact, and bonds join members of different clumps by the same rule (T, C x
  Rmin^2 per member pair). "bonds/sphere" counts member spheres; in brackets the bonds per particle and the spheres per
  particle.
- `dense_packing`: the same frictionless growth, 5 x slower (0.2 % per 20 steps, 0.02 % near jamming) and less damped
  (0.3), towards random close packing; `size_spread` 0.3 (radii uniform in R(1 +- 0.3)), a polydisperse packing.
- `joint_elements` N, `joint_radius` (Law2.jointElements, jointRadius; pkg/ConcreteLaw.hpp jointStep): a
  flat-joint-like bond, after Potyondy (2012): every bond is a disc of radius jointRadius x Rmin in the contact plane
  split into N sectors; an element's normal force is kn/N times the normal displacement at its centroid, which
  includes the relative rotation, so the bond carries a bending moment (stiffness kn rc^2/2); each element breaks
  alone when its tension passes T Rmin^2 / N (the bond fails progressively); the shear limit is (bonded share) x C
  Rmin^2 + tan(mu) x (compressive element forces), past it the remaining elements break; a broken element keeps
  compression from the bond's reference, so a broken joint still interlocks, resists rolling and carries friction
  where it was, until it opens by 0.5 Rmin.

**Particle shape.** Dimers: fc' {v('dimer0.5', 'fc')} MPa ({ch('dimer0.5', 'fc')} over plain), ft {v('dimer0.5', 'ft', nd=2)}
({ch('dimer0.5', 'ft')}), fc'/ft {v('dimer0.5', 'ratio')} against frictional platens (plain {v('plain', 'ratio')});
tetrahedral clumps: fc' {v('tetra0.5', 'fc')} ({ch('tetra0.5', 'fc')}), ft {v('tetra0.5', 'ft', nd=2)} ({ch('tetra0.5', 'ft')}),
fc'/ft {v('tetra0.5', 'ratio')}{'' if r_('tetra0.5', pf=0.0) else ' (tetra against frictionless platens and trimers: not run, for their cost)'}. Shape raises both strengths by about the
same factor, so the ratio does not move.
The clumps pack denser (solid fraction {v('dimer0.5', 'phi', nd=3)} and {v('tetra0.5', 'phi', nd=3)} against {v('plain', 'phi', nd=3)})
and carry {v('dimer0.5', 'bpp')} and {v('tetra0.5', 'bpp')} bonds per particle against {v('plain', 'Z')}: a crack has to cut more
bonds per unit area in both tests. The break events say why the ratio stays: before the compressive peak
{ev('dimer0.5', 'c', 'frac_of_bonds')} % (dimers) and {ev('tetra0.5', 'c', 'frac_of_bonds')} % (tetra) of the bonds break,
{ev('dimer0.5', 'c', 'frac_tension')} % and {ev('tetra0.5', 'c', 'frac_tension')} % of them in tension, perpendicular to the load
(mean abs cos {ev('dimer0.5', 'c', 'mean_cos_load', scale=1, nd=2)}, {ev('tetra0.5', 'c', 'mean_cos_load', scale=1, nd=2)}),
all through the specimen: the same axial micro-cracking by wedging as the spheres' (plain: {ev('plain', 'c', 'frac_tension')} %,
{ev('plain', 'c', 'mean_cos_load', scale=1, nd=2)}); the splitting test is again one tensile crack on the loaded plane
({ev('dimer0.5', 'b', 'frac_central_third')} % of the pre-peak breaks in the central band, {ev('dimer0.5', 'b', 'frac_tension')} % tension).
Interlocking of the shapes acts only on broken material, after the bonds have decided the peak. What shape does
change is the platen dependence: against frictionless platens fc' changes by {pfch('dimer0.5')} for dimers, by
{pfch('plain')} for spheres; fc'/ft frictionless {v('dimer0.5', 'ratio', pf=0.0)} against {v('plain', 'ratio', pf=0.0)}. At N 2000 (seeds: {len(d2['seeds']) if d2 else '?'} frictional, {len(d2f['seeds']) if d2f else '?'} frictionless) dimers give
fc' {f(d2, 'fc')} MPa, ft {f(d2, 'ft', 2)} MPa, fc'/ft {f(d2, 'ratio')} against frictional platens and
fc' {f(d2f, 'fc')}, fc'/ft {f(d2f, 'ratio')} against frictionless ones (plain: {f(p2, 'ratio')} and {f(p2f, 'ratio')});
E {f(d2, 'E')} GPa at the same young (25.76 GPa): E scales with young and the strengths do not, so a dimer grade needs
young x {f"{25.0 / d2['E'][0]:.2f}" if d2 else '?'} for E = 25 GPa, which leaves fc'/ft as it is. Cost: {v('dimer0.5', 'spp', nd=0) if r_('dimer0.5') else '?'} spheres per
particle and {bondx('dimer0.5')} the bonds of the spheres (tetra: {v('tetra0.5', 'spp', nd=0) if r_('tetra0.5') else '?'}, {bondx('tetra0.5')}), a smaller
step (member radius), and a higher fc' at the same E: steps C / B {v('dimer0.5', 'steps', nd=0)} / {v('dimer0.5', 'steps', k=1, nd=0)}
(tetra {v('tetra0.5', 'steps', nd=0)} / {v('tetra0.5', 'steps', k=1, nd=0)}) against {v('plain', 'steps', nd=0)} / {v('plain', 'steps', k=1, nd=0)}.
With the work per step about proportional to the interactions, a dimer test costs ~{workx('dimer0.5')} and a
tetra test ~{workx('tetra0.5')} a plain one (compression; the measured walls, on the loaded machine, are
{cost('dimer0.5')} and {cost('tetra0.5')}): dimers are at the 3x budget only once a calibration brings fc' back down
(then the step count is the plain law's and the cost ~{bondx('dimer0.5')}), tetra are beyond it.
Combined with the best model of session 1 (dimer0.5-conf1.0-signed-weibull1), the compression test against
frictionless platens does not fail: {single('dimer0.5-conf1.0-signed-weibull1', 'compression', 0.0)} (spheres: fc'
{v('conf1.0-signed-weibull1', 'fc', pf=0.0)} MPa with a drop): the confinement runs away even without platen
friction. Each member sphere's mean stress is its contact forces over its own volume, and a member has
{v('dimer0.5', 'Z')} bonds against a sphere's {v('plain', 'Z')}, so at the same macroscopic stress the gain
beta Rmin^2 sigma_m is larger relative to the (smaller, T Rmin^2) limit. Not a strength; the splitting and
frictional runs of this combination were not made (the budget went to N 2000).

**Packing density** (solid fractions of the N 800 seed 1 compression packings, whole specimen and core = points more
than 3 radii from every face, by `{CMD} --core-density`: {core_text}). Our frictionless growth already reaches
{core('plain')} in the core of the specimen; the whole specimen is looser by wall layering at the flat ends and the
lateral surface. The 5 x slower growth (`dense`) gives {v('dense', 'phi', nd=3)} against {v('plain', 'phi', nd=3)} (core
{core('dense')} against {core('plain')}), and changes nothing that matters: fc' {v('dense', 'fc')}
({ch('dense', 'fc')}), ft {v('dense', 'ft', nd=2)} ({ch('dense', 'ft')}), fc'/ft {v('dense', 'ratio')} / {v('dense', 'ratio', pf=0.0)}
(frictional / frictionless). {spread_text} Density proper cannot go much further in this container (random close packing of
equal spheres is 0.64); the clumps' higher density (above) comes with their shape and does not move the ratio either.

**Flat-joint-like bonds** (joint4: N 4, radius Rmin). Frictional platens: peak {v('joint4', 'fc')} MPa, ft
{v('joint4', 'ft', nd=2)}, fc'/ft {v('joint4', 'ratio')}, but the compression test does not fail: after the peak the stress
stays above {v('joint4', 'drop', nd=2)} of it up to the strain limit, with a plateau and re-hardening against frictional
platens (not a strength by the issue's rule); frictionless platens: fc' {v('joint4', 'fc', pf=0.0)} ({ch('joint4', 'fc', pf=0.0)} over plain), ft
{v('joint4', 'ft', nd=2, pf=0.0)}, fc'/ft {v('joint4', 'ratio', pf=0.0)} (plain {v('plain', 'ratio', pf=0.0)}), with a drop. Break events
(frictional): before the peak {ev('joint4', 'c', 'frac_of_bonds')} % of the bonds are gone (plain {ev('plain', 'c', 'frac_of_bonds')} %),
only {ev('joint4', 'c', 'frac_tension')} % of them finally in tension: the elements on the opened side of a bent bond break
first, the bond's cohesive share falls with them, and the rest goes in shear (mean abs cos {ev('joint4', 'c', 'mean_cos_load', scale=1, nd=2)}:
inclined bonds). The moment makes the bonds weaker under combined bending and tension, so fc' does not rise; the
kept interfaces carry the broken specimen (the plateau). The splitting crack is unchanged ({ev('joint4', 'b', 'frac_tension')} % tension,
{ev('joint4', 'b', 'frac_central_third')} % in the central band): ft {ch('joint4', 'ft')}. Cost: the same bonds as the plain law,
N elements each per step; steps C / B {v('joint4', 'steps', pf=0.0, nd=0)} / {v('joint4', 'steps', k=1, pf=0.0, nd=0)} frictionless against
{v('plain', 'steps', pf=0.0, nd=0)} / {v('plain', 'steps', k=1, pf=0.0, nd=0)} (frictional: {v('joint4', 'steps', nd=0)}, to the strain limit).

**Where this leaves issue 10.** None of the session-2 mechanisms reaches the goal; measured at N 800 they stay within
fc'/ft {v('joint4', 'ratio', pf=0.0)}-{v('dimer0.5', 'ratio')} (both platens), the plain law's range. They confirm the diagnosis of
session 1: the compressive peak is the percolation of lateral tensile bond breaks made by wedging, the splitting
peak one tensile crack, and a mechanism that strengthens bonds or particles (shape, density, bond section) strengthens
both in proportion. Only mechanisms that treat lateral tension under compression differently from tension across
the splitting plane move the ratio (confinement, strength scatter), and of those the confinement gain is mostly
platen confinement. The one platen-robust effect found here is the dimers' smaller loss of fc' against frictionless
platens ({pfch('dimer0.5', n=2000)} at N 2000 against {pfch('plain', n=2000)} for spheres), worth ~{v('dimer0.5', 'ratio', n=2000, pf=0.0)} against
{v('plain', 'ratio', n=2000, pf=0.0)} frictionless: far from 24. No candidate reached 15 against frictionless platens, so none was run at N 10,000.

Not done (in `CANDIDATES`, not measured): the third seed of dimers at N 2000; trimers; tetra against frictionless
platens; `spread0.3`; the joint variants `joint8`, `joint4-r0.5`, `joint4-weibull1`; the splitting and frictional
runs of dimer0.5-conf1.0-signed-weibull1. A confinement measured per particle (clump) instead of per member sphere
would be the fair test of shape + confinement.
"""]
    return "".join(out)


CORE = ["plain", "dense", "dimer0.5", "tetra0.5"]


def core_density(cands=CORE, n=800, seed=1, results=RESULTS):
    """Solid fraction of the whole compression specimen and of its core (specimen.core_solid_fraction) for the
    packings of these candidates (cached ones are read; a missing one is grown). Writes core_density.json."""
    from . import params as P, specimen

    out = {}
    for c in cands:
        opts = {k: v for k, v in CANDIDATES[c].items() if k in ("size_spread", "clump", "clump_overlap", "dense_packing", "bond_range")}
        pk = specimen.get_packing(P.resolve(test="compression", n=n, seed=seed, **opts), verbose=False)
        out[c] = dict(total=1 - float(pk["porosity"]), core=specimen.core_solid_fraction(pk))
        print(f"[core] {c}: solid fraction {out[c]['total']:.3f}, core {out[c]['core']:.3f}", flush=True)
    with open(os.path.join(results, "core_density.json"), "w") as f:
        json.dump(dict(n=n, seed=seed, margin_radii=3.0, fractions=out), f, indent=1)
    return out


def core_bonds(n=2000, seeds=(1, 2, 3), bond_range=1.5, results=RESULTS):
    """Bonds per sphere of the cylinder compression packings (whole and core, periodic.cylinder_core_bonds), the
    figure the periodic cell is compared with. Writes core_bonds.json; the packings are the study's (cached)."""
    from . import params as P, periodic, specimen

    out = {}
    for s in seeds:
        pk = specimen.get_packing(P.resolve(test="compression", n=n, seed=s), verbose=False)
        out[str(s)] = periodic.cylinder_core_bonds(pk, bond_range)
    res = dict(n=n, bond_range=bond_range, margin_radii=3.0, seeds=out, whole=float(np.mean([v["whole"] for v in out.values()])),
               core=float(np.mean([v["core"] for v in out.values()])))
    os.makedirs(results, exist_ok=True)
    with open(os.path.join(results, "core_bonds.json"), "w") as f:
        json.dump(res, f, indent=1)
    return res


# ---- the platen-free material test (periodic cell) ----------------------------------------------------------------

def periodic_rows(runs, rows):
    """One row per (candidate, N, periodic test): the periodic runs over seeds beside the cylinder rows of the same
    candidate and N (frictional 30 deg and frictionless 0 deg platens) and the splitting ft (30 deg) of the same seeds."""
    per = {}
    split = {}
    for r in runs:
        if r["test"] in PERIODIC_TESTS:
            per.setdefault((r["candidate"], r["n_req"], r["test"]), {})[r["seed"]] = r
        elif r["test"] == "brazilian" and r["platen_friction"] == PLATENS[30.0]:
            split[(r["candidate"], r["n_req"], r["seed"])] = r
    out = []
    for (cand, n, test), S in sorted(per.items(), key=lambda kv: (kv[0][1], kv[0][2], list(CANDIDATES).index(kv[0][0]) if kv[0][0] in CANDIDATES else 99)):
        seeds = sorted(S)
        key = "fc_MPa" if test == "compression_periodic" else "ft_direct_MPa"
        vals = [S[s][key] for s in seeds]
        ft_s = [split[(cand, n, s)]["ft_MPa"] if (cand, n, s) in split else math.nan for s in seeds]
        ok_ratio = [(a, b) for a, b in zip(vals, ft_s) if np.isfinite(b)]
        pre = [S[s]["events"].get("pre_peak", {}) for s in seeds]
        pre = [e for e in pre if e.get("n")]
        evm = (lambda k: float(np.mean([e[k] for e in pre])) if pre else math.nan)  # noqa: E731
        out.append(dict(candidate=cand, n=n, test=test, seeds=seeds, options=S[seeds[0]]["options"], strength=_ms(vals),
                        ft=_ms([b for _, b in ok_ratio]), ratio=_ms([a / b for a, b in ok_ratio]), ratio_seeds=len(ok_ratio),
                        E=_ms([S[s]["E_GPa"] for s in seeds]), nu=_ms([S[s].get("poisson_40", math.nan) for s in seeds]),
                        bpp=_ms([S[s]["coordination"] for s in seeds]),
                        cross=_ms([S[s]["bonds_cross_boundary"] / S[s]["bonds_initial"] for s in seeds]),
                        phi=_ms([S[s]["solid_fraction"] for s in seeds]), steps=_ms([S[s]["steps"] for s in seeds])[0],
                        wall=_ms([S[s]["wall_s"] for s in seeds])[0], lateral=float(max(S[s]["lateral_stress_max_rel"] for s in seeds)),
                        drop=_ms([_drop(S[s]) for s in seeds])[0], failed=all(S[s]["failed"] for s in seeds),
                        stops=sorted({S[s]["stop_reason"] for s in seeds}), eps_peak=_ms([S[s]["eps_peak"] for s in seeds]),
                        ev=dict(frac_of_bonds=evm("frac_of_bonds"), frac_tension=evm("frac_tension"), mean_cos_load=evm("mean_cos_load")),
                        cyl30=_row(rows, cand, n, 30.0), cyl0=_row(rows, cand, n, 0.0)))
    return out


SPREAD_FLOOR = 0.03  # the smallest spread (CV) two strengths are compared with (a single seed has no CV of its own)


def within(x, y):
    """x and y (mean, CV) agree within the spread: |x/y - 1| <= 2 x the larger CV (at least SPREAD_FLOOR, one seed's noise)."""
    return abs(x[0] / y[0] - 1) <= 2 * max(x[1], y[1], SPREAD_FLOOR)


def _position(r):
    """Where fc' periodic lies between the cylinder's frictionless (0) and frictional (1) fc'."""
    a, b = r["cyl0"], r["cyl30"]
    if not (a and b) or b["fc"][0] == a["fc"][0]:
        return math.nan
    return (r["strength"][0] - a["fc"][0]) / (b["fc"][0] - a["fc"][0])


def periodic_table(prow):
    head = ("| candidate | N | seeds | fc' periodic [MPa] | fc' cylinder, frictional 30 deg [MPa] | fc' cylinder, frictionless 0 deg [MPa] | "
            "position (0 = frictionless, 1 = frictional) | ft splitting 30 deg [MPa] | fc' periodic / ft | fc'/ft cylinder 30 / 0 deg | "
            "E periodic [GPa] | E cylinder 30 deg [GPa] | nu periodic (at 40 %) | bonds/sphere (through the cell faces) | solid fraction | "
            "eps at peak periodic | steps | wall [s] | largest lateral stress / peak (up to the peak) | lowest post-peak stress / peak | post-peak drop |\n|"
            + "---|" * 21)
    out = [head]
    for r in prow:
        if r["test"] != "compression_periodic":
            continue
        c30, c0 = r["cyl30"], r["cyl0"]
        f = lambda row, k, nd=1: _fmt(*row[k], nd) if row else "-"  # noqa: E731
        nf = lambda row: "" if not row or row["failed_c"] else " (no failure)"  # noqa: E731
        cyl_ratio = lambda row: f"{row['ratio'][0]:.1f}" if row else "-"  # noqa: E731
        rat = _fmt(*r["ratio"], 1) + ("" if r["ratio_seeds"] == len(r["seeds"]) else f" ({r['ratio_seeds']} seed{'' if r['ratio_seeds'] == 1 else 's'})")
        out.append(f"| {r['candidate']} | {r['n']} | {len(r['seeds'])} | {_fmt(*r['strength'], 1)}{'' if r['failed'] else ' (no failure: not a strength)'} | "
                   f"{f(c30, 'fc')}{nf(c30)} | {f(c0, 'fc')}{nf(c0)} | {_fmt(_position(r), 0, 2)} | {_fmt(*r['ft'], 2)} | {rat} | "
                   f"{cyl_ratio(c30)} / {cyl_ratio(c0)} | "
                   f"{_fmt(*r['E'], 1)} | {f(c30, 'E')} | {r['nu'][0]:.2f} | {r['bpp'][0]:.2f} ({100 * r['cross'][0]:.0f} %) | {r['phi'][0]:.3f} | "
                   f"{r['eps_peak'][0]:.2e} | {r['steps']:.0f} | {r['wall']:.0f} | {r['lateral']:.3f} | {r['drop']:.2f} | "
                   f"{'yes' if r['failed'] else 'NO: ' + '; '.join(r['stops'])} |")
    return "\n".join(out)


def periodic_events_table(prow):
    out = ["| candidate | N | test | bonds broken before the peak [% of bonds] | in tension [%] | mean abs cos(bond, load axis) | "
           "cylinder 30 deg: broken before the peak [%] / abs cos | cylinder 0 deg: broken before the peak [%] / end fifths [%] |", "|---|---|---|---|---|---|---|---|"]
    for r in prow:
        e = r["ev"]
        if not np.isfinite(e["frac_of_bonds"]):
            continue

        def cyl(row, k2, scale):
            pre = [x.get("pre_peak", {}) for x in row["ev_c"]] if row else []
            pre = [x for x in pre if x.get("n")]
            if not pre:
                return "-"
            return f"{100 * np.mean([x['frac_of_bonds'] for x in pre]):.1f} / {scale * np.mean([x[k2] for x in pre]):.{0 if scale == 100 else 2}f}"
        comp = r["test"] == "compression_periodic"
        out.append(f"| {r['candidate']} | {r['n']} | {r['test']} | {100 * e['frac_of_bonds']:.1f} | {100 * e['frac_tension']:.0f} | {e['mean_cos_load']:.2f} | "
                   f"{cyl(r['cyl30'], 'mean_cos_load', 1) if comp else '-'} | {cyl(r['cyl0'], 'frac_end_fifths', 100) if comp else '-'} |")
    return "\n".join(out)


def tension_table(prow):
    out = ["| candidate | N | seeds | ft direct, periodic [MPa] | ft splitting 30 deg [MPa] | ft direct / ft splitting | fc' periodic / ft direct | "
           "E in tension [GPa] | steps | wall [s] | post-peak drop |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    comp = {(r["candidate"], r["n"]): r for r in prow if r["test"] == "compression_periodic"}
    for r in prow:
        if r["test"] != "tension_periodic":
            continue
        c = comp.get((r["candidate"], r["n"]))
        out.append(f"| {r['candidate']} | {r['n']} | {len(r['seeds'])} | {_fmt(*r['strength'], 2)} | {_fmt(*r['ft'], 2)} | "
                   f"{r['strength'][0] / r['ft'][0]:.2f} | {(c['strength'][0] / r['strength'][0]) if c else math.nan:.1f} | {_fmt(*r['E'], 1)} | "
                   f"{r['steps']:.0f} | {r['wall']:.0f} | {'yes' if r['failed'] else 'NO'} |")
    return "\n".join(out) if len(out) > 2 else "(no periodic tension run yet)"


def periodic_section(runs, rows, results=RESULTS, best="conf1.0-signed-weibull1"):
    """## Platen-free compression (periodic cell): the tables and what they mean (every figure from the runs)."""
    prow = periodic_rows(runs, rows)
    if not prow:
        return ""
    cpath = os.path.join(results, "core_bonds.json")
    cb = json.load(open(cpath)) if os.path.isfile(cpath) else None
    get = lambda c, n=2000, test="compression_periodic": next((r for r in prow if r["candidate"] == c and r["n"] == n and r["test"] == test), None)  # noqa: E731
    pl, bs = get("plain"), get(best)

    def says(r):
        if r is None:
            return "(not run)"
        c30, c0 = r["cyl30"], r["cyl0"]
        txt = (f"fc' {_fmt(*r['strength'], 1)} MPa in the periodic cell ({len(r['seeds'])} seeds), against {_fmt(*c30['fc'], 1) if c30 else '?'} "
               f"(frictional) and {_fmt(*c0['fc'], 1) if c0 else '?'} (frictionless) in the cylinder")
        if not (c30 and c0):
            return txt
        return txt + (f" (periodic / frictional {r['strength'][0] / c30['fc'][0]:.2f}, periodic / frictionless {r['strength'][0] / c0['fc'][0]:.2f}, "
                      f"position {_position(r):.2f})")

    def verdict(r):
        """What the periodic fc' says about the cylinder's two platens, by the spread rule of `within`."""
        if r is None:
            return "not measured"
        c30, c0 = r["cyl30"], r["cyl0"]
        if not (c30 and c0):
            return "no cylinder rows to compare"
        p = r["strength"]
        if within(p, c30["fc"]):
            return ("the periodic fc' equals the frictional cylinder's within the spread: the frictional platens measure the material, "
                    "and the frictionless cylinder's loss is the end artifact")
        if p[0] > c30["fc"][0]:
            return (f"the periodic fc' is above even the frictional cylinder's ({100 * (p[0] / c30['fc'][0] - 1):+.0f} %, beyond the spread): "
                    "the frictional-platen strength is not platen confinement, the frictionless cylinder's loss is an end artifact, and the "
                    "cylinder with frictional platens still measures less than the platen-free material")
        if within(p, c0["fc"]) or p[0] < c0["fc"][0]:
            return "the periodic fc' is the frictionless cylinder's: the frictional-platen gain is platen confinement, not material strength"
        x = _position(r)
        return (f"the periodic fc' lies between the two cylinders (position {x:.2f}): part of the frictional gain is platen confinement, "
                "part of the frictionless loss is the ends")

    def goal(r):
        if r is None or not r["cyl30"]:
            return "not measured"
        ok_ratio = r["ratio"][0] >= 20
        ok_e = 20 <= r["E"][0] <= 35
        return (f"fc'_periodic/ft {_fmt(*r['ratio'], 1)} ({'>=' if ok_ratio else '<'} 20), E {_fmt(*r['E'], 1)} GPa "
                f"({'in' if ok_e else 'outside'} 20-35), {'a post-peak drop' if r['failed'] else 'no failure'} in the periodic test")

    def tension(c):
        t, r = get(c, test="tension_periodic"), get(c)
        if t is None:
            return ""
        return (f" {c}: ft_direct {_fmt(*t['strength'], 2)} MPa ({len(t['seeds'])} seeds) against the splitting ft {_fmt(*t['ft'], 2)}"
                f" (ratio {t['strength'][0] / t['ft'][0]:.2f}), fc'_periodic/ft_direct {r['strength'][0] / t['strength'][0]:.1f}"
                f"{'' if t['failed'] else ' (NO failure in tension)'}." if r else "")

    guard = ""
    if bs and bs["cyl30"] and bs["cyl0"]:
        a, b = bs["cyl30"]["fc"], bs["cyl0"]["fc"]
        guard = (f" **The guard.** In its letter (one fc' against frictional and frictionless platens within the spread) it still fails for {best}: "
                 f"the two cylinders differ by {100 * (b[0] / a[0] - 1):+.0f} % against seed spreads of {100 * a[1]:.0f} % and {100 * b[1]:.0f} %. "
                 f"The periodic cell, the reference without platens, says which of the two measures the model's material: fc'_periodic / "
                 f"fc'_30deg = {bs['strength'][0] / a[0]:.2f}, fc'_periodic / fc'_0deg = {bs['strength'][0] / b[0]:.2f}; by the spread rule "
                 f"(agreement = within 2 x the larger seed CV, at least {100 * SPREAD_FLOOR:.0f} %) the frictional cylinder "
                 f"{'agrees' if within(bs['strength'], a) else 'does not agree'} with it and the frictionless one "
                 f"{'agrees' if within(bs['strength'], b) else 'does not agree'}.")
    tens = tension("plain") + tension(best)
    tens = (" **Direct tension** of the same cells:" + tens) if tens else " (The periodic direct tension was not run.)"
    spread = ""
    if bs and bs["cyl30"]:
        a, b = bs["strength"][0], bs["cyl30"]["fc"][0]
        spread = (f" Between the periodic cell and the frictional cylinder the best model's fc' differs by {100 * (a / b - 1):+.0f} %, "
                  f"with seed spreads (CV) of {100 * bs['strength'][1]:.0f} % (periodic) and {100 * bs['cyl30']['fc'][1]:.0f} % (cylinder);"
                  f" against the frictionless cylinder by {100 * (a / bs['cyl0']['fc'][0] - 1):+.0f} %." if bs["cyl0"] else "")
    # N 800 (one seed): the other candidates, each by the same rule
    n800 = "; ".join(f"{r['candidate']} {r['strength'][0]:.1f} against {r['cyl30']['fc'][0]:.1f} / {r['cyl0']['fc'][0]:.1f} "
                     f"(frictional / frictionless): {'= frictional' if within(r['strength'], r['cyl30']['fc']) else '> frictional' if r['strength'][0] > r['cyl30']['fc'][0] else '= frictionless' if within(r['strength'], r['cyl0']['fc']) else 'between'}"
                     for r in prow if r["n"] == 800 and r["test"] == "compression_periodic" and r["cyl30"] and r["cyl0"])
    n800 = (f" At N 800 (seeds as in the table, the cylinders there one seed each; spread rule as below): {n800}." if n800 else "")

    def size(c):
        rs = sorted((r for r in prow if r["candidate"] == c and r["test"] == "compression_periodic"), key=lambda r: r["n"])
        return ", ".join(f"{_fmt(*r['strength'], 1)} MPa at N {r['n']} ({len(r['seeds'])} seed{'s' if len(r['seeds']) > 1 else ''})" for r in rs)
    checks = [f"cell size: plain {size('plain')}; {best} {size(best)}"]
    one = {(r["candidate"], r["n_req"], r["seed"]): r for r in runs if r["test"] == "compression_periodic"}
    for c, what in ((best + "-rate0.25", "half the strain rate (0.25/s)"), (best + "-grow0", "the frictionless growth"), ("plain-grow0", "the frictionless growth")):
        base_c = c.split("-rate")[0].split("-grow")[0]
        pairs = [(r, one[(base_c, r["n_req"], r["seed"])]) for k, r in sorted(one.items()) if k[0] == c and (base_c, r["n_req"], r["seed"]) in one]
        for r, b in pairs:  # the same seed and N, the base candidate's run
            checks.append(f"{base_c} with {what}: {r['fc_MPa']:.1f} MPa at N {r['n_req']} seed {r['seed']} against {b['fc_MPa']:.1f} "
                          f"(solid fraction {r['solid_fraction']:.3f} against {b['solid_fraction']:.3f}, bonds/sphere {r['coordination']:.2f} against "
                          f"{b['coordination']:.2f}, E {r['E_GPa']:.1f} against {b['E_GPa']:.1f} GPa)")
    checks = " **Checks of the periodic test**: " + "; ".join(checks) + "."
    core_txt = (f"The cylinders' packings (N {cb['n']}, seeds {', '.join(cb['seeds'])}) have {cb['whole']:.2f} bonds per sphere over the whole specimen "
                f"and {cb['core']:.2f} in the core (centres more than {cb['margin_radii']:g} R from every face; `ratio.core_bonds`, "
                "results/strength_ratio/core_bonds.json)" if cb else "The cylinders' core bond count was not measured")
    g0 = [r["solid_fraction"] for r in runs if r["test"] in PERIODIC_TESTS and r.get("growth_friction") == 0.0]
    g0 = f"{np.mean(g0):.3f} (measured, the `-grow0` rows)" if g0 else "more (not measured here)"
    txt = [f"""
## Platen-free compression (periodic cell)

The material without platens or ends (`py/yade_concrete/periodic.py`, test `compression_periodic`, `{CMD} --periodic`):
N spheres of R = 2 mm in a cubic periodic cell, grown to jamming with the cylinders' protocol (2 deg friction during
the growth, which gives the density of the cylinders' core; frictionless the cell packs to {g0}), bonded exactly as the
cylinders (same material, Ip2, Law2 options, ConcreteConfinement, Weibull seed = packing seed; one bonding step at
bond range 1.5). Axis z is strain-controlled at 0.5/s by PeriTriaxController (dynCell; lateral x, y stress-controlled to
zero), damping 0.4, dt = 0.8 x the stable step; stress from the cell (Shop::getStress), strain 1 - F_zz of O.cell.trsf;
fc' = the peak, E the chord 10-40 % of it (measure.chord_modulus, as the cylinders' gauge E), stop at half the peak after
it, or at strain 0.01 (no strength). No platen: no platen friction or stiffness to report; the cylinder columns are the
rows of the main table (platens FrictMat E = 200 GPa, poisson 0.3, friction as stated; splitting ft 2P/(pi L D) at 30 deg).
The ratio column is per seed fc'_periodic(seed) / ft(seed) over the seeds that have both. "position" is
(fc'_periodic - fc'_0deg) / (fc'_30deg - fc'_0deg). {core_txt}; the periodic cell, which is all core, has the bond count in
the table (the share in brackets are bonds made through the cell faces, counted as interactions with cellDist != 0).
"largest lateral stress / peak" checks the control: the lateral stresses stay that close to zero up to the peak.

""", periodic_table(prow), """

Break events before the peak (seed means; the cylinder columns from the main runs):

""", periodic_events_table(prow), """

Direct tension of the same cell (`tension_periodic`: axis z pulled at 0.5/s, lateral stresses zero, strain limit 0.002):

""", tension_table(prow), f"""

**What it says** (N 2000, 3 seeds). Plain law: {says(pl)}: {verdict(pl)}. {best}: {says(bs)}: {verdict(bs)}.{n800}
Against the issue's goal in the periodic cell, {best}: {goal(bs)}.{spread}{guard}{checks}{tens}
"""]
    return "".join(txt)


BENCH = ["plain", "roll1.0", "conf1.0-signed-weibull1"]


def bench(cands=BENCH, n=2000, steps=3000, reps=2, results=RESULTS):
    """Cost per step of each option, the same bonded compression specimen, platens moving: one fresh process
    per (candidate, repetition), alternating; 500 steps of warm-up then `steps` timed. Writes bench.json in
    the results folder: median wall per step per candidate."""
    out = {c: [] for c in cands}
    code = ("import sys, json, time; sys.path.insert(0, %r); from yade_concrete import boot; boot.boot(); "
            "from yade_concrete import params as P, scene; from yade import O; "
            "p = P.resolve(test='compression', n=%d, plots=False, progress=False, grade='C25', **json.loads(sys.argv[1])); "
            "t = scene.LabTest(p, out=None, verbose=False); O.run(500, True); t0 = time.time(); O.run(%d, True); "
            "print(json.dumps(dict(s=(time.time() - t0) / %d, threads=O.numThreads)))" % (os.path.join(REPO, "py"), n, steps, steps))
    for _ in range(reps):
        for c in cands:
            r = subprocess.run(["/usr/bin/python3", "-c", code, json.dumps(CANDIDATES[c])], capture_output=True, text=True)
            out[c].append(json.loads(r.stdout.strip().splitlines()[-1])["s"])
            print(f"[bench] {c}: {out[c][-1] * 1e3:.3f} ms/step", flush=True)
    res = dict(n=n, steps=steps, reps=reps, ms_per_step={c: float(np.median(v)) * 1e3 for c, v in out.items()}, all=out)
    os.makedirs(results, exist_ok=True)
    with open(os.path.join(results, "bench.json"), "w") as f:
        json.dump(res, f, indent=1)
    return res


def bench_table(results=RESULTS):
    path = os.path.join(results, "bench.json")
    if not os.path.isfile(path):
        return "(no bench yet: `/usr/bin/python3 scripts/strength_ratio.py --bench`)"
    with open(path) as f:
        b = json.load(f)
    base = b["ms_per_step"].get("plain")
    out = [f"Measured by `{CMD} --bench` (compression, N {b['n']}, {b['steps']} steps after 500, median of {b['reps']} fresh processes "
           "per option, alternating). The single runs vary by up to 2x on this shared machine: the per-step differences "
           "of the options are below that noise.\n", "| candidate | ms per step (median) | single runs | vs plain |", "|---|---|---|---|"]
    for c, v in b["ms_per_step"].items():
        out.append(f"| {c} | {v:.3f} | {', '.join('%.2f' % (x * 1e3) for x in b['all'][c])} | {v / base:.2f}x |")
    return "\n".join(out)


CAPPED = ("plain-cap2", "conf1.0-signed-weibull1-cap2", "conf1.0-signed-weibull1-cap4")


def _per_seed(runs, cand, n, test, pf):
    """{seed: run} of one candidate, N, test and platen friction (None: a periodic test)."""
    return {r["seed"]: r for r in runs if r["candidate"] == cand and r["n_req"] == n and r["test"] == test
            and (pf is None or r.get("platen_friction") == pf)}


def capped_rows(runs, rows, cands=CAPPED):
    """Session 6: one row per (capped candidate, N): compression against 30 and 0 deg platens over the seeds that have
    both (paired by seed), the base candidate uncapped on the same seeds, the periodic cell of the base, the
    splitting ft of the base (capped ends belong to the compression test only)."""
    out = []
    for cand in cands:
        base = test_candidate(cand, "brazilian")
        for n in sorted({r["n_req"] for r in runs if r["candidate"] == cand}):
            c30, c0 = _per_seed(runs, cand, n, "compression", 30.0), _per_seed(runs, cand, n, "compression", 0.0)
            u30, u0 = _per_seed(runs, base, n, "compression", 30.0), _per_seed(runs, base, n, "compression", 0.0)
            b30, b5 = _per_seed(runs, base, n, "brazilian", PLATENS[30.0]), _per_seed(runs, base, n, "brazilian", PLATENS[0.0])
            per = _per_seed(runs, base, n, "compression_periodic", None)
            seeds = sorted(set(c30) | set(c0))
            both = sorted(set(c30) & set(c0))
            if not seeds:
                continue
            fc = lambda S, ss: _ms([S[s]["fc_MPa"] for s in ss]) if ss and all(s in S for s in ss) else (math.nan, math.nan)  # noqa: E731
            pairs = [c0[s]["fc_MPa"] / c30[s]["fc_MPa"] - 1 for s in both]
            ratio = lambda C, B: _ms([C[s]["fc_MPa"] / B[s]["ft_MPa"] for s in sorted(set(C) & set(B))]) if set(C) & set(B) else (math.nan, math.nan)  # noqa: E731
            pre = lambda S: float(np.mean([S[s]["events"]["pre_peak"]["frac_end_fifths"] for s in S if S[s]["events"].get("pre_peak", {}).get("n")])) if S else math.nan  # noqa: E731
            out.append(dict(candidate=cand, base=base, n=n, seeds=seeds, both=both,
                            capped=_ms([S[s]["capped_bonds"] / S[s]["bonds0"] for S in (c30, c0) for s in S]),
                            fc30=fc(c30, sorted(c30)), fc0=fc(c0, sorted(c0)), diff=_ms(pairs) if pairs else (math.nan, math.nan),
                            diff_seeds=pairs, u30=fc(u30, sorted(set(u30) & set(seeds))), u0=fc(u0, sorted(set(u0) & set(seeds))),
                            periodic=fc(per, sorted(set(per) & set(seeds))), periodic_seeds=sorted(set(per) & set(seeds)),
                            useeds=sorted(set(u30) & set(u0) & set(both)),
                            fc30_u=fc(c30, sorted(set(u30) & set(u0) & set(both))), fc0_u=fc(c0, sorted(set(u30) & set(u0) & set(both))),
                            ft30=_ms([b30[s]["ft_MPa"] for s in seeds if s in b30]), ft5=_ms([b5[s]["ft_MPa"] for s in seeds if s in b5]),
                            ratio30=ratio(c30, b30), ratio0=ratio(c0, b5), E=_ms([c30[s]["E_GPa"] for s in c30]),
                            ends30=pre(c30), ends0=pre(c0), uends0=pre({s: u0[s] for s in seeds if s in u0}),
                            utension0=float(np.mean([u0[s]["events"]["pre_peak"]["frac_tension"] for s in seeds if s in u0
                                                     and u0[s]["events"].get("pre_peak", {}).get("n")])) if set(u0) & set(seeds) else math.nan,
                            failed=all(S[s]["failed"] for S in (c30, c0) for s in S),
                            drop=min([_drop(S[s]) for S in (c30, c0) for s in S]),
                            steps=(_ms([c30[s]["steps"] for s in c30])[0], _ms([c0[s]["steps"] for s in c0])[0])))
    return out


def session6(runs, rows):
    """Session 6: capped ends (params.end_cap) against the guard of issue 10; every figure read from the runs."""
    cr = capped_rows(runs, rows)
    lines = ["", "## Session 6: capped ends, and the guard", "",
             "`end_cap` h (params; `--end-cap`, compression only): after bonding, every bond between two spheres whose centres lie "
             "within h x R of a platen face gets limits `scene.CAP_STRENGTH` (1e6) times T, C x Rmin^2, so it never breaks "
             "(test `tests/py/test_end_cap.py`). h = 2 takes the layer of spheres grown against the flat end, h = 4 two layers. The cap is "
             "the specimen's own material with the same stiffnesses, so elastically it restrains nothing; it stands for the capped or "
             "ground ends of a lab cylinder (ASTM C617), which are not a loose layer of grains. The splitting test has bearing strips, "
             "not caps: its ft is the base candidate's (`ratio.test_candidate`; splitting runs with the strip layers capped are kept in "
             "`results/strength_ratio/cap_in_splitting/`). Platens as everywhere on this page: FrictMat walls of E 200 GPa, friction "
             "30 or 0 deg (splitting: 30 and 5 deg). \"0 vs 30\" is the mean over seeds of fc'(0 deg) / fc'(30 deg) - 1 of the same "
             "packing, with its spread (standard deviation, in points); \"uncapped\" is the base candidate on the same seeds.", "",
             "| candidate | N | seeds | capped bonds [% of bonds] | fc' 30 deg [MPa] | fc' 0 deg [MPa] | 0 vs 30 (per seed) | uncapped fc' 30 / 0 deg | "
             "fc' periodic cell (base) | ft 30 / 5 deg (base) [MPa] | fc'/ft 30 / 0 deg | E 30 deg [GPa] | pre-peak breaks in the end fifths 30 / 0 deg "
             "(uncapped 0 deg) [%] | steps C 30 / 0 | lowest post-peak stress / peak | drop in every run |",
             "|" + "---|" * 16]
    for r in cr:
        ds = r["diff_seeds"]
        dtxt = (f"{100 * r['diff'][0]:+.0f} % ({', '.join(f'{100 * d:+.0f}' for d in ds)})" if ds else "-")
        lines.append(f"| {r['candidate']} | {r['n']} | {','.join(map(str, r['seeds']))} | {100 * r['capped'][0]:.1f} | {_fmt(*r['fc30'], 1)} | "
                     f"{_fmt(*r['fc0'], 1)} | {dtxt} | {_fmt(r['u30'][0], 0, 1)} / {_fmt(r['u0'][0], 0, 1)}"
                     f"{'' if r['useeds'] == r['both'] or not r['useeds'] else ' (seeds ' + ','.join(map(str, r['useeds'])) + ')'} | "
                     f"{_fmt(*r['periodic'], 1)}{'' if len(r['periodic_seeds']) == len(r['seeds']) or not r['periodic_seeds'] else ' (seeds ' + ','.join(map(str, r['periodic_seeds'])) + ')'} | "
                     f"{_fmt(r['ft30'][0], 0, 2)} / {_fmt(r['ft5'][0], 0, 2)} | {_fmt(*r['ratio30'], 1)} / {_fmt(*r['ratio0'], 1)} | {_fmt(*r['E'], 1)} | "
                     f"{_fmt(100 * r['ends30'], 0, 0)} / {_fmt(100 * r['ends0'], 0, 0)} ({_fmt(100 * r['uends0'], 0, 0)}) | "
                     f"{_fmt(r['steps'][0], 0, 0)} / {_fmt(r['steps'][1], 0, 0)} | {r['drop']:.2f} | {'yes' if r['failed'] else 'NO'} |")
    lines.append("")
    lines += _session6_text(cr, runs)
    return "\n".join(lines) + "\n"


def session7(runs, rows, cand="conf1.0-signed-weibull1-cap2", n=10000):
    """Session 7: the capped best candidate at the paper's resolution over the seeds that have both platens; per seed, from
    the runs: fc' against each platen, their difference, fc'/ft where the seed has its splitting runs, steps and wall time."""
    cr = capped_rows(runs, rows, [cand])
    r = next((x for x in cr if x["n"] == n), None)
    if r is None or not r["both"]:
        return ""
    base = test_candidate(cand, "brazilian")
    c30, c0 = _per_seed(runs, cand, n, "compression", 30.0), _per_seed(runs, cand, n, "compression", 0.0)
    b30, b5 = _per_seed(runs, base, n, "brazilian", PLATENS[30.0]), _per_seed(runs, base, n, "brazilian", PLATENS[0.0])
    r2 = next((x for x in cr if x["n"] == 2000), None)
    f = lambda S, s, k, d: f"{S[s][k]:.{d}f}" if s in S else "-"  # noqa: E731
    lines = ["", f"## Session 7: capped ends at N {n:,}, {len(r['both'])} seeds", "",
             f"{cand}, the C25 provisional material, platens as in session 6 (E 200 GPa, 30 / 0 deg; splitting 30 / 5 deg, uncapped). "
             "One run per line and platen, one thread each, with two to four jobs on the 2-core machine (wall times are indicative).", "",
             "| seed | fc' 30 deg [MPa] | fc' 0 deg [MPa] | 0 vs 30 | ft 30 / 5 deg [MPa] | fc'/ft 30 / 0 deg | E 30 deg [GPa] | steps 30 / 0 | wall 30 / 0 [s] |",
             "|" + "---|" * 9]
    for s, d in zip(r["both"], r["diff_seeds"]):
        rat30 = f"{c30[s]['fc_MPa'] / b30[s]['ft_MPa']:.1f}" if s in b30 else "-"
        rat0 = f"{c0[s]['fc_MPa'] / b5[s]['ft_MPa']:.1f}" if s in b5 else "-"
        lines.append(f"| {s} | {c30[s]['fc_MPa']:.1f} | {c0[s]['fc_MPa']:.1f} | {100 * d:+.0f} % | "
                     f"{f(b30, s, 'ft_MPa', 2)} / {f(b5, s, 'ft_MPa', 2)} | {rat30} / {rat0} | {c30[s]['E_GPa']:.1f} | {c30[s]['steps']} / {c0[s]['steps']} | "
                     f"{c30[s]['wall_s']:.0f} / {c0[s]['wall_s']:.0f} |")
    fc30, fc0 = _ms([c30[s]["fc_MPa"] for s in r["both"]]), _ms([c0[s]["fc_MPa"] for s in r["both"]])
    ds = np.array(r["diff_seeds"])
    se = _se(ds)
    lines.append(f"| mean (CV) | {_fmt(*fc30, 1)} | {_fmt(*fc0, 1)} | {100 * ds.mean():+.0f} % | {_fmt(*r['ft30'], 2)} / {_fmt(*r['ft5'], 2)} | "
                 f"{_fmt(*r['ratio30'], 1)} / {_fmt(*r['ratio0'], 1)} | {_fmt(*r['E'], 1)} | | |")
    if len(r["both"]) < 2:
        return "\n".join(lines + ["", "(one seed with both platens: no seed spread yet)", ""]) + "\n"
    ok = within(fc0, fc30)
    txt = (f"Over seeds {','.join(map(str, r['both']))} the seed spread (CV) of fc' is {100 * fc30[1]:.0f} % against frictional and "
           f"{100 * fc0[1]:.0f} % against frictionless platens (issue 10's 10 %: {'met' if fc30[1] <= 0.10 else 'not met'} / "
           f"{'met' if fc0[1] <= 0.10 else 'not met'}). The two platens differ by {100 * ds.mean():+.0f} % on average"
           + (f", ±{100 * se:.0f} % (standard error)" if np.isfinite(se) else "")
           + f"; by the study's spread rule (`ratio.within`) they {'agree' if ok else 'do not agree'}. ")
    if r2:
        txt += (f"At N 2000 (seeds {','.join(map(str, r2['both']))}) the spreads were {100 * r2['fc30'][1]:.0f} % / {100 * r2['fc0'][1]:.0f} % and the "
                f"means {r2['fc30'][0]:.1f} / {r2['fc0'][0]:.1f} MPa: the finer packing "
                + ("narrows" if fc30[1] < r2["fc30"][1] and fc0[1] < r2["fc0"][1] else "widens" if fc30[1] > r2["fc30"][1] and fc0[1] > r2["fc0"][1]
                   else "does not narrow") + " this model's seed spread (platen by platen). ")
    txt += ("The splitting runs exist for the seeds with an ft in the table; fc'/ft is over those. Every run ended in a post-peak drop: "
            f"{'yes' if r['failed'] else 'NO'} (lowest post-peak stress {r['drop']:.2f} of the peak).")
    lines += ["", txt, ""]
    return "\n".join(lines) + "\n"


# the grades of sessions 7-9 (at 1/s), whose check this report gives; the grade files since session 24 run at 0.5/s
SESSION9_GRADES = os.path.join(REPO, "calibration", "attempt-session9")


def grade_goal(grade="C25", cal_dir=None):
    """Issue 10's goal checked on the calibrated grade itself (calibration/<grade>.json, capped ends; session 7), from the
    calibration's kept runs: per seed fc' against frictional (30 deg) and frictionless platens, ft, fc'/ft, E, and whether
    both tests dropped past the peak. Runs nothing; a seed without its frictionless run is left out of that column."""
    from . import calibrate as C

    path = os.path.join(cal_dir or C.CAL_DIR, f"{grade}.json")
    with open(path) as f:
        r = json.load(f)
    seeds = list(r["resolution"]["seeds"]) + list(r.get("validation", {}).get("seeds", []))
    rows = []
    for s in seeds:
        c, b = C.kept_run(r, "compression", s), C.kept_run(r, "brazilian", s)
        try:
            c0 = C.kept_run(r, "compression", s, platen_friction=0.0)
        except LookupError:
            c0 = None
        rows.append((s, c, c0, b))
    drop = lambda x: x is not None and measure.dropped(x["stop_reason"])  # noqa: E731
    both = [x for x in rows if x[2] is not None]
    m = r["model"]
    lines = ["", f"## Issue 10's goal on the calibrated {grade} grade (sessions 7-9)", "",
             f"`{os.path.relpath(path, REPO)}`: the paper's law with signed confinement (beta {m.get('confinement_factor', 0):.4f}), Weibull scatter "
             f"(m {m.get('weibull_modulus', 0):g}) and capped ends (h {m.get('end_cap', 0):g}, compression only), young "
             f"{r['material']['young'] / 1e9:.2f} GPa, T = C = {r['material']['tensile_strength'] / 1e6:.3f} MPa, n {r['resolution']['n']}, the balanced "
             "preset's loading. Platens: FrictMat walls of E 200 GPa, friction 30 deg (the calibration's) or 0 deg (compression); "
             "the splitting test's strips at 30 deg. Seeds "
             f"{','.join(map(str, r['resolution']['seeds']))} are the calibration's, {','.join(map(str, r.get('validation', {}).get('seeds', []))) or '-'} "
             "its validation (`calibration/README.md`). Every figure is a kept run of `calibration/runs/` "
             "(`calibrate.kept_run`); the frictionless ones come from "
             f"`/usr/bin/python3 scripts/calibrate.py --grades {grade} --validate 1,2,3,4,5,6 --platen-friction 0`.", "",
             "| seed | fc' 30 deg [MPa] | fc' 0 deg [MPa] | 0 vs 30 | ft [MPa] | fc'/ft 30 / 0 deg | E [GPa] | post-peak drop: compression 30 / 0, splitting |",
             "|" + "---|" * 8]
    for s, c, c0, b in rows:
        r0 = "-" if c0 is None else f"{c0['fc_MPa'] / b['ft_MPa']:.1f}"
        d0 = "-" if c0 is None else ("yes" if drop(c0) else "NO")
        lines.append(f"| {s} | {c['fc_MPa']:.2f} | {_num(c0, 'fc_MPa', 2)} | {_pct(c0, c)} | {b['ft_MPa']:.3f} | {c['fc_MPa'] / b['ft_MPa']:.1f} / {r0} | "
                     f"{c['E_GPa']:.1f} | {'yes' if drop(c) else 'NO'} / {d0}, {'yes' if drop(b) else 'NO'} |")
    fc30, ft = _ms([x[1]["fc_MPa"] for x in rows]), _ms([x[3]["ft_MPa"] for x in rows])
    ratio30 = _ms([x[1]["fc_MPa"] / x[3]["ft_MPa"] for x in rows])
    E = _ms([x[1]["E_GPa"] for x in rows])
    lines.append(f"| all ({len(rows)}) | {_fmt(*fc30, 2)} | - | - | {_fmt(*ft, 3)} | {_fmt(*ratio30, 1)} / - | {_fmt(*E, 1)} | |")
    if len(both) >= 2:
        fcb30, fcb0 = _ms([x[1]["fc_MPa"] for x in both]), _ms([x[2]["fc_MPa"] for x in both])
        rb30, rb0 = _ms([x[1]["fc_MPa"] / x[3]["ft_MPa"] for x in both]), _ms([x[2]["fc_MPa"] / x[3]["ft_MPa"] for x in both])
        ftb = _ms([x[3]["ft_MPa"] for x in both])
        ds = np.array([x[2]["fc_MPa"] / x[1]["fc_MPa"] - 1 for x in both])
        se = _se(ds)
        ss = ",".join(str(x[0]) for x in both)
        lines.append(f"| {ss} | {_fmt(*fcb30, 2)} | {_fmt(*fcb0, 2)} | {100 * ds.mean():+.1f} % | {_fmt(*ftb, 3)} | {_fmt(*rb30, 1)} / {_fmt(*rb0, 1)} | | |")
        alld = all(drop(x[1]) and drop(x[3]) for x in rows) and all(drop(x[2]) for x in both)
        first3 = both[:3]
        cv3 = [_ms([x[k]["fc_MPa"] for x in first3])[1] for k in (1, 2)] + [_ms([x[3]["ft_MPa"] for x in first3])[1]]
        checks = [("fc'/ft >= 20 (mean, both platens)", min(rb30[0], rb0[0]) >= 20, f"{rb30[0]:.1f} / {rb0[0]:.1f}"),
                  ("fc'/ft >= 20 on every seed and platen", all(x[1]["fc_MPa"] / x[3]["ft_MPa"] >= 20 for x in rows) and
                   all(x[2]["fc_MPa"] / x[3]["ft_MPa"] >= 20 for x in both),
                   f"lowest {min([x[1]['fc_MPa'] / x[3]['ft_MPa'] for x in rows] + [x[2]['fc_MPa'] / x[3]['ft_MPa'] for x in both]):.1f}"),
                  ("E 20-35 GPa", 20 <= E[0] <= 35, f"{E[0]:.1f}"),
                  ("a post-peak drop in both tests, every run", alld, "every run" if alld else "not every run"),
                  (f"seed spread within 10 % (seeds {','.join(str(x[0]) for x in first3)}: fc' 30 / 0 deg, ft)", max(cv3) <= 0.10,
                   " / ".join(f"{100 * v:.1f} %" for v in cv3)),
                  (f"seed spread within 10 % (seeds {ss}: fc' 30 / 0 deg, ft)", max(fcb30[1], fcb0[1], ftb[1]) <= 0.10,
                   f"{100 * fcb30[1]:.1f} / {100 * fcb0[1]:.1f} / {100 * ftb[1]:.1f} %"),
                  ("frictional and frictionless agree within the spread (ratio.within)", within(fcb0, fcb30),
                   f"{100 * ds.mean():+.1f} % ± {100 * se:.1f} % (standard error)")]
        lines += ["", "| issue 10's goal | met | measured |", "|---|---|---|"]
        lines += [f"| {k} | {'yes' if ok else 'NO'} | {v} |" for k, ok, v in checks]
        lines += ["", "The cost per test is at most 1.3x the paper's law's at the same fc' and E (README, 'What matches what': "
                  "the calibrated C25 against the provisional set, seed 1, -j1, session 7).", ""]
    return "\n".join(lines) + "\n"


def _num(run, key, nd):
    return "-" if run is None else f"{run[key]:.{nd}f}"


def _pct(run, ref):
    return "-" if run is None else f"{100 * (run['fc_MPa'] / ref['fc_MPa'] - 1):+.0f} %"


def _session6_text(cr, runs):
    best, plain = "conf1.0-signed-weibull1-cap2", "plain-cap2"
    get = lambda c, n: next((r for r in cr if r["candidate"] == c and r["n"] == n), None)  # noqa: E731
    b8, b2, b10, p8, c4 = get(best, 800), get(best, 2000), get(best, 10000), get(plain, 800), get("conf1.0-signed-weibull1-cap4", 800)
    if b2 is None or len(b2["both"]) < 3:
        return ["(runs missing: the N 2000 rows of " + best + ")"]
    spl = load_all(os.path.join(RESULTS, "cap_in_splitting"))  # splitting runs with the strip layers capped (not in the table)
    ok = within(b2["fc0"], b2["fc30"])
    pr = b2["periodic"]
    ds = np.array(b2["diff_seeds"])
    se = _se(ds)
    us = ",".join(map(str, b2["useeds"]))
    p2 = get(plain, 2000) or p8
    out = [f"**What it says.** On the seeds that have both (N 2000, seeds {us}), capping the end layers moves the strength of "
           f"{test_candidate(best, 'brazilian')} against frictionless platens from {b2['u0'][0]:.1f} to {b2['fc0_u'][0]:.1f} MPa and against "
           f"frictional ones from {b2['u30'][0]:.1f} to {b2['fc30_u'][0]:.1f} MPa. Over seeds {','.join(map(str, b2['both']))} the two platens "
           f"differ by {100 * b2['diff'][0]:+.0f} % on average, ±{100 * se:.0f} % (standard error; per seed "
           f"{', '.join(f'{100 * d:+.0f}' for d in b2['diff_seeds'])} %), against {100 * (b2['u0'][0] / b2['u30'][0] - 1):+.0f} % uncapped; "
           f"the seed spread (CV) of fc' is {100 * b2['fc30'][1]:.0f} % (30 deg) and {100 * b2['fc0'][1]:.0f} % (0 deg). "
           f"So the mean difference is {'within' if abs(b2['diff'][0]) <= 2 * se else 'beyond'} twice its standard error, and by the spread rule of "
           f"the periodic section (agreement = within 2 x the larger seed CV, at least {100 * SPREAD_FLOOR:.0f} %) the "
           f"frictional and frictionless cylinders {'agree' if ok else 'do not agree'}. Single packings still differ by up to "
           f"{100 * float(np.max(np.abs(ds))):.0f} %. "
           + (f"At N 800 (seed 1) they differ by {100 * b8['diff'][0]:+.0f} % ({b8['fc30'][0]:.1f} / {b8['fc0'][0]:.1f} MPa; uncapped "
              f"{b8['u30'][0]:.1f} / {b8['u0'][0]:.1f}). " if b8 else "")
           + (f"The paper's law with capped ends (N {p2['n']}, seeds {','.join(map(str, p2['both']))}): {p2['fc30'][0]:.1f} / {p2['fc0'][0]:.1f} MPa "
              f"against {p2['u30'][0]:.1f} / {p2['u0'][0]:.1f} uncapped: its frictionless loss is gone too. " if p2 else "")
           + (f"At N 10,000 (seeds {','.join(map(str, b10['both']))}; session 7 below): {b10['fc30'][0]:.1f} / {b10['fc0'][0]:.1f} MPa capped "
              f"({100 * b10['diff'][0]:+.0f} %); uncapped, frictional (seeds {','.join(map(str, sorted(_per_seed(runs, test_candidate(best, 'brazilian'), 10000, 'compression', 30.0))))}): "
              f"{b10['u30'][0]:.1f}. "
              if b10 and np.isfinite(b10['fc0'][0]) and np.isfinite(b10['fc30'][0]) else ""),
           "",
           f"**The mechanism, from the break events.** Uncapped and frictionless, {100 * b2['uends0']:.0f} % of the bonds that break before "
           f"the peak lie in the end fifths of the cylinder (40 % of its volume); capped, {100 * b2['ends0']:.0f} % (frictional "
           f"{100 * b2['ends30']:.0f} %): the failure moves from the ends into the body, as in the platen-free cell. The reading that fits these "
           "numbers: the layer of spheres grown against a flat wall has fewer bonds than the core (9.3 contacts per sphere against "
           "14.6, session 4) and nothing below it but the wall; the layer above wedges into its hollows and, with no friction to hold "
           "it, pushes its spheres apart, so its lateral bonds fail in tension at a load the body carries easily (uncapped and frictionless, "
           f"{100 * b2['utension0']:.0f} % of the pre-peak breaks are tensile). With confinement-dependent bonds "
           "that weakness is amplified, because those bonds are also the least confined. Frictional platens hold the layer by "
           "friction; a cap holds it by its own bonds, without the platen's lateral restraint on the body. "
           f"The cap is {100 * b2['capped'][0]:.1f} % of the bonds at N 2000"
           + (f" ({100 * b8['capped'][0]:.1f} % at N 800)" if b8 else ""),
           ""]
    if c4 and b8:
        out[-2] += (f". Its thickness matters where it is a large part of a short specimen: two layers (h = 4, {100 * c4['capped'][0]:.0f} % of "
                    f"the bonds at N 800) give {c4['fc30'][0]:.1f} / {c4['fc0'][0]:.1f} MPa (30 / 0 deg), one layer {b8['fc30'][0]:.1f} / {b8['fc0'][0]:.1f}: "
                    "keep h at one layer.")
    if pr and np.isfinite(pr[0]):
        out += [f"**Against the platen-free material.** The periodic cell gives the base model {pr[0]:.1f} MPa on seeds "
                f"{','.join(map(str, b2['periodic_seeds']))}; on those seeds the capped cylinders reach {b2['fc30_u'][0] / pr[0]:.2f} (frictional) and "
                f"{b2['fc0_u'][0] / pr[0]:.2f} (frictionless) of it, the uncapped ones {b2['u30'][0] / pr[0]:.2f} and {b2['u0'][0] / pr[0]:.2f}. What is left below the cell is the cylinder's free lateral "
                "surface (its spheres have fewer bonds and look 15 % less confined, session 4), which no platen choice removes.", ""]
    out += [f"**Against issue 10's goal** ({best}, N 2000, seeds {','.join(map(str, b2['both']))}): fc'/ft {b2['ratio30'][0]:.1f} ±{100 * b2['ratio30'][1]:.0f} % "
            f"against frictional and {b2['ratio0'][0]:.1f} ±{100 * b2['ratio0'][1]:.0f} % against frictionless platens (ft {b2['ft30'][0]:.2f} / "
            f"{b2['ft5'][0]:.2f} MPa, the splitting test uncapped), E {b2['E'][0]:.1f} GPa, a post-peak drop in every run "
            f"({'yes' if b2['failed'] else 'NO'}; lowest post-peak stress {b2['drop']:.2f} of the peak), seed spread of fc' "
            f"{100 * b2['fc30'][1]:.0f} % / {100 * b2['fc0'][1]:.0f} % (the goal's 10 % is met against frictional platens, "
            f"{'met' if b2['fc0'][1] <= 0.10 else 'not met'} against frictionless ones). The cap costs one pass over the bonds when the scene is built and "
            "nothing per step (steps in the table; a test's cost at equal fc' and E is the calibrated grade's, README).", ""]
    if spl:
        base = {(r["candidate"], r["n_req"], r["seed"], r["platen_friction"]): r for r in runs if r["test"] == "brazilian"}
        txt = []
        for r in sorted(spl, key=lambda r: (r["n_req"], r["candidate"], -r["platen_friction"])):
            b = base.get((test_candidate(r["candidate"], "brazilian"), r["n_req"], r["seed"], r["platen_friction"]))
            if b:
                txt.append(f"{r['candidate']} N {r['n_req']} seed {r['seed']} {r['platen_friction']:g} deg: {r['ft_MPa']:.2f} against {b['ft_MPa']:.2f} MPa"
                           + ("" if r["failed"] else " (no failure: " + r["stop_reason"] + ")"))
        out += ["Splitting runs with the layers at the bearing strips capped the same way (`results/strength_ratio/cap_in_splitting/`, "
                "made before the option was restricted to compression; capped against uncapped ft): " + "; ".join(txt) + ". One layer "
                "changes ft little, two layers stop the disc from failing: the crack of the splitting test runs through the strips, "
                "so capping belongs to the compression test only.", ""]
    return out
