"""Speed against accuracy for the C25 tests (issue 7): one-at-a-time sweeps of resolution, time-step safety,
strain rate and damping around a base point; errors against the most accurate point, seed spreads; a table
(markdown + JSON) and a Pareto plot (error against wall time).

    /usr/bin/python3 scripts/tradeoff.py [--tests compression,brazilian] [--seeds 1,2,3] [--out bench/tradeoff]
    /usr/bin/python3 scripts/tradeoff.py --quasi-static [--tests compression] [--seeds 1,2] [--n 1000,2000,4000,10000,20000] [--damping-frame affine|running] [--damping 0.2] [--damping-transits 0.3]

    /usr/bin/python3 scripts/tradeoff.py --fast-start [--tests compression,brazilian] [--seeds 1,2,3] [--points fast,balanced,accurate,n4000,n10000,n20000]

--fast-start: instead, the fast start (Params.fast_start, loading.py) at 4, 8 and 16 times the rate until damage begins
(2e-4 of the bonds broken), and at 8 until a later end (tradeoff.FS_UNTIL), each run paired with the same point and seed
at a constant rate: the presets' points and the slowest rate of 4,000, 10,000 (and, at 8 only, 20,000) spheres
(tradeoff.fs_points; --points runs some); writes fast_start.json and .md.

    /usr/bin/python3 scripts/tradeoff.py --fast-start --grades C20,C25,C30 [--tests compression,brazilian] [--seeds 31,...,40] [--variants 8:0.5]

--fast-start --grades: the fast start of the calibrated grades (calibration/<grade>.json), whose scattered bond strengths
break from the first steps, so that a stress ends it (loading.onset_stress): their validation seeds at the presets'
fast start, each paired with its constant-rate run kept in calibration/runs/ (tradeoff.fs_grade_pairs); writes
fast_start_grades.json and .md. --variants: the fast starts run, as factor:load (load: Params.fast_start_load, the
fraction of the lab strength that ends it; default the presets' factor at the default load).

    /usr/bin/python3 scripts/tradeoff.py --presets --damping-frame affine [--tests compression,brazilian] [--seeds 1,2,3]

--presets: the speed presets' rate with another damping frame (Params.damping_frame): the balanced preset's point at
1, 2 and 4 /s (tradeoff.PF_RATES), at a constant rate and with the presets' fast start, against the sweep's reference;
the rule that picked the presets picks the rate of balanced and fast, a rate that stays within the preset's tolerance
where it is scaled to larger specimens (read off that frame's quasi-static study, which must be run first)
(tradeoff.preset_frame_study; params.PRESET_FRAME holds them); writes presets_<frame>.json and .md.

--quasi-static: instead, the quasi-static rate of each size of the size-scaling series, measured: the C25 test
(compression unless --tests says otherwise) at 0.25, 0.5, 1 and 2 /s for n 1000-20000, and 0.125/s where the peak
still moved between 0.25 and 0.5/s (tradeoff.qs_rates, QS_N; --n runs some of the sizes), each rate on the same seeds; writes quasi_static.json (compression; read by
scripts/bench_scaling.py) or quasi_static_<test>.json, and the same .md, into --out, with every size whose runs are
kept there, a fit of each size's strength against the rate (f0 + a rate^p) and the rate read off it, and the
exponents of both rates against n (params.QS_RATE_EXPONENT holds the fit's). --damping-frame affine: the same study
with the damping of the velocity fluctuation (Params.damping_frame, ConcreteAffineDamping; 0.25/s the slowest rate at
every size, tradeoff.QS_SLOWEST_FRAME; up to 4/s, QS_RATES_FRAME), written to quasi_static[_<test>]_affine.json and .md.
--damping A: the same study with the damping alpha A (tradeoff.BASE's: 0.4), written to
quasi_static[_<test>][_<frame>]_dampingA.json and .md (session 17: how much of the rate effect is the damping's).
--damping-frame running: with the damping of each body's fluctuation about its running-mean velocity
(ConcreteRunningDamping, session 34; the affine study's rates and 8, 16/s), written to quasi_static[_<test>]_running[_dampingA].json;
--damping-transits T its time scale in wave transits (Params.damping_transits otherwise), adding _transitsT.

Every run is kept as one JSON in the results folder: a stopped sweep resumes where it was.
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "py"))
from yade_concrete.params import DAMPING_FRAMES  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tests", help="default compression,brazilian (the sweep), compression (--quasi-static)")
    ap.add_argument("--seeds", default=None, help="default 1,2,3 (--fast-start --grades: 31,...,40, tradeoff.FS_GRADE_SEEDS)")
    ap.add_argument("--grade", default="C25")
    ap.add_argument("--out", default="bench/tradeoff")
    ap.add_argument("--table-only", action="store_true", help="no runs: the table and plot from the runs kept so far")
    ap.add_argument("--reverse", action="store_true", help="run the points most expensive first (a second sweep process on the same folder)")
    ap.add_argument("--quasi-static", action="store_true", help="the quasi-static rate of each size (see above)")
    ap.add_argument("--n", help="--quasi-static: the sizes to run (default: all of tradeoff.QS_N)")
    ap.add_argument("--damping-frame", default="absolute", choices=DAMPING_FRAMES,
                    help="--quasi-static, --presets: the velocity the damping acts on (Params.damping_frame); affine writes quasi_static[_<test>]_affine")
    ap.add_argument("--damping", type=float, help="--quasi-static: the damping alpha of every run (default tradeoff.BASE's, 0.4; see above)")
    ap.add_argument("--damping-transits", type=float, help="--quasi-static --damping-frame running: the running mean's time scale in wave "
                                                           "transits (default Params.damping_transits; another writes ..._transitsT)")
    ap.add_argument("--fast-start", action="store_true", help="the fast start's effect and saving (see above)")
    ap.add_argument("--presets", action="store_true", help="the presets' rate under --damping-frame (see above)")
    ap.add_argument("--points", help="--fast-start: the points to run (labels of tradeoff.fs_points; default all)")
    ap.add_argument("--grades", help="--fast-start: instead, these calibrated grades (see above)")
    ap.add_argument("--variants", help="--fast-start --grades: factor:load pairs (see above)")
    a = ap.parse_args()
    if a.damping_frame != "absolute" and not (a.quasi_static or a.presets):
        sys.exit("tradeoff.py: error: --damping-frame goes with --quasi-static or --presets")
    if a.presets and a.damping_frame == "absolute":
        sys.exit("tradeoff.py: error: --presets needs --damping-frame (the presets themselves are NewtonIntegrator's: see the sweep)")
    if a.damping is not None and not a.quasi_static:
        sys.exit("tradeoff.py: error: --damping goes with --quasi-static")
    if a.damping_transits is not None and not (a.quasi_static and a.damping_frame == "running"):
        sys.exit("tradeoff.py: error: --damping-transits goes with --quasi-static --damping-frame running")
    if a.damping_transits is not None and not (math.isfinite(a.damping_transits) and a.damping_transits > 0):
        sys.exit(f"tradeoff.py: error: --damping-transits must be a finite number > 0, got {a.damping_transits:g}")
    if a.damping is not None and not 0 <= a.damping < 1:
        sys.exit(f"tradeoff.py: error: --damping must be in [0, 1), got {a.damping:g}")
    if a.grades and not a.fast_start:
        sys.exit("tradeoff.py: error: --grades goes with --fast-start")
    from yade_concrete import boot

    boot.boot()
    from yade_concrete import output, tradeoff

    if a.seeds is None:
        a.seeds = ",".join(map(str, tradeoff.FS_GRADE_SEEDS)) if a.grades else "1,2,3"

    if a.quasi_static:
        return quasi_static(a, tradeoff, output)
    if a.presets:
        return presets(a, tradeoff, output)
    if a.fast_start and a.grades:
        return fast_start_grades(a, tradeoff, output)
    if a.fast_start:
        return fast_start(a, tradeoff, output)
    pts = tradeoff.points(tuple((a.tests or "compression,brazilian").split(",")), tuple(int(s) for s in a.seeds.split(",")))
    recs = collect(a, pts, tradeoff, lambda test, fields, seed, r: f"{test} {fields} seed {seed}: fc {r.get('fc_MPa')} ft {r.get('ft_MPa')} "
                   f"E {r.get('E_GPa')} {r['wall_s']:.1f} s")
    rows = tradeoff.table(recs)
    output.write_json(os.path.join(a.out, "table.json"), rows)
    lines = ["| test | axis | value | N | seeds | wall s | steps | Mparticle-steps | measure: value (error vs reference %, seed spread %) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["axis"] == "seed spread":
            lines.append(f"| {r['test']} | seed spread of {r['value']} | | | | | | | base {r['base_pct']:.2f} %, reference {r['reference_pct']:.2f} % |"
                         if r["base_pct"] is not None and r["reference_pct"] is not None else f"| {r['test']} | seed spread | {r['value']} | | | | | | n/a |")
            continue
        cells = []
        for k in ("fc_MPa", "E_GPa", "ft_MPa"):
            if k in r and r[k] is not None:
                e, sp = r.get(f"err_{k}_pct"), r.get(f"spread_{k}_pct")
                err = "no reference yet" if e is None else f"{e:+.1f}"
                cells.append(f"{k} {r[k]:.3g} ({err}{'' if sp is None else f', {sp:.1f}'})")
        lines.append(f"| {r['test']} | {r['axis']} | {'' if r['value'] is None else r['value']} | {r['n_particles']:.0f} | {r['seeds']} | {r['wall_s']:.1f} | "
                     f"{r['steps']:.0f} | {r['mpsteps']:.1f} | {'; '.join(cells)} |")
    for k, what in (("wall_s", "wall time"), ("steps", "steps")):
        x = tradeoff.scaling_exponent(recs, k)
        if x is not None:
            lines.append(f"\nCompression at the quasi-static rate of each size (rate = 0.5/s (2000/n)^(1/3), seed 1, n {tradeoff.SCALING_N}): "
                         f"{what} ~ N^{x:.2f}")
    for test in sorted({r["test"] for r in recs}):
        for tol in (2, 5):
            r = tradeoff.cheapest_within(rows, test, tol)
            if r is not None:
                lines.append(f"\n{test}: cheapest point with the strength within {tol} % of the reference (E within {max(tol, 5)} %): {r['axis']} {'' if r['value'] is None else r['value']} "
                             f"({r['fields']}; {r['mpsteps']:.1f} Mparticle-steps, {r['wall_s']:.0f} s)")
    output.write_atomic(os.path.join(a.out, "table.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
        for ax, test, k in ((axs[0], "compression", "fc_MPa"), (axs[1], "brazilian", "ft_MPa")):
            for r in rows:
                if r.get("test") == test and r.get(f"err_{k}_pct") is not None and r["axis"] != "seed spread":
                    ax.scatter(r["wall_s"], abs(r[f"err_{k}_pct"]), label=f"{r['axis']}={r['value']}" if r["axis"] not in ("base", "reference") else r["axis"])
                    ax.annotate(f"{r['axis']}={r['value']}" if r["axis"] not in ("base", "reference") else r["axis"], (r["wall_s"], abs(r[f"err_{k}_pct"])), fontsize=7)
            ax.set_xscale("log")
            ax.set_xlabel("wall time per run [s] (2 cores)")
            ax.set_ylabel(f"|error of {k}| vs reference [%]")
            ax.set_title(f"C25 {test}")
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "pareto.png"), dpi=110)
    except ImportError:
        pass


def collect(a, pts, tradeoff, describe):
    """Each point's run: the kept one, else run now (--table-only: kept ones only); a new run is printed by describe."""
    recs = []
    for k, (test, fields, seed) in enumerate(pts[::-1] if a.reverse else pts):
        if a.table_only:
            path = os.path.join(a.out, "runs", tradeoff.key(test, fields, seed, a.grade) + ".json")
            if os.path.isfile(path):
                with open(path) as f:
                    recs.append(json.load(f))
            continue
        r = tradeoff.run_point(test, fields, seed, a.grade, os.path.join(a.out, "runs"))
        recs.append(r)
        print(f"[{k+1}/{len(pts)}] {describe(test, fields, seed, r)}", flush=True)
    return recs


def seeds_and_tests(a, tradeoff, default_tests):
    """--seeds as ints and --tests (default default_tests) as names; exits naming an unknown test."""
    tests = (a.tests or default_tests).split(",")
    bad = [t for t in tests if t not in tradeoff.KEYS]
    if bad:
        sys.exit(f"tradeoff.py: error: --tests {','.join(bad)}: not a test (known: {', '.join(tradeoff.KEYS)})")
    return tuple(int(s) for s in a.seeds.split(",")), tests


def quasi_static(a, tradeoff, output):
    given = tradeoff.QS_N if a.n is None else a.n.split(",")
    unknown = [str(n) for n in given if str(n).strip() not in map(str, tradeoff.QS_N)]
    if unknown:
        sys.exit(f"tradeoff.py: error: --n {','.join(unknown)}: not a size of the quasi-static study (tradeoff.QS_N: {tradeoff.QS_N})")
    seeds, tests = seeds_and_tests(a, tradeoff, "compression")
    sizes = [int(n) for n in given]
    for test in tests:
        k_s = tradeoff.KEYS[test][0]
        frame = a.damping_frame
        damping = tradeoff.BASE["damping"] if a.damping is None else a.damping
        transits = a.damping_transits
        recs = collect(a, tradeoff.qs_points(seeds, sizes, test, frame, damping, transits), tradeoff, lambda test, fields, seed, r: f"{test} n {fields['n']} rate {fields['strain_rate']} "
                       f"seed {seed}: {k_s} {r[k_s]:.3f} {r['steps']} steps {r['wall_s']:.1f} s")
        # the table: every size whose runs are kept, not only those run now
        recs += collect(argparse.Namespace(**dict(vars(a), table_only=True)), [p for p in tradeoff.qs_points(seeds, test=test, frame=frame, damping=damping, transits=transits)
                                                                         if p[1]["n"] not in sizes],
                        tradeoff, None)
        qs = tradeoff.quasi_static(recs, test=test, frame=frame, damping=damping, transits=transits)
        name = tradeoff.qs_name(test, frame, damping, transits)
        output.write_json(os.path.join(a.out, name + ".json"), {str(n): v for n, v in qs.items()})
        what = {"compression": "fc'", "brazilian": "ft"}[test]
        flag = (("" if frame == "absolute" else f" --damping-frame {frame}") + ("" if damping == tradeoff.BASE["damping"] else f" --damping {damping:g}")
                + ("" if transits is None else f" --damping-transits {transits:g}"))
        lines = [f"`/usr/bin/python3 scripts/tradeoff.py --quasi-static --tests {test} --seeds {a.seeds}{flag}`: {a.grade} {test} (the provisional set), "
                 f"damping {damping:g}{'' if frame == 'absolute' else ' of the velocity fluctuation (' + frame + ')'}"
                 f"{'' if frame != 'running' else ' over ' + format(tradeoff.qs_base(frame, damping, transits)['damping_transits'], 'g') + ' wave transits'}, dt_safety {tradeoff.BASE['dt_safety']}; {what} is the mean over the seeds, its change against "
                 f"the slowest rate in %. The quasi-static rate is the fastest one within {tradeoff.QS_TOL_PCT:g} % (with every slower one); "
                 f"'-': a rate not in that size's study (tradeoff.qs_rates).", "",
                 "| n | seeds | " + " | ".join(f"{v:g}/s: {what} MPa (change %), steps" for v in tradeoff.QS_RATES_FRAME[frame]) + " | quasi-static rate | fit f0 + a rate^p: f0 MPa, p (slowest rate against f0 %) | the fit's quasi-static rate |",
                 "|---|---|" + "---|" * len(tradeoff.QS_RATES_FRAME[frame]) + "---|---|---|"]
        for n, v in qs.items():
            cells = [f"{v['rates'][r][k_s]:.2f} ({v['rates'][r]['diff_pct']:+.1f}), {v['rates'][r]['steps']:.0f}" if r in v["rates"] else "-"
                     for r in tradeoff.QS_RATES_FRAME[frame]]
            lines.append(f"| {n} | {','.join(map(str, v['seeds']))} | " + " | ".join(cells) + f" | {'-' if v['rate'] is None else format(v['rate'], 'g') + '/s'} | "
                         + ("-" if v["fit"] is None else f"{v['fit']['f0']:.2f}, {v['fit']['p']:.2f} ({v['fit']['slowest_pct']:+.1f})")
                         + f" | {'-' if v['fit_rate'] is None else format(v['fit_rate'], '.3f') + '/s'} |")
        lines.append(f"\nThe fit is least squares over each size's rates (tradeoff.qs_rate_fit, p within {tradeoff.QS_FIT_P}): f0 estimates "
                     f"the zero-rate {what}; it has one degree of freedom per rate beyond three, so read it where the rate effect is larger than the seed noise. "
                     f"The fit's quasi-static rate is where the fit is {tradeoff.QS_TOL_PCT:g} % above its value at the slowest rate (tradeoff.qs_fit_rate): "
                     f"the same rule on a continuous rate axis.")
        unsettled = tradeoff.qs_unsettled(qs)
        if unsettled:
            lines.append(f"\nThe peak has not stopped changing at its slowest rate at n {unsettled} (the two slowest rates differ by more "
                         f"than {tradeoff.QS_TOL_PCT / 2:g} %): a slower rate there (tradeoff.QS_SLOWEST) would move the reference.")
        for key, which in (("rate", "The quasi-static rate"), ("fit_rate", "The fit's quasi-static rate")):
            b = tradeoff.qs_rate_exponent(qs, key)
            if b is not None:
                lines.append(f"\n{which} against the particle count (least squares in log-log over n {sorted(n for n in qs if qs[n][key])}): "
                             f"rate ~ n^{b:.3f}")
        output.write_atomic(os.path.join(a.out, name + ".md"), "\n".join(lines) + "\n")
        print("\n".join(lines))


def presets(a, tradeoff, output):
    from yade_concrete import params as P

    seeds, tests = seeds_and_tests(a, tradeoff, "compression,brazilian")
    frame = a.damping_frame
    out, picks, lines = {}, [], [f"`/usr/bin/python3 scripts/tradeoff.py --presets --damping-frame {frame} --tests {','.join(tests)} --seeds {a.seeds}`: "
                      f"{a.grade} (the provisional set), the balanced preset's point with the damping of the velocity fluctuation "
                      f"({frame}) at each rate, at a constant rate and with the presets' fast start ({P.FAST_START:g}, at most "
                      f"{tradeoff.PF_FAST_RATE:g}/s, until {P.FAST_START_UNTIL:g} of the bonds broken), against the reference (NewtonIntegrator's damping, "
                      f"{tradeoff.REFERENCE}); means over the seeds. A preset's rate: the cheapest constant-rate point within its "
                      f"tolerance (E within 5 %), with the seed spread within it too, whose fast start moves the strength and E by "
                      f"at most {tradeoff.FS_TOL_SHARE:g} of it, and which, scaled to the larger sizes of the quasi-static study "
                      f"({tradeoff.qs_name('<test>', frame)}.json) as a larger specimen gets it, stays at or below that study's rate at the "
                      f"preset's tolerance there (tradeoff.pf_scaled_ok).", "",
             "| test | rate /s, fast start | strength MPa (vs reference %, seed spread %) | E GPa (vs reference %) | steps | fast start: strength change %, E change %, steps saved % | scaled to a larger specimen: rate / the quasi-static study's rate at the preset's tolerance |",
             "|---|---|---|---|---|---|---|"]
    for test in tests:
        k_s = tradeoff.KEYS[test][0]
        recs = collect(a, tradeoff.pf_runs(test, frame, seeds), tradeoff, lambda test, fields, seed, r: f"{test} {fields} seed {seed}: "
                       f"{k_s} {r[k_s]:.3f} {r['steps']} steps {r['wall_s']:.1f} s")
        qs_path = os.path.join(a.out, tradeoff.qs_name(test, frame) + ".json")
        if not os.path.isfile(qs_path):
            sys.exit(f"tradeoff.py: error: no {qs_path}: run the quasi-static study first (--quasi-static --tests {test} --seeds 1,2 --damping-frame {frame})")
        with open(qs_path) as f:
            qs = {int(n): dict(v, rates={float(r): x for r, x in v["rates"].items()}) for n, v in json.load(f).items()}
        st = tradeoff.preset_frame_study(recs, test, frame, seeds, qs)
        out[test] = st
        for r in st["rows"]:
            fs = r["fast_start"]
            e = f"{r['E_GPa']:.2f} ({r['err_E_GPa_pct']:+.1f})" if r.get("E_GPa") is not None else "-"
            fsc = "-" if fs is None else (f"{fs['diff_pct']:+.2f}, " + ("-" if fs.get("E_diff_pct") is None else f"{fs['E_diff_pct']:+.2f}")
                                          + f", {fs['steps_saved_pct']:.0f}")
            sc = "; ".join(f"{name}: " + ", ".join(f"n {n} {x:.3g} / {q:.3g}" for n, (x, q) in v["sizes"].items()) + ("" if v["ok"] else " (too fast)")
                           for name, v in r["scaled"].items())
            lines.append(f"| {test} | {r['rate']:g}, {r['fast_start_factor']:g} | {r[k_s]:.2f} ({r[f'err_{k_s}_pct']:+.1f}, {r[f'spread_{k_s}_pct']:.1f}) | {e} | "
                         f"{r['steps']:.0f} | {fsc} | {sc} |")
        picks += [f"\n{test}, {name} (within {tol:g} %): " + ("no rate of the study" if st[name] is None else
                                                                                 f"{st[name]['strain_rate']:g}/s, fast start {st[name]['fast_start']:g}")
                  for name, tol in tradeoff.PF_TOL_PCT.items()]
    lines += picks
    name = f"presets_{frame}"
    output.write_json(os.path.join(a.out, name + ".json"), out)
    output.write_atomic(os.path.join(a.out, name + ".md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


def fast_start(a, tradeoff, output):
    from yade_concrete import params as P

    seeds, tests = seeds_and_tests(a, tradeoff, "compression,brazilian")
    labels = None if a.points is None else a.points.split(",")
    known = tradeoff.fs_points(seeds=seeds)
    if labels and set(labels) - set(known):
        sys.exit(f"tradeoff.py: error: --points {','.join(sorted(set(labels) - set(known)))}: not a point of the study (known: {', '.join(known)})")
    rows = []
    for test in tests:
        k_s = tradeoff.KEYS[test][0]
        recs = collect(a, tradeoff.fs_runs(test, seeds, labels), tradeoff, lambda test, fields, seed, r: f"{test} {fields} seed {seed}: "
                       f"{k_s} {r[k_s]:.3f} {r['steps']} steps {r['wall_s']:.1f} s")
        if labels:  # the table: every point whose runs are kept
            recs += collect(argparse.Namespace(**dict(vars(a), table_only=True)), tradeoff.fs_runs(test, seeds), tradeoff, None)
        rows += [dict(r, test=test) for r in tradeoff.fast_start_study(recs, test, seeds)]
    output.write_json(os.path.join(a.out, "fast_start.json"), rows)
    lines = [f"`/usr/bin/python3 scripts/tradeoff.py --fast-start --tests {','.join(tests)} --seeds {a.seeds}`: {a.grade} (the provisional set). "
             "Each fast start is paired with the same point and seeds at a constant rate; strengths are means over those seeds, "
             "'change' the fast start's against the constant rate's, 'ends at' where the fast start ended in % of the peak strain. Steps, not wall times: the constant-rate runs were made in earlier "
             "sessions, on a host whose load varied.", "",
             "| test | point | n | rate /s | dt_safety | fast start | until bonds broken | its strain per wave transit | seeds | constant: strength MPa (seed spread %) | fast start: strength MPa | change % | E change % | ends at % of peak strain | steps constant / fast | steps saved % |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        f = r["fields"]
        lines.append(f"| {r['test']} | {r['label']} | {f['n']} | {f['strain_rate']:g} | {f['dt_safety']:g} | {r['fast_start']:g} | {r['until']:g} | "
                     f"{'-' if r.get('strain_per_transit') is None else format(r['strain_per_transit'], '.2e')} | {','.join(map(str, r['seeds']))} | "
                     f"{r['constant']:.3f} ({'-' if r['spread_pct'] is None else format(r['spread_pct'], '.1f')}) | {r['fast']:.3f} | {r['diff_pct']:+.2f} | "
                     f"{'-' if r.get('E_diff_pct') is None else format(r['E_diff_pct'], '+.2f')} | {'-' if r['end_pct'] is None else format(r['end_pct'], '.0f')} | "
                     f"{r['steps_constant']:.0f} / {r['steps_fast']:.0f} | {r['steps_saved_pct']:.0f} |")
    for tol in (2, 5):
        lines.append(f"\nThe largest fast start, run at every point, that moved the strength by at most {tradeoff.FS_TOL_SHARE * tol:g} % (and E by at most "
                     f"{tradeoff.FS_TOL_SHARE * max(tol, 5):g} %) at each, both tests (tradeoff.fs_choice, "
                     f"{tradeoff.FS_TOL_SHARE:g} of a {tol} % tolerance): {tradeoff.fs_choice(rows, tol):g}")
        for test in tests:
            lines.append(f"The latest end of {P.FAST_START:g} that kept {test} within the same at every point (tradeoff.fs_until_choice): "
                         f"{tradeoff.fs_until_choice(rows, test, tol):g} of the bonds broken")
    output.write_atomic(os.path.join(a.out, "fast_start.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


def fast_start_grades(a, tradeoff, output):
    from yade_concrete import calibrate, params as P

    seeds = tuple(int(s) for s in a.seeds.split(","))
    tests = (a.tests or "compression,brazilian").split(",")
    grades = a.grades.split(",")
    bad = [t for t in tests if t not in tradeoff.KEYS] + [g for g in grades if g not in P.GRADES]
    if bad:
        sys.exit(f"tradeoff.py: error: {','.join(bad)}: not a test (known: {', '.join(tradeoff.KEYS)}) or grade (known: {', '.join(P.GRADES)})")
    try:
        variants = [(float(v.split(":")[0]), float(v.split(":")[1])) for v in (a.variants or f"{P.FAST_START:g}:{P.Params.fast_start_load:g}").split(",")]
    except (ValueError, IndexError):
        sys.exit(f"tradeoff.py: error: --variants {a.variants}: not factor:load pairs, e.g. 8:0.5,4:0.5")
    runs_dir = calibrate.Setup.runs_dir
    rows = []
    for grade in grades:
        for test in tests:
            for x, load in variants:
                k_s = tradeoff.KEYS[test][0]
                pairs = tradeoff.fs_grade_pairs(grade, test, seeds, x, load)
                got = []
                for k, (s, fc, ff) in enumerate(pairs[::-1] if a.reverse else pairs):
                    c = calibrate.kept_one(fc, runs_dir) if a.table_only else calibrate.run_one(fc, runs_dir)
                    f = calibrate.kept_one(ff, runs_dir) if a.table_only else calibrate.run_one(ff, runs_dir)
                    got.append((s, c, f))
                    if not a.table_only:
                        print(f"[{grade} {test} {x:g}:{load:g} {k+1}/{len(pairs)}] seed {s}: {k_s} {c[k_s]:.3f} -> {f[k_s]:.3f}, "
                              f"{c['steps']} -> {f['steps']} steps", flush=True)
                row = tradeoff.fs_grade_row(grade, test, sorted(got, key=lambda g: g[0]), x, load)
                if row:
                    rows.append(row)
    os.makedirs(a.out, exist_ok=True)
    output.write_json(os.path.join(a.out, "fast_start_grades.json"), rows)

    def g(v, fmt):
        return "-" if v is None else format(v, fmt)

    lines = [f"`/usr/bin/python3 scripts/tradeoff.py --fast-start --grades {a.grades} --tests {','.join(tests)} --seeds {a.seeds}{'' if a.variants is None else ' --variants ' + a.variants}`: the calibrated "
             "grades (calibration/<grade>.json) with a fast start, which a stress ends here (loading.onset_stress: 'load' x the grade's lab "
             "strength), each seed paired with its constant-rate run (calibration/runs/). 'paired' is the mean "
             "of the per-seed changes, with its standard error; 'ends at' where the fast start ended in % of the peak strain.", "",
             "| grade | test | fast start | load | seeds | constant: strength MPa (seed spread %) | fast start: strength MPa | change of the means % | "
             "paired change % (s.e.) | E change % | its strain per wave transit | ends at % of peak strain | steps constant / fast | steps saved % |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['grade']} | {r['test']} | {r['fast_start']:g} | {r['load']:g} | {len(r['seeds'])} | {r['constant']:.3f} ({g(r['spread_pct'], '.1f')}) | {r['fast']:.3f} | "
                     f"{r['diff_pct']:+.2f} | {r['paired_pct']:+.2f} ({g(r['paired_se_pct'], '.2f')}) | {g(r['E_diff_pct'], '+.2f')} | "
                     f"{g(r['strain_per_transit'], '.2e')} | {g(r['end_pct'], '.0f')} | {r['steps_constant']:.0f} / {r['steps_fast']:.0f} | {r['steps_saved_pct']:.0f} |")
    output.write_atomic(os.path.join(a.out, "fast_start_grades.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
