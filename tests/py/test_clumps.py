"""Particle shape (params.clump, issue 10): each particle a rigid YADE clump of overlapping spheres with the
volume of the sphere it replaces. Answers known independently: the lens volume of two spheres, the volume of
touching (non-overlapping) members, the clump's mass = density x the sphere's volume, members of one clump never
interacting, each member-member bond's limits = T, C x min(r)^2 (the law's rule, README), bad options refused."""
import math

import numpy as np
import pytest

from yade_concrete import params as P, specimen

N = 200  # params.MIN_PARTICLES: the smallest specimen


pytestmark = pytest.mark.usefixtures("private_packing_cache")  # conftest.py: packings grown here, not in ~/.cache


def test_dimer_member_radius_from_the_lens_formula():
    # two spheres of radius r at distance d = r (overlap 0.5): union = 2 (4/3 pi r^3) - pi (2r - d)^2 (d^2 + 4 d r) / (12 d)
    # = (8/3 - 5/12) pi r^3 = 2.25 pi r^3; same volume as a sphere of radius R: r = R (4 / 6.75)^(1/3)
    R = 2e-3
    assert specimen.clump_member_radius("dimer", 0.5, R) == pytest.approx(R * (4 / 6.75) ** (1 / 3), rel=1e-12)
    off, vu = specimen.clump_template("dimer", 0.5)
    assert np.linalg.norm(off[1] - off[0]) == pytest.approx(1.0)  # d = 2 r (1 - overlap)
    assert vu == pytest.approx(2.25 * math.pi, rel=1e-12)


@pytest.mark.parametrize("name, nm", [("dimer", 2), ("trimer", 3), ("tetra", 4)])
def test_touching_members_union_is_the_sum_and_shape_is_regular(name, nm):
    off, vu = specimen.clump_template(name, 0.0)  # overlap 0: members touch, no common volume
    assert len(off) == nm
    assert vu == pytest.approx(nm * 4 / 3 * math.pi, rel=2e-3)  # the grid integral (trimer, tetra) within 0.2 %
    d = [np.linalg.norm(off[i] - off[j]) for i in range(nm) for j in range(i)]
    assert np.allclose(d, 2.0)  # a regular simplex of edge 2 r
    assert np.allclose(off.mean(axis=0), 0.0)  # centred on the replaced sphere


def test_grid_union_against_lens_formula():
    # the grid integral of the union (used for trimer, tetra) on two overlapping spheres, against the lens formula
    c = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    lens = 2 * 4 / 3 * math.pi - math.pi * (2 - 1) ** 2 * (1 + 4) / 12
    third = np.array([[0.5, 10.0, 0]])  # a third sphere far away: the grid path, plus exactly one sphere
    assert specimen.union_volume(np.vstack([c, third]), 1.0) == pytest.approx(lens + 4 / 3 * math.pi, rel=2e-3)


def test_rotations_are_rotations():
    Q = specimen.random_rotations(np.random.default_rng(1), 50)
    for q in Q:
        assert np.allclose(q @ q.T, np.eye(3), atol=1e-12) and np.linalg.det(q) == pytest.approx(1.0)


@pytest.mark.parametrize("kw, word", [(dict(clump="hexa"), "clump"), (dict(clump="dimer", clump_overlap=1.2), "clump_overlap"),
                                      (dict(clump="dimer", clump_overlap=float("nan")), "clump_overlap"),
                                      (dict(clump="dimer", clump_overlap=-0.1), "clump_overlap")])
def test_bad_clump_options_raise(kw, word):
    with pytest.raises(P.ParamError, match=word):
        P.resolve(test="compression", n=N, **kw)


def test_clump_specimen_bonds_mass_and_measures():
    from yade import O
    import yade.wrapper as w

    from yade_concrete import scene

    p = P.resolve(test="compression", n=N, seed=2, plots=False, progress=False, clump="dimer", clump_overlap=0.5, calibration=P.PROVISIONAL_NAME)
    t = scene.LabTest(p, out=None, verbose=False)
    assert len(t.clump_ids) == N and len(t.ids) == 2 * N
    # every clump has the mass of the sphere it replaced (density x 4/3 pi R^3, R = p.radius: no size spread)
    m = p.density * 4 / 3 * math.pi * p.radius ** 3
    for c in t.clump_ids:
        assert O.bodies[int(c)].isClump and O.bodies[int(c)].state.mass == pytest.approx(m, rel=1e-12)
    # members have the member radius and belong to their clump
    rm = specimen.clump_member_radius("dimer", 0.5, p.radius)
    for i in t.ids:
        b = O.bodies[int(i)]
        assert b.shape.radius == pytest.approx(rm, rel=1e-9) and b.clumpId >= 0
    # no interaction (bond or contact) between members of one clump; every bond's limits = T, C x min(r)^2
    n_bonds = 0
    for I in O.interactions:
        if not I.isReal or not isinstance(I.phys, w.ConcretePhys):
            continue
        assert O.bodies[I.id1].clumpId != O.bodies[I.id2].clumpId
        if I.phys.bonded:
            n_bonds += 1
            assert I.phys.tensileLimit == pytest.approx(p.tensile_strength * rm * rm, rel=1e-12)
            assert I.phys.cohesionLimit == pytest.approx(p.cohesion * rm * rm, rel=1e-12)
    assert n_bonds == len(t.pairs) > 0
    # denser than the sphere packing (the frictionless growth jams sphere specimens at 0.56-0.59)
    assert 1 - t.pk["porosity"] > 0.59
    # gauge bands, platens: both platens touch members, the bands hold members; a few hundred steps load it
    assert len(t.band1) > 0 and len(t.band2) > 0
    O.run(600, True)
    s = t.series
    assert s["stress"][-1] > 0 and s["strain"][-1] > 0
    f1, f2 = s["force_1"][-1], s["force_2"][-1]
    assert abs(f1 - f2) <= 0.1 * max(abs(f1), abs(f2))
    res = t.summary()
    assert res["n_clumps"] == N and res["spheres_per_particle"] == 2.0
    assert res["bonds_per_particle"] == pytest.approx(2 * len(t.pairs) / N)


def test_default_packing_key_unchanged():
    # the sphere specimens keep their cache keys (no clump fields in them)
    p = P.resolve(test="compression", n=800, seed=1)
    _, meta = specimen.packing_key(p)
    assert "clump" not in meta
    q = P.resolve(test="compression", n=800, seed=1, clump="tetra")
    assert specimen.packing_key(q)[0] != specimen.packing_key(p)[0]


def test_dense_packing_option_key_and_validation():
    p = P.resolve(test="compression", n=800, seed=1)
    q = P.resolve(test="compression", n=800, seed=1, dense_packing=True)
    assert specimen.packing_key(q)[0] != specimen.packing_key(p)[0] and specimen.packing_key(q)[1]["dense_packing"] is True
    with pytest.raises(P.ParamError, match="dense_packing"):
        P.resolve(test="compression", n=800, dense_packing="yes")


def test_core_solid_fraction_of_a_cubic_lattice():
    # simple cubic lattice of touching spheres: solid fraction pi/6, whatever part of it is sampled
    R = 1e-3
    g = np.arange(-12, 13) * 2 * R
    X, Y, Z = np.meshgrid(g, g, g + 13 * 2 * R, indexing="ij")
    pk = dict(x=X.ravel(), y=Y.ravel(), z=Z.ravel(), r=np.full(X.size, R), D=20 * R, H=50 * R)
    assert specimen.core_solid_fraction(pk, margin=3.0, grid=50) == pytest.approx(math.pi / 6, abs=0.01)
