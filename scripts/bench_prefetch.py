"""What the law's software prefetch (Law2_ScGeom_ConcretePhys_Concrete.prefetchDistance) saves, side by side in one scene.

    build/yade-concrete -jJ -n -x scripts/bench_prefetch.py [--n 10000] [--distances 0,8,16] [--block 10] [--rounds 30]
        [--out bench/prefetch_n10000_j1.json]

The C25 compression scene (the paper's law, provisional set, 0.5/s) is built and loaded for 50 steps; then blocks of
`--block` steps alternate between the distances (their order reversed every round, so that a slow spell of the
shared host hits all of them), each timed by InteractionLoop's own timer (O.timingEnabled: the loop alone, in ns, not
the wall clock, which O.run's polling quantizes). Per distance: the median of its blocks' ms per step, and the median
over the rounds of its block's time against the first distance's block of the same round (the ratio that counts on
this noisy host). The prefetch changes no result (tests/py/test_law_packing.py), so one scene serves all distances.
"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "py"))

ap = argparse.ArgumentParser()
ap.add_argument("--n", type=int, default=10000)
ap.add_argument("--distances", default="0,8,16", help="prefetchDistance values; the first is the basis of the ratios")
ap.add_argument("--block", type=int, default=10)
ap.add_argument("--rounds", type=int, default=30)
ap.add_argument("--out", default=None, help="JSON of the result (also printed)")
a = ap.parse_args(sys.argv[1:])
distances = [int(x) for x in a.distances.split(",")]
if len(distances) < 2 or min(distances) < 0 or a.block < 1 or a.rounds < 2:
    sys.exit("bench_prefetch: give at least two distances >= 0, --block >= 1 and --rounds >= 2")
if "yade" not in sys.modules:
    from yade_concrete import boot; boot.boot()
from yade_concrete import params as P, scene  # noqa: E402
from yade import O, wrapper  # noqa: E402

p = P.resolve(test="compression", n=a.n, plots=False, progress=False, calibration=P.PROVISIONAL_NAME, fast_start=1.0, strain_rate=0.5)
t = scene.LabTest(p, out=None, verbose=False)
loop = next(e for e in O.engines if isinstance(e, wrapper.InteractionLoop))
law = next(f for f in loop.lawDispatcher.functors if isinstance(f, wrapper.Law2_ScGeom_ConcretePhys_Concrete))
O.run(50, True)
O.timingEnabled = True
ms = {d: [] for d in distances}
for r in range(a.rounds):
    for d in distances if r % 2 == 0 else distances[::-1]:
        law.prefetchDistance = d
        t0 = loop.execTime
        O.run(a.block, True)
        ms[d].append((loop.execTime - t0) * 1e-6 / a.block)
law.prefetchDistance = distances[0]
threads = O.numThreads
entries, real = len(O.interactions), O.interactions.countReal()
rows = []
for d in distances:
    ratio = [x / y for x, y in zip(ms[d], ms[distances[0]])]
    q = statistics.quantiles(ratio, n=4)
    rows.append({"distance": d, "ms_per_step": statistics.median(ms[d]), "ns_per_entry": 1e6 * statistics.median(ms[d]) / entries,
                 "ratio": statistics.median(ratio), "ratio_quartiles": [q[0], q[2]], "blocks_ms": ms[d]})
res = {"command": "scripts/bench_prefetch.py " + " ".join(sys.argv[1:]), "threads": threads, "spheres": len(t.ids),
       "entries": entries, "real": real, "steps": O.iter, "block": a.block, "rounds": a.rounds, "rows": rows}
print(f"-j{threads}: {len(t.ids)} spheres, {entries} entries in the loop ({real} real), {a.rounds} rounds of {a.block} steps")
for row in rows:
    print(f"  prefetchDistance {row['distance']:3d}: InteractionLoop {row['ms_per_step']:6.2f} ms per step ({row['ns_per_entry']:5.1f} ns per entry), "
          f"against {distances[0]}: {row['ratio']:.3f} (quartiles {row['ratio_quartiles'][0]:.3f}-{row['ratio_quartiles'][1]:.3f})")
if a.out:
    from yade_concrete.output import write_atomic

    write_atomic(a.out, json.dumps(res, indent=1))
