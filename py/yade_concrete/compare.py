"""Side by side: our law, stock CohFrictMat and stock CpmMat on the same cached packing, both lab tests.

    build/yade-concrete -n -x scripts/compare.py [--n 2000] [--out runs/compare] [--laws ...] [--tests ...]

Variants (one scene each, built by scene.LabTest on the same packing, same bonds, same platens, same dt rule):

  concrete            ours (Law2_ScGeom_ConcretePhys_Concrete): bonds stress-free at bonding
  cohfrict            stock CohFrictMat mapped by params.cohfrict_mat_kw, bonds made stress-free
                      (CohFrictPhys.unp = penetration at bonding): the matched convention
  cohfrict_prestress  the same, but unp = 0 as stock CohFrictMat leaves it: every bond carries its initial
                      overlap (compression) or gap (tension) as force; measures the stress-free-reference effect
  cpm                 stock CpmMat mapped by params.cpm_mat_kw (matched: kn of a touching pair, force at crack
                      onset, cohesive force; it softens, relDuctility)

Written into the output folder (each file atomically): compare.md, compare.csv, compare.json (table + per-run
summary), compression.png / brazilian.png (overlaid stress-strain curves), series-<test>-<variant>.csv.
Steps/s is whole-run wall time including the Python sampler every sample_every steps (which loops over the
interactions in Python for the stock laws); the per-step cost of the laws alone is scripts/bench_law.py's.
"""
import math
import os
import sys
import time

import numpy as np

from . import output, params as P, scene

VARIANTS = ("concrete", "cohfrict", "cohfrict_prestress", "cpm")
LAW_OF = {"concrete": "concrete", "cohfrict": "cohfrict", "cohfrict_prestress": "cohfrict", "cpm": "cpm"}
LABEL = {"concrete": "ours (ConcreteMat)", "cohfrict": "CohFrictMat, stress-free bonds", "cohfrict_prestress": "CohFrictMat, stock prestressed bonds",
         "cpm": "CpmMat"}
COLUMNS = ["test", "variant", "fc_MPa", "ft_MPa", "E_GPa", "eps_peak", "fc_over_ft", "bonds_initial", "broken_tension", "broken_shear",
           "broken_first_sample", "steps", "wall_s", "steps_per_s", "stop_reason"]


def make_prestressed():
    """Undo scene.LabTest's stress-free bonding of CohFrictMat: unp = 0, the stock state after setCohesionNow
    (a bond made with overlap u0 pushes with kn u0, one made across a gap g pulls with kn g from step 1)."""
    from yade import O
    import yade.wrapper as w

    k = 0
    for I in O.interactions:
        if I.isReal and isinstance(I.phys, w.CohFrictPhys) and not I.phys.cohesionBroken:
            I.phys.unp = 0.0
            k += 1
    return k


def initial_gap_stats():
    """Bonds made across a gap / with an overlap (from the current geometry, right after bonding)."""
    from yade import O

    pen = np.array([I.geom.penetrationDepth for I in O.interactions if I.isReal and hasattr(I.geom, "penetrationDepth")
                    and type(O.bodies[I.id1].shape).__name__ == "Sphere" and type(O.bodies[I.id2].shape).__name__ == "Sphere"])
    return dict(bonds_with_gap=int(np.sum(pen < 0)), bonds_with_overlap=int(np.sum(pen > 0)),
                mean_gap_m=float(-np.mean(pen[pen < 0])) if np.any(pen < 0) else 0.0)


def run_one(test, variant, max_steps=None, **kw):
    """Build and run one scene; returns (summary dict, series dict of lists)."""
    from yade import O

    law = LAW_OF[variant]
    # the laws side by side at the same micro-parameters: the paper's law with the provisional set unless kw say otherwise
    kw.setdefault("calibration", P.PROVISIONAL_NAME)
    t = scene.build(test=test, law=law, progress=False, verbose=False, plots=False, **kw)
    extra = initial_gap_stats()
    if variant == "cohfrict_prestress":
        extra["bonds_prestressed"] = make_prestressed()
    w0 = time.time()
    t.t_wall0 = w0
    s = dict(scene.run(t, max_steps))
    s.update(extra)
    s["variant"] = variant
    if law == "cohfrict":
        s["setCohesionNow_after_run"] = bool(t.ip2.setCohesionNow)
    s["broken_first_sample"] = int(t.series["broken_total"][0]) if t.series["broken_total"] else 0
    s["steps_per_s"] = s["steps"] / s["wall_s"] if s["wall_s"] > 0 else math.nan
    return s, {k: list(v) for k, v in t.series.items()}


def table_rows(results):
    """results: {(test, variant): summary}; one row per (test, variant), fc'/ft per variant on both rows."""
    rows = []
    for (test, var), s in results.items():
        fc = results.get(("compression", var), {}).get("fc_MPa")
        ft = results.get(("brazilian", var), {}).get("ft_MPa")
        ratio = fc / ft if fc and ft else None
        rows.append(dict(test=test, variant=var, fc_MPa=s.get("fc_MPa"), ft_MPa=s.get("ft_MPa"), E_GPa=s.get("E_GPa"), eps_peak=s.get("eps_peak"),
                         fc_over_ft=ratio, bonds_initial=s["bonds_initial"], broken_tension=s["bonds_broken_tension"],
                         broken_shear=s["bonds_broken_shear"], broken_first_sample=s["broken_first_sample"], steps=s["steps"],
                         wall_s=s["wall_s"], steps_per_s=s["steps_per_s"], stop_reason=s["stop_reason"]))
    return rows


def _fmt(v, k):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float):
        if k == "eps_peak":
            return f"{v:.2e}"
        if k in ("wall_s", "steps_per_s"):
            return f"{v:.0f}" if k == "steps_per_s" else f"{v:.1f}"
        return f"{v:.3g}" if abs(v) < 100 else f"{v:.1f}"
    return str(v)


def markdown(rows, command):
    cols = [c for c in COLUMNS if c != "stop_reason"]
    lines = [f"`{command}`", "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(r[c], c) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def plot(path, test, series):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for var, s in series.items():
        ax.plot(np.asarray(s["strain"]) * 1e3, np.asarray(s["stress"]) / 1e6, label=LABEL.get(var, var))
    ax.set_xlabel("platen strain [1e-3]")
    ax.set_ylabel("axial stress [MPa]" if test == "compression" else "splitting stress 2P/(pi L D) [MPa]")
    ax.set_title(f"{test}: same packing, four laws")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    output._save(fig, path)
    plt.close(fig)


def run(out, tests=P.TESTS, variants=VARIANTS, max_steps=None, command=None, verbose=True, **kw):
    """Run every (test, variant) one after the other in this process and write the folder `out`."""
    os.makedirs(out, exist_ok=True)
    results, series = {}, {}
    t0 = time.time()
    for test in tests:
        for var in variants:
            s, ser = run_one(test, var, max_steps=max_steps, **kw)
            results[(test, var)], series[(test, var)] = s, ser
            if verbose:
                k = "fc_MPa" if test == "compression" else "ft_MPa"
                print(f"[compare] {test:11s} {var:18s} {k} {s.get(k, float('nan')):7.3f}  E {s.get('E_GPa', float('nan')):6.2f} GPa  "
                      f"broken T/S {s['bonds_broken_tension']}/{s['bonds_broken_shear']}  {s['steps']} steps  {s['wall_s']:.1f} s  ({s['stop_reason']})",
                      flush=True)
            output.write_csv(os.path.join(out, f"series-{test}-{var}.csv"), list(ser), list(zip(*ser.values())))
    rows = table_rows(results)
    command = command or "build/yade-concrete -n -x scripts/compare.py " + " ".join(sys.argv[1:])
    output.write_csv(os.path.join(out, "compare.csv"), COLUMNS, [[r[c] for c in COLUMNS] for r in rows])
    output.write_json(os.path.join(out, "compare.json"), dict(command=command, total_wall_s=time.time() - t0, table=rows,
                                                              runs={f"{t}/{v}": s for (t, v), s in results.items()}))
    output.write_atomic(os.path.join(out, "compare.md"), markdown(rows, command))
    for test in tests:
        plot(os.path.join(out, f"{test}.png"), test, {v: series[(test, v)] for v in variants if (test, v) in series})
    return rows, results
