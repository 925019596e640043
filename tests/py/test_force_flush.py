"""ConcreteForceFlush: the law's per-thread force buffers give the forces of the paper's law, in O.forces, in the
same step; without the engine (never added, or taken away) the law adds to O.forces directly."""
import pytest
from yade import O, utils
from yade.wrapper import ConcreteForceFlush, InteractionLoop

from test_law import E, bond_first_step, engines, material

R = 1e-3


def pulled_pair(flush, parallel=True):
    """a fixed, b moving away along z at v: bond tension Kn u (Kn = Ec R), u = v t, on a towards b (+z)."""
    m = material(tensileStrength=1e12, cohesion=1e12)
    a, b = (O.bodies.append(utils.sphere(p, R, material=m, fixed=True)) for p in [(0, 0, 0), (0, 0, 2 * R)])
    engines(1.05)
    if flush:
        loop = [k for k, e in enumerate(O.engines) if isinstance(e, InteractionLoop)][0]
        O.engines = O.engines[:loop + 1] + [ConcreteForceFlush(law=O.engines[loop].lawDispatcher.functors[0], parallel=parallel)] + O.engines[loop + 1:]
    O.dt = 1e-7
    bond_first_step(1.05)
    v = 1e-3
    O.bodies[b].state.vel = (0, 0, v)
    return a, b, v


@pytest.mark.parametrize("flush,parallel", [(False, True), (True, True), (True, False)])
def test_forces_are_the_laws_in_the_same_step(flush, parallel):
    a, b, v = pulled_pair(flush, parallel)
    for steps in (2, 1, 10):  # the first step after bonding is not armed yet (and b moves after the law); the later ones are
        O.run(steps, True)
        I = O.interactions[a, b]
        fn = -I.phys.normalForce.dot(I.geom.normal)  # tension
        assert fn == pytest.approx(E * R * -I.geom.penetrationDepth, rel=1e-9)
        assert fn > 0
        assert O.forces.f(a)[2] == pytest.approx(fn, rel=1e-12)  # a is pulled towards b
        assert O.forces.f(b)[2] == pytest.approx(-fn, rel=1e-12)
        assert O.forces.t(a).norm() < 1e-12 * fn * R and O.forces.t(b).norm() < 1e-12 * fn * R


SEEN = []


def test_the_forces_wait_in_the_buffers_until_the_flush():
    """A PyRunner between InteractionLoop and ConcreteForceFlush sees no contact force on a once the buffers are armed
    (the law wrote to its own arrays), and the step's end sees the law's force: the buffered path did the work."""
    from yade.wrapper import PyRunner

    a, b, v = pulled_pair(True)
    k = [i for i, e in enumerate(O.engines) if isinstance(e, ConcreteForceFlush)][0]
    O.engines = O.engines[:k] + [PyRunner(iterPeriod=1, command=f"import test_force_flush as t; t.SEEN.append(O.forces.f({a})[2])")] + O.engines[k:]
    SEEN.clear()
    O.run(6, True)
    fn = -O.interactions[a, b].phys.normalForce.dot(O.interactions[a, b].geom.normal)
    assert fn > 0 and O.forces.f(a)[2] == pytest.approx(fn, rel=1e-12)
    assert SEEN[-1] == 0.0 and SEEN[-2] == 0.0


@pytest.mark.parametrize("how", ["removed", "dead"])
def test_taking_the_engine_away_keeps_the_forces(how):
    a, b, v = pulled_pair(True)
    O.run(5, True)  # armed: the buffers carry the forces
    if how == "removed":  # armed for the next step, then gone
        O.engines = [e for e in O.engines if not isinstance(e, ConcreteForceFlush)]
    else:
        [e for e in O.engines if isinstance(e, ConcreteForceFlush)][0].dead = True
    O.run(1, True)
    I = O.interactions[a, b]
    fn = -I.phys.normalForce.dot(I.geom.normal)
    assert fn > 0
    assert O.forces.f(a)[2] == pytest.approx(fn, rel=1e-12)  # not lost in an unflushed buffer


def test_an_engine_without_its_law_is_an_error():
    pulled_pair(False)
    O.engines = O.engines + [ConcreteForceFlush()]
    with pytest.raises(Exception, match="ConcreteForceFlush.law is not set"):
        O.step()


@pytest.mark.parametrize("parallel", [True, False])
def test_other_engines_forces_add_to_the_flushed_ones(parallel):
    """Forces that other engines add before the flush (through O.forces' per-thread arrays, as the platens' law does)
    and after it (then O.forces is unsynced again) are kept: 1 N + 2 N along x on a, the bond's tension along z."""
    from yade.wrapper import PyRunner

    a, b, v = pulled_pair(True, parallel)
    k = [i for i, e in enumerate(O.engines) if isinstance(e, ConcreteForceFlush)][0]
    O.engines = (O.engines[:k] + [PyRunner(iterPeriod=1, command=f"O.forces.addF({a}, (1, 0, 0))")] + O.engines[k:k + 1]
                 + [PyRunner(iterPeriod=1, command=f"O.forces.addF({a}, (2, 0, 0))")] + O.engines[k + 1:])
    O.run(6, True)
    I = O.interactions[a, b]
    fn = -I.phys.normalForce.dot(I.geom.normal)
    assert fn > 0
    f = O.forces.f(a)
    assert f[0] == pytest.approx(3.0, rel=1e-12) and f[2] == pytest.approx(fn, rel=1e-12)
