"""Wall time of a calibrated grade's default commands against the same commands with other options, side by side.

/usr/bin/python3 scripts/bench_default.py [--grade C25] [--tests brazilian] [--threads 1,2] [--repeats 3]
    [--seed 1] [--against '--fast-start 1'] [--out bench/default_C25.json]

Each run is the user's command in a fresh process, `build/yade-concrete -jJ -n -x scripts/<test>.py --grade G --seed S
--no-plots`, once as it is (its fast start is the default's: params.CALIBRATED_FAST_START_TESTS) and once with the
options of --against: by default `--fast-start 1` (a constant rate); `--against '--damping-frame affine --damping 0.2'`
times the grade calibrated at that damping (calibration/affine_damping0.2/). Within a repeat the two and the thread
counts alternate, so that a slow spell of the shared host hits both. The default tests are those whose default has a
fast start (against a constant rate; a calibrated grade compresses at a constant rate: both runs would be the same).
The run's own `wall_s` (summary.json: the loading, without the packing) is taken, its median over the repeats, and the
ratio against / default of the medians. The JSON is written after every run ("complete": false until the last one).
"""
import argparse
import json
import os
import shlex
import statistics
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "py"))
from yade_concrete.output import run_summary, write_atomic  # noqa: E402

KEY = {"compression": "fc_MPa", "brazilian": "ft_MPa"}


def run(test, grade, threads, seed, against):
    with tempfile.TemporaryDirectory(prefix="bench-default-") as d:
        out = os.path.join(d, "run")
        cmd = [os.path.join(REPO, "build", "yade-concrete"), f"-j{threads}", "-n", "-x", os.path.join(REPO, "scripts", f"{test}.py"),
               "--grade", grade, "--seed", str(seed), "--no-plots", "--out", out] + list(against or [])
        s = run_summary(cmd, out, REPO)
    return dict(test=test, threads=threads, against=bool(against), steps=s["steps"], wall_s=s["wall_s"], strength=s[KEY[test]],
                fast_start=s.get("fast_start", 1.0), n_particles=s["n_particles"])


def summarize(runs):
    rows = []
    for test in sorted({r["test"] for r in runs}):
        for j in sorted({r["threads"] for r in runs}):
            row = dict(test=test, threads=j)
            for name, against in (("default", False), ("against", True)):
                rs = [r for r in runs if r["test"] == test and r["threads"] == j and r["against"] == against]
                if rs:
                    row[name] = dict(wall_s=statistics.median(r["wall_s"] for r in rs), walls=[round(r["wall_s"], 2) for r in rs],
                                     steps=rs[0]["steps"], strength=rs[0]["strength"], fast_start=rs[0]["fast_start"])
            if "default" in row and "against" in row:
                row["ratio"] = row["against"]["wall_s"] / row["default"]["wall_s"]
            rows.append(row)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grade", default="C25")
    ap.add_argument("--tests", default=None, help="default: params.CALIBRATED_FAST_START_TESTS")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--against", default="--fast-start 1", help="the options of the other command (default '--fast-start 1': a constant rate)")
    ap.add_argument("--out", default=None, help="default bench/default_<grade>.json")
    a = ap.parse_args()
    from yade_concrete import params as P

    if not (a.tests or P.CALIBRATED_FAST_START_TESTS):
        sys.exit("bench_default.py: error: no test of a calibrated grade starts fast by default (params.CALIBRATED_FAST_START_TESTS "
                 "is empty since session 24): give --tests, e.g. --tests brazilian")
    tests, js = (a.tests or ",".join(P.CALIBRATED_FAST_START_TESTS)).split(","), [int(x) for x in a.threads.split(",")]
    bad = [t for t in tests if t not in KEY]
    if bad:
        sys.exit(f"bench_default.py: error: --tests {','.join(bad)}: not a test (known: {', '.join(KEY)})")
    out = a.out or os.path.join(REPO, "bench", f"default_{a.grade}.json")
    against = shlex.split(a.against)
    if not against:
        sys.exit("bench_default.py: error: --against is empty: give the options of the other command, e.g. '--fast-start 1'")
    runs, total = [], a.repeats * len(tests) * len(js) * 2
    for rep in range(a.repeats):
        for test in tests:
            for j in (js if rep % 2 == 0 else js[::-1]):
                for other in ((False, True) if (rep + js.index(j)) % 2 == 0 else (True, False)):
                    r = run(test, a.grade, j, a.seed, against if other else None)
                    runs.append(r)
                    print(f"repeat {rep + 1}: {test} -j{j} {a.against if other else 'default'} (fast start {r['fast_start']:g}): "
                          f"{r['steps']} steps, {r['wall_s']:.1f} s, {r['strength']:.3f} MPa", flush=True)
                    write_atomic(out, json.dumps({"command": " ".join(["scripts/bench_default.py"] + sys.argv[1:]), "grade": a.grade, "seed": a.seed,
                                                  "against": a.against, "complete": len(runs) == total, "runs": runs, "rows": summarize(runs)}, indent=1))
    for r in summarize(runs):
        d, c = r.get("default"), r.get("against")
        print(f"{r['test']} -j{r['threads']}: default (fast start {d['fast_start']:g}) {d['wall_s']:.1f} s, {d['steps']} steps, {d['strength']:.3f} MPa; "
              f"{a.against} (fast start {c['fast_start']:g}) {c['wall_s']:.1f} s, {c['steps']} steps, {c['strength']:.3f} MPa; {r['ratio']:.2f}x")


if __name__ == "__main__":
    main()
