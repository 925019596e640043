"""Params.potential_pairs: the potential pairs that the bonding step's enlarged bounds found, dropped by one collider
run right after bonding (drop) or kept until the collider next runs (keep). Answers known independently: the bounds'
size (a sphere's radius plus the collider's verletDist, 0.1 R, against bond_range times the radius), the same bonds and
contacts, the same platen force before any bond breaks (to round-off), and the rule of auto."""
import numpy as np
import pytest

from yade_concrete import params as P
from yade_concrete import specimen

N = 200  # params.MIN_PARTICLES: the smallest specimen


def _scene(pairs, steps):
    from yade import O
    import yade.wrapper as w

    from yade_concrete import scene

    O.reset()
    p = P.resolve(test="compression", n=N, seed=1, plots=False, progress=False, calibration=P.PROVISIONAL_NAME, body_order="packing",
                  potential_pairs=pairs)
    t = scene.LabTest(p, out=None, verbose=False)
    R = np.array([O.bodies[int(i)].shape.radius for i in t.ids])
    size = np.array([np.array(O.bodies[int(i)].bound.max) - np.array(O.bodies[int(i)].bound.min) for i in t.ids])
    entries = len(O.interactions)
    real0 = {(I.id1, I.id2) for I in O.interactions if I.isReal}
    O.run(steps, True)
    broken = sum(1 for I in O.interactions if I.isReal and isinstance(I.phys, w.ConcretePhys) and not I.phys.bonded)
    real = {(I.id1, I.id2) for I in O.interactions if I.isReal}
    return dict(t=t, p=p, R=R, size=size, entries=entries, real0=real0, real=real, broken=broken, F=O.forces.f(t.platens[1])[t.axis])


def test_dropped_pairs_leave_the_bonds_and_the_response():
    steps = 400  # loading, before any bond breaks at these strengths
    k, d = _scene("keep", steps), _scene("drop", steps)
    assert k["t"].potential_pairs == "keep" and d["t"].potential_pairs == "drop"
    R, v = k["R"], 0.1 * k["p"].radius  # the scene's InsertionSortCollider.verletDist
    # the bonding step's bounds stay (bond_range 1.5 x R plus the sweep); dropped: the radius plus the full sweep
    assert np.allclose(k["size"], 2 * (k["p"].bond_range * R + v)[:, None], rtol=1e-12)
    assert np.allclose(d["size"], 2 * (R + v)[:, None], rtol=1e-12)
    assert d["entries"] < 0.7 * k["entries"]
    # the same bonds, and after the loading the same contacts: no new contact was missed
    assert d["real0"] == k["real0"] and len(k["real0"]) > N
    assert d["real"] == k["real"]
    assert k["broken"] == d["broken"] == 0
    assert k["F"] != 0 and d["F"] == pytest.approx(k["F"], rel=1e-9)


def test_auto_drops_where_the_body_order_may_change():
    from yade import O

    from yade_concrete import mpi, scene

    O.reset()
    p = P.resolve(test="compression", n=N, seed=1, plots=False, progress=False, calibration=P.PROVISIONAL_NAME)
    t = scene.LabTest(p, out=None, verbose=False)
    assert p.potential_pairs == "auto"
    assert t.potential_pairs == ("drop" if O.numThreads >= 2 else "keep")
    assert t.resolve_potential_pairs(P.resolve(test="compression", n=N, potential_pairs="keep"), N) == "keep"
    assert specimen.order_free(P.SWEEP_ORDER_MIN_N, 1) and specimen.order_free(N, 2) and not specimen.order_free(P.SWEEP_ORDER_MIN_N - 1, 1)
    assert mpi.MpiLabTest.resolve_potential_pairs(t, p, P.SWEEP_ORDER_MIN_N) == "keep"  # the workers keep the bond range's bounds


def test_bad_potential_pairs_raise():
    from yade_concrete import mpi

    with pytest.raises(P.ParamError, match="potential_pairs"):
        P.resolve(test="compression", n=N, potential_pairs="prune")
    with pytest.raises(P.ParamError, match="potential_pairs"):
        mpi.refuse(P.resolve(test="compression", n=N, calibration=P.PROVISIONAL_NAME, potential_pairs="drop"))
