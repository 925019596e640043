"""Where a step's time goes: run under callgrind (instruction counts: repeatable whatever else the machine does).

    OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file=cg.out --toggle-collect='*moveToNextTimeStep*' \
        /usr/bin/python3 scripts/profile_step.py
    callgrind_annotate --inclusive=yes cg.out | head -60

The C25 compression scene at 2,000 spheres (`--n N`: others; the main job's law and engines), 230 steps after
bonding; the instruction count of those steps against N is docs/profile.md's session-7 table.
`--direct`: without the scene's ConcreteForceFlush, so that the law adds every contact force to O.forces itself;
`--flush-serial`: with it, but summing its buffers on one thread (ConcreteForceFlush.parallel False, before session 37).
`--timing --chunks K`: also each K steps' time per step, with the collider's runs and the interactions so far.

`--timing [--n N] [--strain-rate R] [--steps K]` instead: YADE's own engine timers (O.timingEnabled, wall clock)
over the whole loading of the scene, or its first K steps, printed as ms per step for each engine, e.g.
`build/yade-concrete -j2 -n -x scripts/profile_step.py --timing --n 10000 --strain-rate 0.585`; `--test brazilian`: the splitting
disc instead; `--damping-frame affine`:
the scene with ConcreteAffineDamping, whose share of the step shows in the table; `--collide-after-bonding`: the
collider run once more right after the scene is built, so that the loop carries no potential pairs of the bonding range.
`--full-sweep` with it: that run gives every bound the
full verletDist, as the bonding step's bounds have, instead of the adaptive sweep length (targetInterv) that starts from
zero displacement. `--diameter 0.15` times the lab cylinder instead of `--n N`; `--damping A`, `--body-order packing|sweep|auto`, `--potential-pairs
keep|drop|auto` (drop: the scenes' own collider run after bonding and the interactions' order restored, the same as
`--collide-after-bonding --full-sweep --interaction-order`; without `--interaction-order`, session 31's drop): those
Params (bench/README.md, session 30: the lab cylinder's engines in both body orders).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "py"))
from yade_concrete.params import BODY_ORDERS, DAMPING_FRAMES, INTEGRATORS, POTENTIAL_PAIRS, TESTS  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--direct", action="store_true")
ap.add_argument("--test", default="compression", choices=TESTS, help="the scene (default compression; brazilian: the splitting disc)")
ap.add_argument("--timing", action="store_true")
ap.add_argument("--n", type=int, default=2000)
ap.add_argument("--diameter", type=float, default=None, help="the specimen by its diameter instead of --n (0.15: the lab cylinder)")
ap.add_argument("--strain-rate", type=float, default=None)
ap.add_argument("--steps", type=int, default=None)
ap.add_argument("--damping-frame", default="absolute", choices=DAMPING_FRAMES, help="Params.damping_frame (affine: ConcreteAffineDamping's share shows)")
ap.add_argument("--damping", type=float, default=None, help="Params.damping (alpha; default: the scene's)")
ap.add_argument("--body-order", default=None, choices=BODY_ORDERS, help="Params.body_order (default: the scene's, auto)")
ap.add_argument("--integrator", default=None, choices=INTEGRATORS, help="Params.integrator (default: the scene's, concrete)")
ap.add_argument("--potential-pairs", default=None, choices=POTENTIAL_PAIRS, help="Params.potential_pairs (default: the scene's, auto)")
ap.add_argument("--collide-after-bonding", action="store_true",
                help="one collider run right after the scene is built: it drops the potential pairs that the bonding range's bounds found")
ap.add_argument("--full-sweep", action="store_true",
                help="with --collide-after-bonding: that run with the collider's targetInterv 0, so that every bound gets the full "
                     "verletDist (the adaptive sweep length would start from the bonding step's zero displacement: a collider run every few steps)")
ap.add_argument("--interaction-order", action="store_true",
                help="with --collide-after-bonding --full-sweep: then ConcreteInteractionOrder, the container back in its objects' "
                     "memory order, as the scenes' drop does since session 32 (without it: session 31's drop)")
ap.add_argument("--chunks", type=int, default=None, metavar="K",
                help="with --timing: also print each K steps' ms per step, the collider's runs so far and the interactions")
ap.add_argument("--ab-integrators", type=int, default=None, metavar="K",
                help="with --timing: the same run with YADE's NewtonIntegrator and ConcreteNewtonIntegrator taking turns every K steps "
                     "(A B B A ...; the trajectories are the same to the last bit), each one's ms per step and engine times apart: "
                     "a side-by-side comparison in one process that the host's slow spells cannot tilt")
ap.add_argument("--flush-serial", action="store_true",
                help="ConcreteForceFlush.parallel False: the buffers summed on one thread through O.forces.addForce (before session 37)")
a = ap.parse_args(sys.argv[1:])
if a.chunks is not None and (a.chunks < 1 or not a.timing):
    ap.error("--chunks K needs --timing and K >= 1")
if a.ab_integrators is not None and (a.ab_integrators < 1 or not a.timing or a.chunks or a.integrator):
    ap.error("--ab-integrators K needs --timing and K >= 1, without --chunks and --integrator (it runs both)")
if a.interaction_order and not (a.collide_after_bonding and a.full_sweep):
    ap.error("--interaction-order needs --collide-after-bonding --full-sweep (the order is restored after that run's erases)")
if "yade" not in sys.modules:
    from yade_concrete import boot; boot.boot()
from yade_concrete import params as P, scene
from yade import O, wrapper
kw = {"strain_rate": a.strain_rate} if a.strain_rate else {}
kw.update({"diameter": a.diameter, "n": None} if a.diameter else {"n": a.n})
if a.damping is not None:
    kw["damping"] = a.damping
if a.body_order is not None:
    kw["body_order"] = a.body_order
if a.integrator is not None:
    kw["integrator"] = a.integrator
if a.potential_pairs is not None:
    kw["potential_pairs"] = a.potential_pairs
p = P.resolve(test=a.test, plots=False, progress=False, calibration=P.PROVISIONAL_NAME, fast_start=1.0,
              damping_frame=a.damping_frame, **kw)  # the paper's law, as docs/profile.md
t = scene.LabTest(p, out=None, verbose=False)
collider = next(e for e in O.engines if isinstance(e, wrapper.InsertionSortCollider))
if a.collide_after_bonding:
    if a.full_sweep:  # with --interaction-order: what --potential-pairs drop does
        moved = scene.drop_potential_pairs(restore_order=a.interaction_order)
        if a.interaction_order:
            print(f"ConcreteInteractionOrder moved {moved} of {len(O.interactions)} entries")
    else:
        collider()  # session 30's: the adaptive sweep length from zero displacement
if a.flush_serial:
    next(e for e in O.engines if e.label == "forceFlush").parallel = False
if a.direct:
    O.engines = [e for e in O.engines if e.label != "forceFlush"]


def ab_integrators(t, collider, k, steps):
    """--ab-integrators K: NewtonIntegrator (A) and ConcreteNewtonIntegrator (B) take turns every K steps, A B B A ..., in
    the run t; each step's wall time and every engine's time go to the integrator of its chunk. The one that comes in
    takes the other's collider maximum (the collider reads it before the step's integration)."""
    import time

    damper = next((e for e in O.engines if isinstance(e, wrapper.ConcreteAffineDamping)), None)
    cur = t.newton
    both = [wrapper.NewtonIntegrator(damping=cur.damping, gravity=cur.gravity, label="newton"),
            wrapper.ConcreteNewtonIntegrator(damping=cur.damping, gravity=cur.gravity, label="newton",
                                             **({} if damper is None else {"affineDamping": damper}))]
    names = [type(e).__name__ for e in both]
    at = list(O.engines).index(cur)

    def use(e, prev):
        e.maxVelocitySq = prev.maxVelocitySq
        engines = list(O.engines)
        engines[at] = e
        O.engines = engines
        collider.newton = e
        t.newton = e

    others = [e for e in O.engines if e is not cur]
    use(both[0], cur)
    wall, done = [0.0, 0.0], [0, 0]
    eng = [{}, {}]
    i0, c, end = O.iter, 0, None if steps is None else O.iter + steps
    while not t.finished and (end is None or O.iter < end):
        v = (0, 1, 1, 0)[c % 4]
        if t.newton is not both[v]:
            use(both[v], t.newton)
        before = {id(e): e.execTime for e in others + both}
        c0, k0 = time.time(), O.iter
        O.run(k if end is None else min(k, end - O.iter), True)
        wall[v] += time.time() - c0
        done[v] += O.iter - k0
        for e in others + [both[v]]:
            name = "newton" if e is both[v] else (e.label or type(e).__name__)
            eng[v][name] = eng[v].get(name, 0) + e.execTime - before[id(e)]
        c += 1
    if not t.finished:
        t.finish(f"max_steps {steps} reached")
    print(f"AB n {len(t.ids)} spheres ({t.body_order} order, potential pairs {t.potential_pairs}), {O.iter - i0} steps in {c} chunks of {k}; "
          f"collider runs {collider.numAction}, interactions {len(O.interactions)} ({O.interactions.countReal()} real)")
    for v in (0, 1):
        if done[v]:
            print(f"  {names[v]:26s} {done[v]} steps, {1e3 * wall[v] / done[v]:.2f} ms per step")
            for name, ns in eng[v].items():
                print(f"    {name:26s} {ns * 1e-6 / done[v]:8.3f} ms per step")
    if all(done):
        print(f"  ConcreteNewtonIntegrator / NewtonIntegrator: step {wall[1] / done[1] / (wall[0] / done[0]):.3f}x")


if a.timing:
    import time

    O.timingEnabled = True
    for e in O.engines:
        e.execTime = 0
    i0, t0, entries0 = O.iter, time.time(), len(O.interactions)
    if a.ab_integrators:
        ab_integrators(t, collider, a.ab_integrators, a.steps)
        sys.exit(0)
    if a.chunks:  # the same run, timed in chunks of K steps: how the step's cost moves along the loading
        end = None if a.steps is None else i0 + a.steps
        while not t.finished and (end is None or O.iter < end):
            c0, k0 = time.time(), O.iter
            O.run(a.chunks if end is None else min(a.chunks, end - O.iter), True)
            print(f"CHUNK steps {k0 - i0}-{O.iter - i0}: {1e3 * (time.time() - c0) / max(O.iter - k0, 1):.2f} ms per step; collider runs "
                  f"{collider.numAction}, interactions {len(O.interactions)} ({O.interactions.countReal()} real)", flush=True)
        if not t.finished:
            t.finish(f"max_steps {a.steps} reached")
    else:
        scene.run(t, max_steps=a.steps)
    steps, wall = O.iter - i0, time.time() - t0
    ms = {e.label or e.__class__.__name__: e.execTime * 1e-6 / steps for e in O.engines}
    print(f"TIMING n {len(t.ids)} spheres ({t.body_order} order, potential pairs {t.potential_pairs}, {type(t.newton).__name__}), {steps} steps, {wall:.1f} s wall = {1e3 * wall / steps:.2f} ms per step; "
          f"interactions in the loop at the start {entries0}, at the end {len(O.interactions)} ({O.interactions.countReal()} real); "
          f"collider runs {collider.numAction}")
    for k, v in ms.items():
        print(f"  {k:28s} {v:8.3f} ms per step ({100 * v * steps / 1e3 / wall:5.1f} %)")
else:
    O.run(200, True)   # past the start
    O.engines[-1].dead = True  # the sampler (Python) out of the profile
    O.run(30, True)
    print(f"done: step {O.iter}, {len(t.ids)} spheres, {O.interactions.countReal()} real interactions")
