"""The run folder: params.json, series.csv, summary.json, events.csv, damage.csv, PNG plots, optional vtk/.

params.json is written when the scene is built, series.csv grows by one flushed row per sample (so that it can
be watched live), everything else is written when the run stops. JSON, PNG and the final CSVs are written
atomically (tmp file + os.replace): a file that exists is complete.
"""
import csv
import json
import math
import os
import tempfile

import numpy as np


def check_out(path):
    """Refuse an output folder that holds another run (no silent mixing); nothing is created here."""
    if os.path.exists(path) and not os.path.isdir(path):
        from .params import ParamError

        raise ParamError(f"out (--out) {path!r} exists and is not a folder")
    if os.path.isdir(path) and os.path.exists(os.path.join(path, "params.json")):
        from .params import ParamError

        raise ParamError(f"out (--out) {path!r} already holds a run (params.json); choose another folder")


def run_summary(cmd, out, cwd=None):
    """Run a scene's command (a list, a fresh process) whose run folder (--out) is `out`; returns its summary.json, or
    raises RuntimeError with the command and the tail of its output. For the benchmarks (scripts/bench_*.py)."""
    import subprocess

    r = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    path = os.path.join(out, "summary.json")
    if r.returncode != 0 or not os.path.isfile(path):
        raise RuntimeError(f"run failed: {' '.join(cmd)}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    with open(path) as f:
        return json.load(f)


def _clean(o):
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating, float)):
        f = float(o)
        return f if math.isfinite(f) else None
    return o


def write_atomic(path, data, mode="w"):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix="." + os.path.basename(path), suffix=".tmp")
    with os.fdopen(fd, mode) as f:
        f.write(data)
    os.replace(tmp, path)


def write_json(path, obj):
    write_atomic(path, json.dumps(_clean(obj), indent=1, sort_keys=True) + "\n")


def write_csv(path, header, rows):
    import io

    s = io.StringIO()
    w = csv.writer(s)
    w.writerow(header)
    w.writerows(rows)
    write_atomic(path, s.getvalue())


class RunFolder:
    def __init__(self, path, t):
        import yade.config

        self.path = path
        os.makedirs(path, exist_ok=True)
        p = t.p
        d = dict(params=p.as_dict(), law=p.law, seed=p.seed, grade=p.grade, calibrated=p.calibrated,
                 yade_version=yade.config.version, yade_precision_bits=yade.config.highPrecisionBits,
                 packing=dict(key=t.pk["key"], path=t.pk.get("path"), n=int(len(t.ids)), D=t.D, H=t.H, porosity=float(t.pk["porosity"]),
                              body_order=t.body_order, coordination_after_bonding=t.coordination, bonds=int(len(t.pairs))),
                 potential_pairs=t.potential_pairs, platen_gap_initial=t.L0, time_step_initial=None)
        from . import params as P

        d["cpp_names"] = P.CPP_NAME
        if p.law == "concrete":
            d["material"] = P.concrete_mat_kw(p)
        elif p.law == "cohfrict":
            d["material"] = P.cohfrict_mat_kw(p)
        else:
            d["material"] = P.cpm_mat_kw(p)
        write_json(os.path.join(path, "params.json"), d)
        from .scene import SERIES_COLUMNS

        self.cols = SERIES_COLUMNS
        self.f = open(os.path.join(path, "series.csv"), "w", newline="")
        self.w = csv.writer(self.f)
        self.w.writerow(self.cols)
        self.f.flush()

    @classmethod
    def reopen(cls, path, t):
        """The run folder of a resumed run: series.csv rewritten (atomically) with the rows up to the checkpoint,
        then appended to as the run goes on."""
        self = cls.__new__(cls)
        self.path = path
        from .scene import SERIES_COLUMNS

        self.cols = SERIES_COLUMNS
        rows = list(zip(*[t.series[k] for k in self.cols]))
        write_csv(os.path.join(path, "series.csv"), self.cols,
                  [[repr(float(v)) if isinstance(v, float) else v for v in r] for r in rows])
        self.f = open(os.path.join(path, "series.csv"), "a", newline="")
        self.w = csv.writer(self.f)
        return self

    def series_row(self, row):
        self.w.writerow([repr(float(row[k])) if isinstance(row[k], float) else row[k] for k in self.cols])
        self.f.flush()

    def finish(self, t):
        self.f.close()
        s = dict(t.result)
        dmg = t.damage()
        s["damaged_particles"] = int(np.sum(dmg > 0))
        s["mean_damage"] = float(np.mean(dmg))
        X = np.array([[t.pk[k][i] for k in ("x", "y", "z")] for i in range(len(t.ids))])
        from yade import O

        Xnow = np.array([tuple(O.bodies[int(i)].state.pos) for i in t.ids])
        write_csv(os.path.join(self.path, "damage.csv"), ["id", "x", "y", "z", "r", "bonds_initial", "damage"],
                  [[int(i), *Xnow[k], float(t.pk["r"][k]), int(t.bonds0[k]), float(dmg[k])] for k, i in enumerate(t.ids)])
        if t.p.law == "concrete":
            ev = t.law.breakEvents()
            keys = ["iter", "time", "id1", "id2", "x", "y", "z", "mode", "fn", "fs"]
            write_csv(os.path.join(self.path, "events.csv"), keys, list(zip(*[ev[k] for k in keys])))
            cracks = np.array([ev["x"], ev["y"], ev["z"], ev["mode"]]).T.reshape(-1, 4)
        else:
            pts = t.lost_bonds()
            cracks = np.hstack([pts, np.zeros((len(pts), 1))])
            write_csv(os.path.join(self.path, "events.csv"), ["x", "y", "z", "mode"], cracks.tolist())
        write_json(os.path.join(self.path, "summary.json"), s)
        if t.p.plots:
            plot_all(self.path, t, Xnow, dmg, cracks)


def _save(fig, path):
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(path)), prefix=".plot", suffix=".png")
    os.close(fd)
    fig.savefig(tmp, dpi=110, format="png")
    os.replace(tmp, path)


def plot_all(path, t, X, dmg, cracks):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = {k: np.asarray(v, float) for k, v in t.series.items()}
    r = t.result
    lab = "fc'" if t.p.test == "compression" else "ft"
    peak = r.get("fc_MPa", r.get("ft_MPa"))
    title = f"{t.p.test} {t.p.grade} law={t.p.law} n={len(t.ids)}: {lab} = {peak:.2f} MPa"
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(s["strain"] * 1e3, s["stress"] / 1e6, label="platen strain")
    ax.plot(s["strain_gauge"] * 1e3, s["stress"] / 1e6, "--", label="gauge strain (particles)")
    ax.set_xlabel("strain [1e-3]")
    ax.set_ylabel("stress [MPa]" if t.p.test == "compression" else "2P/(pi L D) [MPa]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, os.path.join(path, "stress_strain.png"))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(s["strain"] * 1e3, s["broken_total"], label="total")
    ax.plot(s["strain"] * 1e3, s["broken_tension"], label="tension")
    ax.plot(s["strain"] * 1e3, s["broken_shear"], label="shear")
    ax.set_xlabel("platen strain [1e-3]")
    ax.set_ylabel("broken bonds")
    ax.set_title(f"{len(t.pairs)} bonds at the start", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, os.path.join(path, "broken_bonds.png"))
    plt.close(fig)

    # damaged specimen: a central slice, coloured by damage; and the crack pattern (lost bonds)
    fig, axs = plt.subplots(1, 2, figsize=(9, 5))
    R = float(np.mean(t.pk["r"]))
    sl = np.abs(X[:, 0]) < 2 * R if t.p.test == "compression" else np.abs(X[:, 2] - t.H / 2) < 2 * R
    hx, hy = (1, 2) if t.p.test == "compression" else (0, 1)
    sc = axs[0].scatter(X[sl, hx] * 1e3, X[sl, hy] * 1e3, c=dmg[sl], cmap="inferno_r", vmin=0, vmax=1, s=14)
    axs[0].set_aspect("equal")
    axs[0].set_title("damage (bonds lost / initial), central slice", fontsize=8)
    fig.colorbar(sc, ax=axs[0], shrink=0.7)
    if len(cracks):
        m = cracks[:, 3]
        for mode, col, name in ((1, "tab:red", "tension"), (2, "tab:blue", "shear"), (0, "k", "lost")):
            k = m == mode
            if k.any():
                axs[1].scatter(cracks[k, hx] * 1e3, cracks[k, hy] * 1e3, s=3, c=col, label=name, alpha=0.6)
        axs[1].legend(fontsize=7)
    axs[1].set_aspect("equal")
    axs[1].set_title("crack pattern: broken bonds, projected", fontsize=8)
    for a in axs:
        a.set_xlabel("mm")
    fig.tight_layout()
    _save(fig, os.path.join(path, "damage.png"))
    plt.close(fig)
