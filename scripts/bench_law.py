"""Per-step cost of our law against stock CohFrictMat (and CpmMat) on the same bonded packing, in one run.

    /usr/bin/python3 scripts/bench_law.py [--n 5000] [--steps 400] [--repeats 3] [--out bench/law.json]

Each measurement is a fresh `build/yade-concrete -jJ` process (OpenMP threads are fixed when yade starts);
laws alternate within each repeat so that machine noise hits them alike; the result is the ratio of medians.
Bonds are unbreakable (huge strengths) so that every law carries the same interactions for the whole run;
the specimen is loaded by a slow uniform compression so that contacts and shear really change.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time

import numpy

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
LAWS = ("concrete", "cohfrict", "cpm")  # also: concrete6d (ours on ScGeom6D: what the 6D geometry costs),
# concrete_flush (ours with ConcreteForceFlush: per-thread force buffers instead of O.forces.addForce per contact)


def spatial_order(xyz, cell):
    """Permutation that puts points in Morton (Z-curve) order of a grid of spacing `cell`.

    Bodies appended in this order sit next to their neighbours in YADE's body container (bench/README.md,
    "Memory order": measured to change nothing). xyz: (n, 3); returns (n,) int.
    Ties (points in one grid cell) keep their input order, so the permutation is deterministic.
    """
    xyz = numpy.asarray(xyz, float)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise ValueError(f"spatial_order: xyz must be (n, 3), got shape {xyz.shape}")
    if not (cell > 0 and math.isfinite(cell)):
        raise ValueError(f"spatial_order: cell must be a positive finite length, got {cell!r}")
    if len(xyz) == 0:
        return numpy.zeros(0, int)
    q = numpy.floor((xyz - xyz.min(axis=0)) / cell).astype(numpy.int64)
    if q.max() >= 1 << 21:
        raise ValueError("spatial_order: more than 2^21 cells along an axis (cell too small)")
    code = numpy.zeros(len(q), numpy.int64)
    for bit in range(21):  # interleave the bits of the three cell indices: x bit 0, y bit 1, z bit 2, ...
        for k in range(3):
            code |= ((q[:, k] >> bit) & 1) << (3 * bit + k)
    return numpy.argsort(code, kind="stable")


def worker(law, n, steps, range_, timing=False, order="packing", verlet=0.1, after_bonding="keep"):
    from yade import O, pack
    from yade import wrapper as w

    R = 2e-3
    side = R * (n * 4.19 / 0.435) ** (1 / 3)  # cube holding ~n spheres (randomDensePack cut to a box: measured)
    cache = os.path.join(os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "yade-concrete", "packings")
    os.makedirs(cache, exist_ok=True)
    sp = pack.randomDensePack(pack.inAlignedBox((0, 0, 0), (side, side, side)), radius=R, rRelFuzz=0, spheresInCell=2000,
                              memoizeDb=os.path.join(cache, "bench-cube.sqlite"), returnSpherePack=True, seed=1)
    if order == "spatial":  # Morton order (spatial_order): neighbours next to each other in the body container
        spheres = list(sp)
        perm = spatial_order([tuple(c) for c, r in spheres], 2 * R)
        sp = pack.SpherePack([spheres[i] for i in perm])
    E, huge = 30e9, 1e30
    if law in ("concrete", "concrete6d", "concrete_flush"):  # concrete6d: ours on ScGeom6D, the cost of the 6D geometry alone
        mat = w.ConcreteMat(young=E, poisson=0.2, frictionAngle=math.radians(30), density=2340, tensileStrength=huge, cohesion=huge)
        ig6 = w.Ig2_Sphere_Sphere_ScGeom6D if law == "concrete6d" else w.Ig2_Sphere_Sphere_ScGeom
        ig, ip, lw = ig6(interactionDetectionFactor=range_), w.Ip2_ConcreteMat_ConcreteMat_ConcretePhys(), w.Law2_ScGeom_ConcretePhys_Concrete()
    elif law == "cohfrict":
        mat = w.CohFrictMat(young=E, poisson=0.2, frictionAngle=math.radians(30), density=2340, normalCohesion=huge, shearCohesion=huge,
                            isCohesive=True, momentRotationLaw=False, fragile=True)
        ig = w.Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=range_)
        ip = w.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False)
        lw = w.Law2_ScGeom6D_CohFrictPhys_CohesionMoment(always_use_moment_law=False)
    else:
        mat = w.CpmMat(young=E, poisson=0.2, frictionAngle=math.radians(30), density=2340, sigmaT=huge, epsCrackOnset=1e10, relDuctility=30, neverDamage=True)
        ig, ip, lw = w.Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=range_), w.Ip2_CpmMat_CpmMat_CpmPhys(), w.Law2_ScGeom_CpmPhys_Cpm()
    m = O.materials.append(mat)
    sp.toSimulation(material=m)
    O.engines = [
        w.ForceResetter(),
        w.InsertionSortCollider([w.Bo1_Sphere_Aabb(aabbEnlargeFactor=range_)], verletDist=verlet * R),
        w.InteractionLoop([ig], [ip], [lw]),
    ] + ([w.ConcreteForceFlush(law=lw)] if law == "concrete_flush" else []) + [
        w.NewtonIntegrator(damping=0.4),
    ]
    c = [side / 2] * 3
    for b in O.bodies:  # slow uniform compression: 1e-3/s
        b.state.vel = tuple(-1e-3 * (b.state.pos[k] - c[k]) for k in range(3))
    O.dt = 0.3 * w.PWaveTimeStep() if hasattr(w, "PWaveTimeStep") else 0.3 * __import__("yade.utils").utils.PWaveTimeStep()
    O.step()
    O.engines[1].boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
    O.engines[2].geomDispatcher.functors[0].interactionDetectionFactor = 1.0
    if after_bonding == "reload-unsorted":  # fresh interactions, allocated in the container's (the collider's sweep) order
        O.saveTmp("bench")
        O.loadTmp("bench")
    if after_bonding in ("collide", "reload"):  # the collider now drops the potential pairs the bonding range's bounds found
        O.engines[1]()
    if after_bonding == "reload":  # fresh interactions, allocated and stored in (id1, id2) order
        O.interactions.serializeSorted = True
        O.saveTmp("bench")
        O.loadTmp("bench")
    O.run(50, True)
    n_intr = sum(1 for i in O.interactions if i.isReal)
    n_all = len(O.interactions)  # real + potential (bounding boxes overlap within the Verlet distance): the loop visits all
    if timing:
        O.timingEnabled = True
        for e in O.engines:
            e.execTime = 0
    t0 = time.perf_counter()
    O.run(steps, True)
    dt = time.perf_counter() - t0
    engines = {e.__class__.__name__: round(e.execTime * 1e-9 / steps * 1e3, 4) for e in O.engines} if timing else None
    n_intr2 = sum(1 for i in O.interactions if i.isReal)
    return {"law": law, "n": len(O.bodies), "steps": steps, "wall_s": dt, "steps_per_s": steps / dt,
            "interactions": n_intr, "interactions_all": n_all, "interactions_end": n_intr2, "engine_ms_per_step": engines}


def measure(law, threads, n, steps, range_, timing=False, order="packing", verlet=0.1, after_bonding="keep"):
    cmd = [os.path.join(REPO, "build", "yade-concrete"), f"-j{threads}", "-n", "-x", __file__, "--worker", law, "--n", str(n),
           "--steps", str(steps), "--range", str(range_), "--order", order, "--verlet", str(verlet), "--after-bonding", after_bonding] + (["--timing"] if timing else [])
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
    for line in r.stdout.splitlines():
        if line.startswith("BENCH "):
            return json.loads(line[6:])
    raise RuntimeError(f"benchmark worker failed ({law}, -j{threads}):\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", default="5000", help="sphere count, or a comma list of counts (then also the exponent of the step cost in N)")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--range", type=float, default=1.5, help="bonding range (interaction detection factor at bonding)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--laws", default=",".join(LAWS))
    ap.add_argument("--out", default=os.path.join(REPO, "bench", "law.json"))
    ap.add_argument("--worker")
    ap.add_argument("--timing", action="store_true", help="also time each engine (O.timingEnabled): ms per step")
    ap.add_argument("--after-bonding", default="keep", choices=("keep", "collide", "reload", "reload-unsorted"),
                    help="after the bonding step: keep the container as it is (the scenes), run the collider once (drops the "
                         "stale potential pairs of the enlarged bounds), that and a save/load with serializeSorted (fresh "
                         "interactions in (id1, id2) order), or a save/load alone (reload-unsorted: fresh interactions in "
                         "the container's order, no stale pairs)")
    ap.add_argument("--order", default="packing",
                    help="body order: 'packing' (randomDensePack's, as the scenes' grown packings: random), 'spatial' (Morton order, "
                         "spatial_order), "
                         "or a comma list of both to compare them in one run (order becomes part of each row)")
    ap.add_argument("--verlet", type=float, default=0.1,
                    help="collider Verlet distance in radii (the scenes use 0.1; YADE's default -0.5 means 0.5): potential interactions "
                         "within it are visited by every step's loop")
    ap.add_argument("--ceiling", action="store_true",
                    help="first run build/omp_ceiling (bench/omp_ceiling.cpp): the -j2 / -j1 speed-up this machine gives without YADE "
                         "for register-only, streaming and random-gather kernels")
    a = ap.parse_args(sys.argv[1:])
    if a.worker:
        print("BENCH " + json.dumps(worker(a.worker, int(a.n), a.steps, a.range, a.timing, a.order, a.verlet, a.after_bonding)), flush=True)
        return
    orders = a.order.split(",")
    bad = [o for o in orders if o not in ("spatial", "packing")]
    if bad:
        ap.error(f"--order: unknown body order {bad[0]!r} (use spatial, packing or both)")
    # one row name per law and body order: "concrete", or "concrete@packing" when orders are compared
    variants = {(f"{law}@{o}" if len(orders) > 1 else law): (law, o) for law in a.laws.split(",") for o in orders}
    laws = list(variants)
    sizes = [int(x) for x in str(a.n).split(",")]
    threads = [int(x) for x in a.threads.split(",")]
    ceiling = None
    if a.ceiling:
        exe = os.path.join(REPO, "build", "omp_ceiling")
        if not os.path.isfile(exe):
            ap.error(f"--ceiling: {exe} is missing (build the project: cmake --build build)")
        ceiling = json.loads(subprocess.run([exe], capture_output=True, text=True, check=True).stdout)
        print("two threads without YADE: " + ", ".join(f"{k} {ceiling[k]['speedup']}x" for k in ("compute", "stream", "gather")), flush=True)
    res = {}
    for n in sizes:
        for j in threads:
            for rep in range(a.repeats):
                order = laws if rep % 2 == 0 else laws[::-1]
                for law in order:
                    r = measure(variants[law][0], j, n, a.steps, a.range, a.timing, variants[law][1], a.verlet, a.after_bonding)
                    res.setdefault((n, law, j), []).append(r)
                    print(f"-j{j} {law:9s} {r['steps_per_s']:8.1f} steps/s  ({r['n']} spheres, {r['interactions']} interactions, {r['interactions_all']} in the loop)", flush=True)

    def med(n, law, j):
        return statistics.median(r["steps_per_s"] for r in res[(n, law, j)])

    table = []
    for n in sizes:
        for j in threads:
            for law in laws:
                cf = "cohfrict" + law[len(variants[law][0]):]  # CohFrictMat with the same body order
                ref = med(n, cf, j) if (n, cf, j) in res else None
                rs = res[(n, law, j)]
                row = {"threads": j, "law": law, "n_req": n, "steps_per_s": round(med(n, law, j), 1), "n": rs[0]["n"],
                       "interactions": rs[0]["interactions"], "step_cost_vs_cohfrict": round(ref / med(n, law, j), 3) if ref else None}
                if a.timing:
                    row["engine_ms_per_step"] = {k: statistics.median(r["engine_ms_per_step"][k] for r in rs) for k in rs[0]["engine_ms_per_step"]}
                table.append(row)
        for law in laws:
            if (n, law, 1) in res and (n, law, 2) in res:
                table.append({"law": law, "n_req": n, "n": res[(n, law, 1)][0]["n"], "speedup_j2_over_j1": round(med(n, law, 2) / med(n, law, 1), 3)})
    if len(sizes) > 1:  # per-step cost against particle count: cost ~ N^slope
        import math

        for law in laws:
            for j in threads:
                x = [math.log(res[(n, law, j)][0]["n"]) for n in sizes]
                y = [math.log(1.0 / med(n, law, j)) for n in sizes]
                mx, my = sum(x) / len(x), sum(y) / len(y)
                slope = sum((u - mx) * (v - my) for u, v in zip(x, y)) / sum((u - mx) ** 2 for u in x)
                table.append({"law": law, "threads": j, "step_cost_exponent": round(slope, 3), "sizes": [res[(n, law, j)][0]["n"] for n in sizes]})
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"command": " ".join(["scripts/bench_law.py"] + sys.argv[1:]), "machine_cores": os.cpu_count(), "omp_ceiling": ceiling, "table": table}, f, indent=1)
    os.replace(tmp, a.out)
    print("\n| spheres | threads | law | steps/s | step cost / CohFrictMat's |\n|---|---|---|---|---|")
    for row in table:
        if "steps_per_s" in row:
            print(f"| {row['n']} | {row['threads']} | {row['law']} | {row['steps_per_s']} | {row['step_cost_vs_cohfrict']} |")
    for row in table:
        if "speedup_j2_over_j1" in row:
            print(f"-j2 / -j1 speed-up, {row['law']}, {row['n']} spheres: {row['speedup_j2_over_j1']}")
        if "step_cost_exponent" in row:
            print(f"step cost ~ N^{row['step_cost_exponent']}, {row['law']}, -j{row['threads']}, spheres {row['sizes']}")


if __name__ == "__main__":
    main()
