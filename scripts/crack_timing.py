"""How the splitting test's peak arrives, against the size and the rate (issue 7: why its quasi-static rate falls as
n^-0.6, twice as fast as a wave transit's n^-1/3).

/usr/bin/python3 scripts/crack_timing.py [--n 2000,4000,10000,20000[,lab]] [--rates 0.25,1,4] [--seeds 1] [--aspect 0.5]
    [--damping-frame affine] [--damping 0.2] [--out bench/crack_timing]
/usr/bin/python3 scripts/crack_timing.py --table-only [--out bench/crack_timing]   (no runs: the kept points' table)

Each point is the user's command, `build/yade-concrete -j1 -n -x scripts/brazilian.py --calibration provisional --n N
--seed S --strain-rate R --fast-start 1 --damping-frame F --damping A --sample-every 20 --no-plots --out
runs/crack_timing/<point>` (a constant rate, a sample every 20 steps, about a sixth of a wave transit); a point whose
run folder is complete is not run again. Its break events (events.csv) and series give measure.crack_timing: when the
central crack starts (the 10th break within D/4 of the disc's centre) at what stress, how many wave transits later
the peak comes, how many bonds are broken then; and the rate effect against the slowest rate of the same size and
seed in transit units (rate_effect). `--aspect 2` runs a whole cylinder's shape (L = 2 D) instead of the slice.
Each point's figures go to <out>/<point>.json, the table to <out>/README.md, with the quasi-static study `--study`
in the same units and, for a size run at four rates or more, its quasi-static rate by the study's rule against the
rate the scenes' rule gives it (fit_table; bench/README.md, session 35). Those sizes' quasi-static rates, on the mean ft
of their seeds (quasi_static), go to <out>/quasi_static_brazilian_<frame>_damping<A>.json in the study's own shape, for
`scripts/bench_scaling.py --rates fitted --studies` (session 36).
"""

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "py"))
sys.path.insert(0, os.path.join(REPO, "scripts"))
from yade_concrete import loading, measure, tradeoff  # noqa: E402
from yade_concrete import params as P  # noqa: E402
from yade_concrete.output import write_atomic, write_json  # noqa: E402
from yade_concrete.params import DAMPING_FRAMES  # noqa: E402
from bench_scaling import parse_sizes, size_args  # noqa: E402  (`lab` in --n: the lab specimen's slice, by its diameter)

RUNS = os.path.join(REPO, "runs", "crack_timing")
ASPECT = 0.5  # the splitting slice's L/D (params.resolve's default for the test)


def point_name(n, rate, seed, frame, damping, aspect=ASPECT):
    return f"brazilian-n{n}-rate{rate:g}-{frame}-damping{damping:g}" + ("" if aspect == ASPECT else f"-aspect{aspect:g}") + f"-s{seed}"


def read_csv(path):
    """A run folder's CSV as a dict of float arrays by column."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {k: np.array([float(r[j]) for r in rows[1:]]) for j, k in enumerate(rows[0])}


def run_point(n, rate, seed, frame, damping, aspect=ASPECT):
    """The run folder of a point, made by the user's command unless complete (its summary.json written)."""
    out = os.path.join(RUNS, point_name(n, rate, seed, frame, damping, aspect))
    if not os.path.isfile(os.path.join(out, "summary.json")):
        cmd = [os.path.join(REPO, "build", "yade-concrete"), "-j1", "-n", "-x", os.path.join(REPO, "scripts", "brazilian.py"),
               "--calibration", "provisional", *size_args(n, "brazilian"), "--seed", str(seed), "--strain-rate", str(rate), "--fast-start", "1",
               "--damping-frame", frame, "--damping", str(damping), "--sample-every", "20", "--no-plots", "--out", out]
        cmd += [] if aspect == ASPECT else ["--aspect", str(aspect)]
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
        if r.returncode != 0 or not os.path.isfile(os.path.join(out, "summary.json")):
            raise RuntimeError(f"run failed: {' '.join(cmd)}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return out


def analyse(folder):
    """measure.crack_timing of a run folder, with the run's size, rate, steps and peak strain."""
    with open(os.path.join(folder, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(folder, "params.json")) as f:
        p = json.load(f)["params"]
    dmg = read_csv(os.path.join(folder, "damage.csv"))  # the disc's centre: the mean of the spheres' x and y
    centre = (float(np.mean(dmg["x"])), float(np.mean(dmg["y"])))
    transit = s.get("transit_s") or loading.transit_time(s["L0_mm"] / 1e3, p["young"], p["density"], s["porosity"])  # older runs: by its formula
    t = measure.crack_timing(read_csv(os.path.join(folder, "series.csv")), read_csv(os.path.join(folder, "events.csv")),
                             centre, s["D_mm"] / 1e3, transit)
    t.update({k: s[k] for k in ("n_particles", "strain_rate", "steps", "eps_peak", "seed", "bonds_initial")},
             D_mm=s["D_mm"], H_mm=s["H_mm"], dt=s["dt"], damping_frame=p["damping_frame"], damping=p["damping"])
    # the rate's strain over the time from the central crack to the peak, against the peak strain
    if t["centre_to_peak_transits"] is not None:
        t["centre_to_peak_strain_share"] = s["strain_rate"] * (t["t_peak"] - t["t_centre"]) / s["eps_peak"]
    return t


def point_groups(recs):
    """The points of one specimen and damping, by (damping_frame, damping, n, L mm, seed), each list slowest rate first."""
    groups = {}
    for r in recs:
        groups.setdefault((r["damping_frame"], r["damping"], r["n_particles"], r.get("H_mm"), r["seed"]), []).append(r)
    return {key: sorted(g, key=lambda r: r["strain_rate"]) for key, g in groups.items()}


def rate_effect(recs):
    """Each point's rate effect against the slowest rate of its size and seed: (ft / ft_slowest - 1) in %, the platen
    strain per wave transit as a share of the slowest rate's peak strain, x = rate transit / eps_peak, and
    k = effect / (100 (x - x of the slowest rate)) (a rate effect set by the wave transit alone has one k at every
    size): {id of the point's record: dict}."""
    out = {}
    for g in point_groups(recs).values():
        base = g[0]
        x0 = base["strain_rate"] * base["transit_s"] / base["eps_peak"]
        for r in g:
            x = r["strain_rate"] * r["transit_s"] / base["eps_peak"]
            eff = 100 * (r["ft_MPa"] / base["ft_MPa"] - 1)
            out[id(r)] = dict(effect_pct=eff, x=x, k=None if r is base else eff / (100 * (x - x0)))
    return out


def table(recs):
    eff = rate_effect(recs)
    head = ("| n | seed | D mm | L mm | transit us | rate /s | ft MPa | against the slowest % | x = rate transit / peak strain | k = effect / (x - the slowest's) | "
            "central crack starts at: MPa (share of the peak) | central crack to peak: transits | its strain / peak strain | "
            "breaks at the peak (share of bonds) | in the centre's D/4 |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in sorted(recs, key=lambda r: (r["damping_frame"], r["damping"], r["H_mm"] / r["D_mm"], r["n_particles"], r["seed"], r["strain_rate"])):
        c, e = r["centre_to_peak_transits"], eff[id(r)]
        lines.append(f"| {r['n_particles']} | {r['seed']} | {r['D_mm']:.0f} | {r['H_mm']:.0f} | {r['transit_s'] * 1e6:.1f} | {r['strain_rate']:g} | {r['ft_MPa']:.3f} | "
                     + ("-" if e["k"] is None else f"{e['effect_pct']:+.1f}") + f" | {e['x']:.4f} | " + ("-" if e["k"] is None else f"{e['k']:.2f}") + " | "
                     + ("- | - | - |" if c is None else f"{r['stress_at_centre_MPa']:.3f} ({r['stress_at_centre_share']:.3f}) | {c:.1f} | {r['centre_to_peak_strain_share']:.3f} |")
                     + f" {r['breaks_at_peak']} ({r['breaks_at_peak'] / r['bonds_initial']:.4f}) | {r['central_share_at_peak']:.2f} |")
    return "\n".join(lines)


STUDY = os.path.join(REPO, "bench", "tradeoff", "quasi_static_brazilian_affine_damping0.2.json")


def quasi_static(recs, common=False):
    """The quasi-static study's rule (tradeoff.qs_rule: the fastest rate within 2 % of the slowest, on the rates run and on
    the fit f0 + a r^p) on this page's slices (L = D/2) of each size run at four rates or more, on the seed-mean ft of the
    seeds that ran the rates of the seed with the most (the same packings at every rate; `common`: of every seed, on the
    rates they all ran, where those are four or more): {(damping_frame, damping): {n: {"seeds", "rates": {rate: {"ft_MPa",
    "steps", "diff_pct"}}, "rate", "fit", "fit_rate", "x", "L_mm", "unsettled"}}}, x the fit's rate x transit / peak strain
    (the seeds' means at the slowest rate), "unsettled" tradeoff.qs_unsettled's verdict (the two slowest rates more than
    half the tolerance apart: a slower rate is needed). Of the shape of tradeoff.quasi_static's, so that
    scripts/bench_scaling.py --studies reads its sizes' rates."""
    sizes = {}
    for (frame, damping, n, H, seed), g in point_groups(recs).items():
        if abs(H / g[0]["D_mm"] - ASPECT) < 0.05:
            sizes.setdefault((frame, damping, n), {})[seed] = {r["strain_rate"]: r for r in g}
    out = {}
    for (frame, damping, n), by_seed in sorted(sizes.items()):
        if common:
            seeds, rates = sorted(by_seed), sorted(set.intersection(*(set(v) for v in by_seed.values())))
        else:
            full = max(sorted(by_seed), key=lambda s: len(by_seed[s]))  # the seed with the most rates (the first of a tie)
            rates = sorted(by_seed[full])
            seeds = [s for s in sorted(by_seed) if set(rates) <= set(by_seed[s])]
        if len(rates) < 4:
            continue
        row = {v: {k: statistics.mean(by_seed[s][v][k] for s in seeds) for k in ("ft_MPa", "steps")} for v in rates}
        q = tradeoff.qs_rule(row, "ft_MPa", rates)
        slowest = [by_seed[s][rates[0]] for s in seeds]
        mean = lambda k: statistics.mean(r[k] for r in slowest)  # noqa: E731
        x = None if q["fit_rate"] is None else q["fit_rate"] * mean("transit_s") / mean("eps_peak")
        out.setdefault((frame, damping), {})[n] = {"seeds": seeds, **q, "x": x, "L_mm": mean("H_mm"),
                                                   "unsettled": bool(tradeoff.qs_unsettled({n: q}))}
    return out


def fit_table(recs, study):
    """The quasi-static rate of each size run at four rates or more (quasi_static: the study's own rule), of each seed
    and, where quasi_static's mean takes several seeds, of their mean ft; where the seeds ran different rates, also each
    seed and their mean on the rates they all ran (quasi_static(common=True)), for a like-for-like spread; its x; how
    far the slowest run is above the fit's zero-rate ft (and whether the two slowest are unsettled: a slower rate is
    needed); and the rate the scenes' rule gives that size (params.size_scaled_rate from the study's largest size,
    n^exponent)."""
    top = max(study, key=int)
    lines = ["| n | L mm | seed | rates /s | the fit's quasi-static rate /s, its x | the slowest run above the fit's f0 % | the scenes' rule /s |",
             "|---|---|---|---|---|---|---|"]
    seeds = sorted({r["seed"] for r in recs})
    own = {s: quasi_static([r for r in recs if r["seed"] == s]) for s in seeds}
    mean = quasi_static(recs)
    rows = [(s, False, qs) for s in seeds for qs in own[s].items()]
    rows += [(None, False, (key, {n: v for n, v in by_n.items() if len(v["seeds"]) > 1})) for key, by_n in mean.items()]
    for key, by_n in quasi_static(recs, common=True).items():  # the rates every seed ran, where some seed ran more
        by_n = {n: v for n, v in by_n.items() if v["seeds"] != mean[key][n]["seeds"]}
        rows.append((None, True, (key, by_n)))
        rows += [(s, True, (key, {n: quasi_static([r for r in recs if r["seed"] == s and r["strain_rate"] in v["rates"]])[key][n]}))
                 for n, v in by_n.items() for s in v["seeds"] if set(own[s][key][n]["rates"]) != set(v["rates"])]
    cells = []
    for seed, on_common, ((frame, damping), by_n) in rows:
        for n, v in by_n.items():
            rule = P.size_scaled_rate(study[top]["fit_rate"], int(top), n, "brazilian", frame, damping)
            fr, fit = v["fit_rate"], v["fit"]
            who = str(seed) if seed is not None else ",".join(map(str, v["seeds"])) + " (mean ft)"
            rates = ", ".join(f"{r:g}" for r in sorted(v["rates"])) + (" (the rates every seed ran)" if on_common else "")
            slow = "-" if fit is None else f"{fit['slowest_pct']:+.1f}" + (" (unsettled)" if v["unsettled"] else "")
            cells.append(((frame, damping, n, on_common, seed is None, seed or 0),
                          f"| {n} | {v['L_mm']:.0f} | {who} | {rates} | " + ("-" if fr is None else f"{fr:.3f}, {v['x']:.4f}") + f" | {slow} | {rule:g} |"))
    return "\n".join(lines + [line for _, line in sorted(cells)])


def study_table(study, recs):
    """The rate effect of a quasi-static study (scripts/tradeoff.py --quasi-static: each size's seed-mean ft at each rate,
    "diff_pct" against its slowest) in the same units: x from the transit and the slowest rate's peak strain of this
    study's seed-1 point of the same size (the seeds' packings differ by a fraction of a per cent in both)."""
    base = {g[0]["n_particles"]: g[0] for g in point_groups(recs).values() if g[0]["seed"] == 1 and abs(g[0]["H_mm"] / g[0]["D_mm"] - ASPECT) < 0.05}
    lines = ["| n | seeds | slowest rate /s | rate /s: effect %, x, k | the fit's quasi-static rate /s, its x |", "|---|---|---|---|---|"]
    for n in sorted(study, key=int):
        if int(n) not in base:
            continue
        b, rates = base[int(n)], study[n]["rates"]
        r0 = min(float(q) for q in rates)
        cells = []
        for q in sorted(rates, key=float):
            if float(q) == r0:
                continue
            x = (float(q) - r0) * b["transit_s"] / b["eps_peak"]
            eff = rates[q]["diff_pct"]
            cells.append(f"{float(q):g}: {eff:+.1f}, {x:.4f}, {eff / (100 * x):.2f}")
        fr = study[n].get("fit_rate")
        lines.append(f"| {n} | {','.join(map(str, study[n]['seeds']))} | {r0:g} | " + "; ".join(cells) + " | "
                     + ("-" if fr is None else f"{fr:.3f}, {fr * b['transit_s'] / b['eps_peak']:.4f}") + " |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", default="2000,4000,10000,20000", help="sphere counts, and `lab`: the lab specimen's slice (150 mm, L = D/2)")
    ap.add_argument("--rates", default="0.25,1,4")
    ap.add_argument("--aspect", type=float, default=ASPECT, help="the cylinder's L/D (0.5: the slice; 2: a whole 150 x 300 mm cylinder's shape)")
    ap.add_argument("--seeds", default="1")
    ap.add_argument("--damping-frame", default="affine", choices=DAMPING_FRAMES)
    ap.add_argument("--damping", type=float, default=0.2)
    ap.add_argument("--out", default=os.path.join(REPO, "bench", "crack_timing"))
    ap.add_argument("--study", default=STUDY, help="a quasi-static study's JSON (scripts/tradeoff.py --quasi-static) to put in the same units")
    ap.add_argument("--table-only", action="store_true", help="no runs: the table of the points kept in --out")
    a = ap.parse_args()
    try:
        rates, seeds = [float(x) for x in a.rates.split(",")], [int(x) for x in a.seeds.split(",")]
    except ValueError as e:
        sys.exit(f"crack_timing.py: error: --rates and --seeds take comma lists of numbers ({e})")
    ns = parse_sizes(a.n, "brazilian")
    os.makedirs(a.out, exist_ok=True)
    if not a.table_only:
        for n in ns:
            for rate in rates:
                for seed in seeds:
                    name = point_name(n, rate, seed, a.damping_frame, a.damping, a.aspect)
                    rec = analyse(run_point(n, rate, seed, a.damping_frame, a.damping, a.aspect))
                    write_json(os.path.join(a.out, name + ".json"), rec)
                    print(name, json.dumps({k: rec[k] for k in ("ft_MPa", "centre_to_peak_transits", "breaks_at_peak")}), flush=True)
    recs = []
    for f in sorted(os.listdir(a.out)):
        if f.startswith("brazilian-") and f.endswith(".json"):
            with open(os.path.join(a.out, f)) as fh:
                recs.append(json.load(fh))
    for (frame, damping), by_n in quasi_static(recs).items():  # the sizes' quasi-static rates, for bench_scaling.py --studies
        write_json(os.path.join(a.out, tradeoff.qs_name("brazilian", frame, damping) + ".json"), {str(n): v for n, v in by_n.items()})
    write_atomic(os.path.join(a.out, "README.md"), "# How the splitting peak arrives (scripts/crack_timing.py)\n\n"
                 "Each row is a point of `/usr/bin/python3 scripts/crack_timing.py --n N --rates R --seeds S [--aspect 2] "
                 "[--damping-frame F --damping A]` (the defaults: affine, 0.2): C25 splitting, the provisional set, dt_safety 0.8, a constant rate, "
                 "a sample every 20 steps. The rate effect is against the slowest rate of the same size and seed; x is the "
                 "platen strain per wave transit over the slowest rate's peak strain, k the effect over x less the slowest's x "
                 "(one k at every size: a rate effect set by the wave transit); the central crack starts at the 10th "
                 "break within D/4 of the disc's centre (measure.crack_timing). bench/README.md, session 35.\n\n"
                 + table(recs) + "\n")
    if os.path.isfile(a.study):
        with open(a.study) as f:
            study = json.load(f)
        with open(os.path.join(a.out, "README.md"), "a") as f:
            f.write(f"\nThe quasi-static study `{os.path.relpath(a.study, REPO)}` (the seeds' mean ft) in the same units: x = (rate - the "
                    "slowest) x transit / peak strain, the transit and the peak strain at the slowest rate of this page's seed-1 point; "
                    "k = effect / x; the fit's quasi-static rate (tradeoff.qs_fit_rate) in x: rate x transit / peak strain.\n\n" + study_table(study, recs) + "\n"
                    "\nThis page's sizes run at four rates or more, by the same rule (crack_timing.quasi_static, fit_table: each seed; the mean ft of the "
                    "seeds that ran every rate; where the seeds ran different rates, each seed and their mean on the rates they all ran, "
                    "like for like; \"unsettled\": the two slowest rates more than 1 % apart, a slower rate needed), against the rate the scenes' rule "
                    f"gives them (params.size_scaled_rate from the study's n {max(study, key=int)}):\n\n" + fit_table(recs, study) + "\n")
    print(table(recs))


if __name__ == "__main__":
    main()
