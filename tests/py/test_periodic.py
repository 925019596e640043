"""The platen-free periodic test (py/yade_concrete/periodic.py) against answers known independently of the code:

* a simple cubic lattice of equal touching spheres (spacing 2R) in a periodic cell of 4 x 4 x 4 spheres:
  bonds per sphere 6 at bond range 1.2 (face neighbours, 2R < 2.4R < 2R sqrt 2) and 18 at 1.5 (also the 12 face
  diagonals at 2R sqrt 2 < 3R < 2R sqrt 3); the bonds through the cell faces are those a non-periodic 4^3 block
  lacks (3 x 16 face pairs at 1.2; 576 - 360 = 216 at 1.5);
* the same lattice under uniaxial strain eps along z, lateral stress held at zero: every z bond is shortened by
  2R eps, kn = young 2 R R / (R + R) = young R (the paper's eq. 5), one bond per (2R)^2 of cross-section, so
  sigma_z = kn 2R eps / (2R)^2 = young eps / 2 and sigma_x = sigma_y = 0 (the x and y bonds do not change);
* in tension all z bonds break together when kn 2R eps = T R^2: ft_direct = T R^2 / (2R)^2 = T / 4.
"""
import math

import numpy as np
import pytest

from yade_concrete import params as P, periodic

R = 2e-3
MAT = dict(young=25e9, poisson=0.2, friction_angle=30.0, density=2340.0, tensile_strength=15e6, cohesion=15e6)


def lattice(m=4, radius=R):
    """Simple cubic lattice of m^3 touching spheres in a periodic cell of edge 2R m (plain packing dict)."""
    a = 2 * radius
    g = (np.arange(m) + 0.5) * a
    X = np.array([(x, y, z) for x in g for y in g for z in g])
    return dict(x=X[:, 0], y=X[:, 1], z=X[:, 2], r=np.full(len(X), radius), cell=np.full(3, m * a), key="lattice", cached=True)


def params(**kw):
    """Params built directly (not P.resolve: a calibration file must not change the material or switch law options on)."""
    base = dict(test="compression", n=200, radius=R, bond_range=1.2, strain_rate=0.5, damping=0.4, plots=False, progress=False, **MAT)
    base.update(kw)
    return P.Params(**base)


@pytest.mark.parametrize("bond_range, per_sphere, cross", [(1.2, 6, 48), (1.5, 18, 216)])
def test_lattice_bonds_through_the_periodic_boundary(bond_range, per_sphere, cross):
    t = periodic.PeriodicTest(params(bond_range=bond_range), pk=lattice())
    assert t.bonds["bonds"] == 64 * per_sphere // 2
    assert t.bonds["bonds_per_sphere"] == per_sphere
    assert t.bonds["cross_boundary"] == cross


def test_lattice_uniaxial_compression_is_young_over_two():
    p = params(sample_every=20)
    t = periodic.PeriodicTest(p, pk=lattice(), strain_limit=2e-4)
    res = periodic.run(t, max_steps=20000)
    assert res["stop_reason"].startswith("strain limit") and not res["failed"]
    s = {k: np.asarray(v) for k, v in t.series.items()}
    ok = s["strain"] > 1e-5
    assert ok.sum() > 20
    np.testing.assert_allclose(s["stress"][ok], 0.5 * p.young * s["strain"][ok], rtol=1e-6)
    assert np.max(np.abs(s["stress_x"])) < 1e-6 * np.max(s["stress"])
    assert np.max(np.abs(s["stress_y"])) < 1e-6 * np.max(s["stress"])
    assert np.max(np.abs(s["strain_x"])) < 1e-9 and np.max(np.abs(s["strain_y"])) < 1e-9
    assert res["E_GPa"] == pytest.approx(0.5 * p.young / 1e9, rel=1e-6)
    assert res["bonds_broken"] == 0


def test_lattice_direct_tension_is_T_over_four():
    p = params(sample_every=5)
    t = periodic.PeriodicTest(p, mode="tension", pk=lattice())
    res = periodic.run(t, max_steps=20000)
    assert res["failed"], res["stop_reason"]
    # the peak is the last sample before the break: at most one sample's strain (0.5 rate x 5 dt) below T/4
    step_strain = p.strain_rate * p.sample_every * res["dt"]
    eps_break = p.tensile_strength / (2 * p.young)
    assert res["ft_direct_MPa"] * 1e6 <= p.tensile_strength / 4 * (1 + 1e-9)
    assert res["ft_direct_MPa"] * 1e6 >= p.tensile_strength / 4 * (1 - 1.5 * step_strain / eps_break)
    assert res["bonds_broken_tension"] == 64  # the z bonds, all of them, and no other
    assert res["E_GPa"] == pytest.approx(0.5 * p.young / 1e9, rel=1e-6)


def test_random_periodic_packing(private_packing_cache):
    n = 200
    pk = periodic.packing(n, R, seed=3)
    assert not pk["cached"]
    X = np.stack([pk["x"], pk["y"], pk["z"]], axis=1)
    L = np.asarray(pk["cell"])
    assert np.all(X >= 0) and np.all(X < L)
    assert np.mean(pk["r"]) == pytest.approx(R, rel=1e-12)
    d = X[:, None, :] - X[None, :, :]
    d -= L * np.round(d / L)  # minimum image
    dist = np.linalg.norm(d, axis=2) + np.eye(n) * 1e9
    assert np.min(dist / (pk["r"][:, None] + pk["r"][None, :])) >= 1 - 1e-9  # no overlap left, also through the faces
    phi = np.sum(4 / 3 * math.pi * pk["r"] ** 3) / np.prod(L)
    assert phi == pytest.approx(pk["solid_fraction"], rel=1e-9)
    assert 0.57 < phi < 0.63
    assert periodic.packing(n, R, seed=3)["cached"]
    # bonds: the same count as the pairs within bond_range x (r1 + r2) by minimum image (an independent count)
    t = periodic.PeriodicTest(params(bond_range=1.5), pk=pk)
    within = np.triu(dist <= 1.5 * (pk["r"][:, None] + pk["r"][None, :]), 1)
    assert t.bonds["bonds"] == int(within.sum())
    crosses = np.triu(np.any(np.abs(X[:, None, :] - X[None, :, :]) > L / 2, axis=2), 1) & within
    assert t.bonds["cross_boundary"] == int(crosses.sum())
    assert 10 < t.bonds["bonds_per_sphere"] < 15
