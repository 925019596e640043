"""ConcreteInteractionOrder: the interaction container put back in its objects' memory order after the collider run of
Params.potential_pairs' drop. Answers known independently: a permutation keeps every pair, a sort run twice moves
nothing the second time, and YADE's own erase (which finds an entry by the index it keeps in the interaction), run on
every loose entry, leaves exactly the real pairs, so the indices were rewritten with the order. The response against keep is
test_potential_pairs.py's (drop restores the order)."""
import numpy as np
import pytest

from yade_concrete import params as P

N = 200  # params.MIN_PARTICLES: the smallest specimen


def _pairs():
    from yade import O

    return [(I.id1, I.id2) for I in O.interactions.all(False)]  # every entry in the container's order (iterating: the real ones)


@pytest.fixture
def scrambled():
    """A bonded specimen after the drop's collider run, without the order restored: erases moved entries about."""
    from yade import O

    from yade_concrete import scene

    O.reset()
    p = P.resolve(test="compression", n=N, seed=1, plots=False, progress=False, calibration=P.PROVISIONAL_NAME, body_order="packing",
                  potential_pairs="keep")
    t = scene.LabTest(p, out=None, verbose=False)
    before = len(O.interactions)
    assert scene.drop_potential_pairs(restore_order=False) == 0
    assert len(O.interactions) < 0.7 * before  # the bonding range's potential pairs went
    return t


def test_the_order_is_a_permutation_and_a_sort(scrambled):
    import yade.wrapper as w

    L1 = _pairs()
    order = w.ConcreteInteractionOrder()
    order()
    L2 = _pairs()
    assert sorted(L2) == sorted(L1) and len(set(L2)) == len(L2)
    assert 0 < order.moved <= len(L1) and order.moved == sum(a != b for a, b in zip(L1, L2))
    order()  # already in order
    assert order.moved == 0 and _pairs() == L2


def test_erase_and_the_run_after_the_order(scrambled):
    from yade import O
    import yade.wrapper as w

    w.ConcreteInteractionOrder()()
    L = _pairs()
    real = {(I.id1, I.id2) for I in O.interactions}  # iterating gives the real ones
    assert 0 < len(real) < len(L)
    # YADE's erase finds each entry by the index it keeps in the interaction, and moves the last entry into its slot: with a
    # stale index it would remove another entry, and a real one could go while a loose one stays
    O.interactions.eraseNonReal()
    assert sorted(_pairs()) == sorted(real)
    for ij in L[:50]:  # every lookup by ids still finds its own pair
        if ij in real:
            assert (O.interactions[ij].id1, O.interactions[ij].id2) == ij
    O.run(300, True)  # the collider runs and erases on its own; the law breaks nothing yet
    assert len(set(_pairs())) == len(O.interactions) > 0
    assert all(np.isfinite(I.phys.normalForce).all() for I in O.interactions)
    assert np.isfinite(O.forces.f(scrambled.platens[1])).all()
