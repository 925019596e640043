"""The law on a small bonded block: repeatability at -j1, O.save/O.load continuity, and -j2 against -j1.

The block (regular hexagonal packing, ~400 spheres, bonds within 1.2 x the touching distance) is stretched
dynamically: every sphere starts with the velocity of a uniform strain rate along z, undamped, so bonds break
in tension progressively.
"""
import math

import pytest
from yade import O, pack
from yade.wrapper import (
    Bo1_Sphere_Aabb,
    ConcreteMat,
    ForceResetter,
    Ig2_Sphere_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_ConcreteMat_ConcreteMat_ConcretePhys,
    Law2_ScGeom_ConcretePhys_Concrete,
    NewtonIntegrator,
)

R = 1e-3


def block(threads=1, record=False, sorted_order=False):
    m = O.materials.append(ConcreteMat(young=30e9, poisson=0.2, frictionAngle=math.radians(30), density=2340, tensileStrength=2e6, cohesion=4e6))
    O.bodies.append(pack.regularHexa(pack.inAlignedBox((0, 0, 0), (12 * R, 12 * R, 12 * R)), radius=R, gap=0, material=m))
    O.engines = [
        ForceResetter(),
        # the collider too: its parallel sort creates interactions in a thread-dependent order (yade -j1 has 1 thread)
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=1.2)], ompThreads=threads),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=1.2)],
            [Ip2_ConcreteMat_ConcreteMat_ConcretePhys()],
            [Law2_ScGeom_ConcretePhys_Concrete(recordEvents=record)],
            ompThreads=threads,
            loopOnSortedInteractions=sorted_order,
        ),
        NewtonIntegrator(damping=0.0),
    ]
    rate = 50.0  # 1/s
    for b in O.bodies:
        b.state.vel = (0.0, 0.0, rate * (b.state.pos[2] - 6 * R))
    O.dt = 0.5 * math.sqrt(4 / 3 * math.pi * R**3 * 2340 / (30e9 * R))  # half of sqrt(m/kn)
    O.step()
    O.engines[1].boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
    O.engines[2].geomDispatcher.functors[0].interactionDetectionFactor = 1.0
    return O.engines[2].lawDispatcher.functors[0]


def state():
    return [tuple(b.state.pos) + tuple(b.state.vel) for b in O.bodies]


def counters(law):
    return (law.bondsBrokenTension, law.bondsBrokenShear, law.countBonds())


def test_block_breaks_bonds():
    law = block()
    made = O.engines[2].physDispatcher.functors[0].bondsMade
    assert made > 3 * len(O.bodies)  # hexagonal packing in range 1.2: up to 12 bonds per sphere
    O.run(400, True)
    t, s, intact = counters(law)
    assert t > 0
    assert intact == made - t - s  # every bond is intact or counted broken


def test_repeats_bit_for_bit_at_j1():
    law = block()
    O.run(300, True)
    first, c1 = state(), counters(law)
    O.reset()
    law = block()
    O.run(300, True)
    assert state() == first  # exact equality of every float
    assert counters(law) == c1


def test_save_load_continues_exactly():
    """Bit for bit, with interactions visited in sorted order: O.save keeps only real interactions, so after
    O.load the collider recreates the potential ones in another order, and a body's forces are then summed in
    another order (last-bit differences, tested below)."""
    law = block(record=True, sorted_order=True)
    O.run(150, True)
    O.saveTmp("mid")
    O.run(200, True)
    ref, cref = state(), counters(law)
    eref = law.breakEvents()
    O.loadTmp("mid")
    law = O.engines[2].lawDispatcher.functors[0]
    O.run(200, True)
    assert counters(law) == cref
    assert law.breakEvents() == eref
    assert state() == ref


def test_save_load_unsorted_differs_only_by_round_off():
    law = block()
    O.run(150, True)
    O.saveTmp("mid")
    O.run(200, True)
    ref, cref = state(), counters(law)
    O.loadTmp("mid")
    law = O.engines[2].lawDispatcher.functors[0]
    O.run(200, True)
    assert counters(law) == cref
    scale = max(abs(x) for s in ref for x in s)
    # round-off, amplified by 200 steps of fracturing dynamics (seen: 3e-11 on a scale of 0.1)
    assert max(abs(x - y) for s, t in zip(ref, state()) for x, y in zip(s, t)) <= 1e-6 * scale


def test_j2_matches_j1_counters():
    """Two threads sum contact forces in another order (round-off ~1e-16 relative), which the dynamics then
    amplify: counters may differ by a few bonds. Tolerance: 2 bonds or 2 %, whichever is larger."""
    law = block(threads=1)
    O.run(400, True)
    c1 = counters(law)
    O.reset()
    law = block(threads=2)
    O.run(400, True)
    c2 = counters(law)
    for a, b in zip(c1, c2):
        assert abs(a - b) <= max(2, 0.02 * a)


@pytest.mark.parametrize("distance", [1, 8, 1_000_000])
def test_prefetch_changes_nothing(distance):
    """prefetchDistance only asks the CPU to load memory ahead: the run, with its breaking bonds (interactions
    erased, the container shrinking between steps), is the same to the last bit as without it (0), whatever
    the distance, up to one far beyond the container's end."""
    law = block()
    law.prefetchDistance = 0
    O.run(300, True)
    ref, cref = state(), counters(law)
    assert cref[0] > 0  # bonds broke on the way
    O.reset()
    law = block()
    law.prefetchDistance = distance
    O.run(300, True)
    assert state() == ref
    assert counters(law) == cref


def test_parallel_flush_changes_nothing_with_one_loop_thread():
    """ConcreteForceFlush sums the law's per-thread buffers on every thread straight into O.forces (parallel, the
    default) or on one through O.forces.addForce: with the loop on one thread the sums are the same additions, so the
    breaking block's run is the same to the last bit."""
    from yade.wrapper import ConcreteForceFlush

    runs = []
    for parallel in (False, True):
        O.reset()
        law = block()
        O.engines = O.engines[:3] + [ConcreteForceFlush(law=law, parallel=parallel)] + O.engines[3:]
        O.run(300, True)
        runs.append((state(), counters(law)))
    assert runs[0][1][0] > 0  # bonds broke on the way
    assert runs[1] == runs[0]
