"""Wall time of the C25 compression (or splitting) scene against particle count, at the quasi-static rate of each size (issue 7).

/usr/bin/python3 scripts/bench_scaling.py [--test compression|brazilian] [--n 1000,2000,4000,10000[,lab]] [--threads 1,2] [--repeats 2]
    [--rates transit|measured|fitted [--studies A,B]] [--extrapolate] [--fast-start F] [--damping-frame affine] [--damping A] [--body-orders auto,packing]
    [--potential-pairs keep,drop] [--out bench/scaling.json]
/usr/bin/python3 scripts/bench_scaling.py --table-only bench/scaling.json [--n 4000,10000,20000]   (no runs: a kept one's table)

Each run is the user's command, `build/yade-concrete -jJ -n -x scripts/compression.py --calibration provisional
--n N --strain-rate r(N) --fast-start F --no-plots` (`--test brazilian`: scripts/brazilian.py, its rates from the
splitting study, quasi_static_brazilian[...].json, and ft_MPa for fc_MPa), in a fresh process (F 1, the default: a constant rate; F > 1: the
platens F times faster until damage begins, loading.py); sizes and thread counts alternate within a repeat, so
that a slow spell of the shared host hits all of them. The rate r(N):
- `transit` (default): the loading time is kept a fixed multiple of the wave transit time across the specimen
  (D ~ N^(1/3)): r(N) = rate0 (2000 / N)^(1/3), rate0 = 1/s the balanced preset's. scripts/tradeoff.py
  --quasi-static measured that the rate effect grows with size at least that fast (bench/README.md);
- `measured`: the quasi-static rate of each size as measured by `scripts/tradeoff.py --quasi-static`
  (bench/tradeoff/quasi_static.json: the fastest rate of 0.25, 0.5, 1, 2 /s whose fc' is within 2 % of the
  slowest's at that size, 0.125/s at 10,000-20,000 spheres; a factor-2 grid, so its exponent moves in jumps);
- `fitted`: the same rule read off the fit of each size's rate effect (quasi_static.json's "fit_rate",
  tradeoff.qs_fit_rate: where the fitted fc' is 2 % above its value at the slowest rate), to 3 significant digits.
`lab` in --n is the lab cylinder itself (the lab preset's 150 mm at R = 2 mm, ~95,000 spheres, run as `--diameter
0.15`: the packing `--preset lab` grows; in splitting its slice of length D/2, ~24,000 spheres); a size larger than every one its study measured has no measured rate:
`--extrapolate` gives it the largest measured size's rate scaled by the study's exponent (params.size_scaled_rate, the
rule a preset's rate follows to a larger specimen), and its runs say so ("rate_source").
`--studies A,B` reads the rates from those studies instead, each size's from the first that has it (a larger size that
scripts/crack_timing.py ran at the study's rates, by the same rule: its bench/crack_timing/quasi_static[...].json).
`--damping-frame affine` runs the scenes with the damping of the velocity fluctuation (Params.damping_frame,
ConcreteAffineDamping) and takes `measured` / `fitted` rates from that study's quasi_static_affine.json
(`scripts/tradeoff.py --quasi-static --damping-frame affine`); `--damping A` runs them at the damping alpha A and
takes the rates from that alpha's study (quasi_static[_affine]_dampingA.json, `--quasi-static --damping A`).
`--body-orders auto,packing` runs each size and thread count in each Params.body_order (alternating), with rows and
exponents for each (bench/README.md, session 30); `--potential-pairs keep,drop` the same for Params.potential_pairs
(session 31), `--integrators concrete,yade` for Params.integrator (session 38), and with several lists every
combination.
The run's own `wall_s` (summary.json: the loading, without building the packing) is taken, its median over the
repeats, and the exponent is the least-squares slope of log(wall) on log(particles); the same for steps and for
the time per step. The JSON is written after every run ("complete": false until the last one), so a stopped
benchmark keeps the runs it made.
"""

import argparse
import json
import os
import statistics
import sys
import tempfile

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "py"))
from yade_concrete.tradeoff import scaling_rate as rate  # noqa: E402  (rate0 at n 2000, scaled as n^(-1/3))
from yade_concrete.tradeoff import KEYS  # noqa: E402  (a test's strength first: fc_MPa, ft_MPa)
from yade_concrete.output import run_summary, write_atomic  # noqa: E402
from yade_concrete import params as P  # noqa: E402
from yade_concrete.params import DAMPING_FRAMES  # noqa: E402

LAB_DIAMETER = P.PRESETS["lab"]["compression"]["diameter"]
LAB_NS = {t: P.estimate_n(P.resolve(preset="lab", test=t, calibration="provisional")) for t in P.TESTS}  # `lab` in --n: its row's n
LAB_N = LAB_NS["compression"]
STRENGTH_LABEL = {"fc_MPa": "fc' MPa", "ft_MPa": "ft MPa"}  # the table's column for a run's strength (KEYS[test][0])


def parse_sizes(text, test="compression"):
    """--n: sphere counts and `lab` (LAB_NS[test], the lab specimen), as ints; a clear error for anything else."""
    ns = []
    for tok in text.split(","):
        tok = tok.strip()
        if tok == "lab":
            ns.append(LAB_NS[test])
        elif tok.isdigit() and int(tok) > 0:
            ns.append(int(tok))
        else:
            sys.exit(f"bench_scaling.py: error: --n {text}: {tok!r} is neither a sphere count nor 'lab'")
    return ns


def size_args(n, test="compression"):
    """The scene's options for a size: the lab specimen by its diameter (the lab preset's packing), else --n."""
    return ["--diameter", str(LAB_DIAMETER)] if n == LAB_NS[test] else ["--n", str(n)]


def study_rates(q, ns, extrapolate, frame="absolute", damping=None, test="compression"):
    """{n: (rate, source)} from a study's {n: rate}: its own rate where it measured the size; with `extrapolate`, a size
    beyond the largest it measured gets that size's rate scaled by the study's exponent (params.size_scaled_rate).
    None where a size has no rate (the caller names it)."""
    top = max(q)
    alpha = P.QS_RATE_EXPONENT_BASE_DAMPING if damping is None else damping
    out = {}
    for n in ns:
        if n in q:
            out[n] = (q[n], "the study's rate at this size")
        elif extrapolate and n > top:
            e = P.rate_exponent(test, frame, alpha)[0]
            out[n] = (P.size_scaled_rate(q[top], top, n, test, frame, alpha), f"n {top}'s {q[top]}/s scaled by (n/{top})^{e}")
        else:
            out[n] = None
    return out


def rates_path(frame="absolute", damping=None, test="compression"):
    from yade_concrete.tradeoff import BASE, qs_name

    return os.path.join(REPO, "bench", "tradeoff", qs_name(test, frame, BASE["damping"] if damping is None else damping) + ".json")


def measured_rates(path=rates_path(), key="rate"):
    """{n: quasi-static rate} from scripts/tradeoff.py --quasi-static (key "rate": the rates run; "fit_rate": read off
    the fit, to 3 significant digits)."""
    if not os.path.isfile(path):
        sys.exit(f"bench_scaling.py: error: no {path}: measure the rates first (/usr/bin/python3 scripts/tradeoff.py --quasi-static --seeds 1,2 "
                 f"[--damping-frame affine]), or use --rates transit")
    with open(path) as f:
        return {int(n): v[key] if key == "rate" else float(f"{v[key]:.3g}") for n, v in json.load(f).items() if v.get(key)}


def merged_rates(paths, key="rate"):
    """({n: quasi-static rate}, {n: the study's path}) from several studies (--studies; measured_rates each): each size's
    rate from the first study that has it, e.g. the quasi-static study's sizes and then a larger one that
    scripts/crack_timing.py ran at the study's rates (its quasi_static[...].json, by the same rule)."""
    q, where = {}, {}
    for path in paths:
        for n, v in measured_rates(path, key).items():
            if n not in q:
                q[n], where[n] = v, path
    return q, where


def run(n, threads, strain_rate, seed, fast_start=1.0, frame="absolute", damping=None, rate_source=None, body_order=None, potential_pairs=None,
        test="compression", integrator=None):
    with tempfile.TemporaryDirectory(prefix="bench-scaling-") as d:
        out = os.path.join(d, "run")
        script = "compression.py" if test == "compression" else "brazilian.py"
        cmd = [os.path.join(REPO, "build", "yade-concrete"), f"-j{threads}", "-n", "-x", os.path.join(REPO, "scripts", script),
               "--calibration", "provisional", *size_args(n, test), "--seed", str(seed), "--strain-rate", str(strain_rate),
               "--fast-start", str(fast_start), "--damping-frame", frame, "--no-plots",
               "--out", out] + ([] if damping is None else ["--damping", str(damping)]) + ([] if body_order is None else ["--body-order", body_order])
        cmd += [] if potential_pairs is None else ["--potential-pairs", potential_pairs]
        cmd += [] if integrator is None else ["--integrator", integrator]
        s = run_summary(cmd, out, REPO)
    return {k: s[k] for k in ("n_particles", "steps", "wall_s", KEYS[test][0])} | dict(n=n, threads=threads, strain_rate=strain_rate, fast_start=fast_start,
                                                                           fast_start_until=s.get("fast_start_until"), damping_frame=frame, damping=damping,
                                                                           **({} if rate_source is None else {"rate_source": rate_source}),
                                                                           **({} if body_order is None else {"body_order": body_order}),
                                                                           **({} if potential_pairs is None else {"potential_pairs": potential_pairs}),
                                                                           **({} if integrator is None else {"integrator": integrator}),
                                                                           **({} if test == "compression" else {"test": test}))


def parse_variants(body_orders, potential_pairs, integrators=None):
    """The (body_order, potential_pairs, integrator) of the runs from --body-orders, --potential-pairs and --integrators
    (comma lists; None: the scenes' own, passed as no option): every combination. A value not in params' lists, or one
    given twice, exits."""
    def values(arg, flag, allowed):
        if arg is None:
            return [None]
        vs = arg.split(",")
        if any(v not in allowed for v in vs) or len(set(vs)) != len(vs):
            sys.exit(f"bench_scaling.py: error: {flag} {arg}: give distinct ones of {', '.join(allowed)}")
        return vs

    return [(o, q, i) for o in values(body_orders, "--body-orders", P.BODY_ORDERS) for q in values(potential_pairs, "--potential-pairs", P.POTENTIAL_PAIRS)
            for i in values(integrators, "--integrators", P.INTEGRATORS)]


def slope(xs, ys):
    """Least-squares slope of log(y) on log(x)."""
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


VARIANT_KEYS = ("body_order", "potential_pairs", "integrator")  # the Params a benchmark may vary (--body-orders, --potential-pairs, --integrators)


def variant(r):
    """A run's variant: its body order and potential pairs where the benchmark set them, as one label ("" for none)."""
    return " ".join(r[k] for k in VARIANT_KEYS if r.get(k))


def summarize(runs):
    """Rows (median over the repeats) and exponents for each thread count, and each variant where --body-orders or
    --potential-pairs gave several (exponents keyed by the thread count, or by "J variant", e.g. "1 sweep drop")."""
    rows, exps = [], {}
    for j, order in sorted({(r["threads"], variant(r)) for r in runs}):
        pts = []
        mine = [r for r in runs if r["threads"] == j and variant(r) == order]
        for n in sorted({r["n"] for r in mine}):
            rs = [r for r in mine if r["n"] == n]
            wall = statistics.median(r["wall_s"] for r in rs)
            k_s = strength_key(rs[0])
            row = {"threads": j, "n": n, "n_particles": rs[0]["n_particles"], "strain_rate": rs[0]["strain_rate"], "steps": rs[0]["steps"],
                   "wall_s": wall, "walls": [round(r["wall_s"], 2) for r in rs], "ms_per_step": 1e3 * wall / rs[0]["steps"],
                   k_s: rs[0][k_s], **{k: rs[0][k] for k in VARIANT_KEYS if rs[0].get(k)}}
            rows.append(row)
            pts.append(row)
        if len(pts) >= 2:
            xs = [p["n_particles"] for p in pts]
            exps[f"{j} {order}" if order else j] = {k: slope(xs, [p[k] for p in pts]) for k in ("wall_s", "steps", "ms_per_step")}
    return rows, exps


def strength_key(r):
    """The strength a run or row holds: ft_MPa for a splitting benchmark's (--test brazilian), else fc_MPa."""
    return "ft_MPa" if "ft_MPa" in r else "fc_MPa"


def table(rows, exps):
    k_s = strength_key(rows[0]) if rows else "fc_MPa"
    lines = [f"| threads | n | spheres | rate /s | steps | wall s (median; runs) | ms per step | {STRENGTH_LABEL[k_s]} |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| -j{r['threads']}{' ' + variant(r) if variant(r) else ''} | {r['n']} | {r['n_particles']} | {r['strain_rate']} | {r['steps']} | {r['wall_s']:.1f} ({', '.join(map(str, r['walls']))}) "
                     f"| {r['ms_per_step']:.2f} | {'none' if r[k_s] is None else format(r[k_s], '.2f')} |")
    lines.append("")
    for j, e in exps.items():
        lines.append(f"-j{j}: wall ~ N^{e['wall_s']:.2f} (steps N^{e['steps']:.2f}, time per step N^{e['ms_per_step']:.2f})")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--test", choices=P.TESTS, default="compression", help="the scene (default compression); brazilian: the splitting "
                    "test, at its own study's rates")
    ap.add_argument("--n", default=None, help="the sizes (default 1000,2000,4000,10000; lab: the lab cylinder; with --table-only: every size kept)")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--rates", choices=("measured", "fitted", "transit"), default="transit", help="r(N): see above (default transit)")
    ap.add_argument("--extrapolate", action="store_true", help="--rates measured / fitted: a size beyond the study's largest gets that "
                    "size's rate scaled by the study's exponent (params.size_scaled_rate)")
    ap.add_argument("--studies", default=None, help="--rates measured / fitted: the studies' JSONs to read the rates from, a comma list, "
                    "each size's from the first that has it (default: the test's quasi-static study in bench/tradeoff/; e.g. "
                    "add bench/crack_timing/quasi_static_brazilian_affine_damping0.2.json for 50,000 spheres)")
    ap.add_argument("--rate0", type=float, default=1.0, help="--rates transit: the strain rate at n 2000 (default 1/s, the balanced preset)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fast-start", type=float, default=1.0, help="the platens this many times faster until damage begins (default 1: a constant rate)")
    ap.add_argument("--damping-frame", choices=DAMPING_FRAMES, default="absolute",
                    help="the velocity the damping acts on (Params.damping_frame); measured / fitted rates from that frame's study")
    ap.add_argument("--damping", type=float, help="the damping alpha (default the scenes', 0.4); measured / fitted rates from that alpha's study "
                    "(scripts/tradeoff.py --quasi-static --damping A)")
    ap.add_argument("--body-orders", default=None, help="Params.body_order of the runs, a comma list (e.g. packing,sweep: each size and "
                    "thread count run in each, alternating; rows and exponents for each); default: the scenes' own (auto)")
    ap.add_argument("--potential-pairs", default=None, help="Params.potential_pairs of the runs, a comma list (e.g. keep,drop), as "
                    "--body-orders; with both, every combination; default: the scenes' own (auto)")
    ap.add_argument("--integrators", default=None, help="Params.integrator of the runs, a comma list (e.g. concrete,yade), as "
                    "--body-orders; default: the scenes' own (concrete)")
    ap.add_argument("--out", default=os.path.join(REPO, "bench", "scaling.json"))
    ap.add_argument("--table-only", metavar="JSON", help="no runs: the table and exponents of a kept benchmark's runs (of the sizes in --n, "
                    "e.g. to leave out one whose rate the study capped), printed")
    a = ap.parse_args()
    if a.table_only:
        try:
            with open(a.table_only) as f:
                runs = json.load(f)["runs"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            sys.exit(f"bench_scaling.py: error: --table-only {a.table_only}: not a kept benchmark's JSON ({e.__class__.__name__}: {e})")
        keep = None if a.n is None else set(parse_sizes(a.n, a.test))
        runs = [r for r in runs if keep is None or r["n"] in keep]
        if len({r["n"] for r in runs}) < 2:
            sys.exit(f"bench_scaling.py: error: fewer than two sizes of {a.table_only} left (--n {a.n})")
        print(table(*summarize(runs)))
        return
    a.n = a.n or "1000,2000,4000,10000"
    ns, js = parse_sizes(a.n, a.test), [int(x) for x in a.threads.split(",")]
    variants = parse_variants(a.body_orders, a.potential_pairs, a.integrators)
    if a.rates in ("measured", "fitted"):
        paths = [rates_path(a.damping_frame, a.damping, a.test)] if a.studies is None else [os.path.abspath(p) for p in a.studies.split(",")]
        q, where = merged_rates(paths, key="rate" if a.rates == "measured" else "fit_rate")
        got = study_rates(q, ns, a.extrapolate, a.damping_frame, a.damping, a.test)
        missing = [n for n in ns if got[n] is None]
        if missing:
            sys.exit(f"bench_scaling.py: error: no {a.rates} quasi-static rate for n {missing} in {', '.join(os.path.relpath(p, REPO) for p in paths)} "
                     f"(scripts/tradeoff.py --quasi-static{'' if a.extrapolate else '; --extrapolate for a size beyond its largest'})")
        rates = {n: got[n][0] for n in ns}
        sources = {n: f"{got[n][1]} ({os.path.relpath(where[n if n in where else max(q)], REPO)})" for n in ns}
    else:
        rates, sources = {n: rate(n, a.rate0) for n in ns}, {n: None for n in ns}
    runs = []
    for rep in range(a.repeats):
        for n in (ns if rep % 2 == 0 else ns[::-1]):
            for j in (js if (rep + ns.index(n)) % 2 == 0 else js[::-1]):
                for order, pairs, integrator in (variants if (rep + ns.index(n) + js.index(j)) % 2 == 0 else variants[::-1]):
                    r = run(n, j, rates[n], a.seed, a.fast_start, a.damping_frame, a.damping, sources[n], order, pairs, a.test, integrator)
                    runs.append(r)
                    k_s = KEYS[a.test][0]
                    print(f"repeat {rep + 1}: n {n} -j{j}{' ' + variant(r) if variant(r) else ''}: {r['n_particles']} spheres, {r['steps']} steps, "
                          f"{r['wall_s']:.1f} s, {STRENGTH_LABEL[k_s].split()[0]} {'none' if r[k_s] is None else format(r[k_s], '.2f')} MPa", flush=True)
                    # written after every run: a stopped benchmark keeps the runs it made ("complete": false)
                    save(a, runs, complete=len(runs) == a.repeats * len(ns) * len(js) * len(variants))
    print(table(*summarize(runs)))


def save(a, runs, complete):
    rows, exps = summarize(runs)
    write_atomic(a.out, json.dumps({"command": " ".join(["scripts/bench_scaling.py"] + sys.argv[1:]), "rates": a.rates, "complete": complete,
                                    "runs": runs, "rows": rows, "exponents": exps}, indent=1))


if __name__ == "__main__":
    main()
