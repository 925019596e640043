"""Params.body_order: the spheres' ids along the specimen's longest axis (sweep), which the collider then sweeps, or
in the packing's own order. Answers known independently: the axis and order of hand-made points, the threshold and
thread rule of auto, and that the numbering changes no physics (the same spheres at the same places, the same bonds, the same
platen force before any bond breaks, to round-off)."""
import numpy as np
import pytest

from yade_concrete import params as P
from yade_concrete import specimen

N = 200  # params.MIN_PARTICLES: the smallest specimen


def test_sweep_order_of_hand_made_points():
    # extents: x 1, y 3, z 2 -> y; sorted by y: rows 0 (y 0), 2 (1), 3 (2), 1 (3)
    X = [[0, 0, 0], [1, 3, 0], [0.5, 1, 2], [0.2, 2, 1]]
    axis, order = specimen.sweep_order(X)
    assert axis == 1 and order.tolist() == [0, 2, 3, 1]
    # equal extents: the first axis; equal coordinates keep their rows' order
    axis, order = specimen.sweep_order([[0, 5, 0], [2, 5, 2], [1, 5, 1], [1, 5, 1]])
    assert axis == 0 and order.tolist() == [0, 2, 3, 1]


@pytest.mark.parametrize("X", [[1.0, 2.0, 3.0], np.zeros((0, 3)), [[0, 0, 0], [1, float("nan"), 0]]])
def test_sweep_order_refuses_bad_centres(X):
    with pytest.raises(ValueError, match="sweep_order"):
        specimen.sweep_order(X)


def test_auto_sweeps_from_the_threshold_or_two_threads_and_never_clumps():
    p = P.resolve(test="compression", n=N)
    assert p.body_order == "auto"
    assert specimen.body_order(p, P.SWEEP_ORDER_MIN_N - 1) == "packing"  # one thread: the packing's order below the threshold
    assert specimen.body_order(p, P.SWEEP_ORDER_MIN_N - 1, threads=1) == "packing"
    assert specimen.body_order(p, P.SWEEP_ORDER_MIN_N) == "sweep"
    assert specimen.body_order(p, N, threads=2) == "sweep"  # two threads: at any size
    assert specimen.body_order(P.resolve(test="compression", n=N, body_order="sweep"), N) == "sweep"
    assert specimen.body_order(P.resolve(test="compression", n=P.SWEEP_ORDER_MIN_N, body_order="packing"), P.SWEEP_ORDER_MIN_N, threads=2) == "packing"
    clumps = P.resolve(test="compression", n=N, clump="dimer")
    assert specimen.body_order(clumps, P.SWEEP_ORDER_MIN_N) == specimen.body_order(clumps, N, threads=2) == "packing"
    with pytest.raises(ValueError, match="threads"):
        specimen.body_order(p, N, threads=0)


def test_the_scene_goes_by_its_own_threads_and_mpi_by_the_serial_rule():
    from yade import O

    from yade_concrete import mpi, scene

    O.reset()
    p = P.resolve(test="compression", n=N, seed=1, plots=False, progress=False, calibration=P.PROVISIONAL_NAME)
    t = scene.LabTest(p, out=None, verbose=False)
    assert t.order_threads() == O.numThreads
    assert t.body_order == ("sweep" if O.numThreads >= 2 else "packing")
    assert mpi.MpiLabTest.order_threads(t) == 1  # every rank numbers its spheres alike


@pytest.mark.parametrize("kw", [dict(body_order="spatial"), dict(body_order="sweep", clump="dimer")])
def test_bad_body_order_raises(kw):
    with pytest.raises(P.ParamError, match="body_order"):
        P.resolve(test="compression", n=N, **kw)


def _scene(order, steps):
    from yade import O
    import yade.wrapper as w

    from yade_concrete import scene

    O.reset()
    p = P.resolve(test="compression", n=N, seed=1, plots=False, progress=False, calibration=P.PROVISIONAL_NAME, body_order=order)
    t = scene.LabTest(p, out=None, verbose=False)
    X0 = np.array([O.bodies[int(i)].state.pos for i in t.ids])
    pk = np.stack([t.pk["x"], t.pk["y"], t.pk["z"]], axis=1)
    bonds = {tuple(sorted(map(tuple, np.round(X0[np.searchsorted(t.ids, ab)] * 1e9).astype(int).tolist()))) for ab in t.pairs.tolist()}
    axis = next(e for e in O.engines if isinstance(e, w.InsertionSortCollider)).sortAxis
    O.run(steps, True)
    assert O.interactions.countReal() > 0
    broken = sum(1 for I in O.interactions if I.isReal and isinstance(I.phys, w.ConcretePhys) and not I.phys.bonded)
    X = np.array([O.bodies[int(i)].state.pos for i in t.ids])
    return dict(t=t, X0=X0, pk=pk, bonds=bonds, axis=axis, F=O.forces.f(t.platens[1])[t.axis], X=X, broken=broken)


def test_sweep_order_numbers_the_same_spheres_along_the_long_axis():
    steps = 400  # loading, before any bond breaks at these strengths
    a, b = _scene("packing", steps), _scene("sweep", steps)
    assert a["t"].body_order == "packing" and a["axis"] == 0
    assert b["t"].body_order == "sweep" and b["axis"] == 2  # the cylinder is twice as long as wide: along z
    for s in (a, b):  # the packing's rows stay those of the bodies (output.py reads them together)
        assert np.allclose(s["pk"], s["X0"], rtol=0, atol=1e-15)
    assert np.all(np.diff(b["X0"][:, 2]) >= 0)  # ids along z
    assert not np.all(np.diff(a["X0"][:, 2]) >= 0)
    # the same spheres (matched by position), the same bonds, the same response to round-off
    ka, kb = np.lexsort(a["X0"].T), np.lexsort(b["X0"].T)
    assert np.array_equal(a["X0"][ka], b["X0"][kb])
    assert a["bonds"] == b["bonds"] and len(a["bonds"]) > N
    assert a["broken"] == b["broken"] == 0
    assert a["F"] != 0 and b["F"] == pytest.approx(a["F"], rel=1e-9)
    assert np.allclose(a["X"][ka], b["X"][kb], rtol=0, atol=1e-12)
