"""The contact law in YADE scenes of one to three spheres, against hand-computed answers of the paper's equations.

Two spheres with all DOFs blocked move at prescribed velocities, so every displacement is known exactly:
Fn = Kn (u - u0), Fs = Ks * (tangential displacement), the Mohr-Coulomb limits C R^2 + Fn tan(mu) and
Fn tan(mu), the tensile limit T R^2.
"""
import math

import pytest
from yade import O, utils
from yade.wrapper import (
    Bo1_Sphere_Aabb,
    ConcreteMat,
    ForceResetter,
    FrictMat,
    Ig2_Sphere_Sphere_ScGeom,
    Ig2_Wall_Sphere_ScGeom,
    Bo1_Wall_Aabb,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_ConcreteMat_ConcreteMat_ConcretePhys,
    Ip2_FrictMat_FrictMat_FrictPhys,
    Law2_ScGeom_ConcretePhys_Concrete,
    Law2_ScGeom_FrictPhys_CundallStrack,
    NewtonIntegrator,
)

E, NU, MU, T, C = 30e9, 0.2, math.radians(30), 2e6, 4e6


def material(**kw):
    p = dict(young=E, poisson=NU, frictionAngle=MU, density=2340, tensileStrength=T, cohesion=C)
    p.update(kw)
    return O.materials.append(ConcreteMat(**p))


def engines(bond_range=1.0, threshold=10):
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=bond_range, label="bo1"), Bo1_Wall_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=bond_range, label="ig2"), Ig2_Wall_Sphere_ScGeom()],
            [Ip2_ConcreteMat_ConcreteMat_ConcretePhys(cohesiveThresholdIter=threshold, label="ip2"), Ip2_FrictMat_FrictMat_FrictPhys()],
            [Law2_ScGeom_ConcretePhys_Concrete(label="law"), Law2_ScGeom_FrictPhys_CundallStrack()],
            label="iloop",
        ),
        NewtonIntegrator(damping=0, label="newton"),
    ]


def bond_first_step(bond_range):
    """Bond within `bond_range` at the first step, then back to contact detection at touching (as YADE's concrete examples)."""
    O.step()
    for e in O.engines:
        if isinstance(e, InsertionSortCollider):
            e.boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
        if isinstance(e, InteractionLoop):
            e.geomDispatcher.functors[0].interactionDetectionFactor = 1.0


def two_spheres(dist, R1=1e-3, R2=1e-3, mat=None, bond_range=1.05, threshold=10):
    mat = material() if mat is None else mat
    a = O.bodies.append(utils.sphere((0, 0, 0), R1, material=mat, fixed=True))
    b = O.bodies.append(utils.sphere((0, 0, dist), R2, material=mat, fixed=True))
    engines(bond_range, threshold)
    O.dt = 1e-7
    return a, b


def phys():
    return O.interactions[0, 1].phys


def test_stiffness_equal_radii():
    two_spheres(2e-3 - 1e-9)
    bond_first_step(1.05)
    p = phys()
    assert p.kn == pytest.approx(E * 1e-3, rel=1e-12)  # Kn = Ec R
    assert p.ks == pytest.approx(NU * E * 1e-3, rel=1e-12)  # Ks = nu_c Ec R
    assert p.tensileLimit == pytest.approx(T * 1e-6, rel=1e-12)  # T R^2
    assert p.cohesionLimit == pytest.approx(C * 1e-6, rel=1e-12)  # C R^2
    assert p.tangensOfFrictionAngle == pytest.approx(math.tan(MU), rel=1e-12)
    assert p.bonded


def test_stiffness_unequal_radii_and_materials():
    m1 = material(young=20e9, tensileStrength=3e6, cohesion=5e6, frictionAngle=math.radians(35))
    m2 = material(young=40e9, tensileStrength=1e6, cohesion=6e6, frictionAngle=math.radians(25))
    O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=m1, fixed=True))
    O.bodies.append(utils.sphere((0, 0, 3e-3 - 1e-9), 2e-3, material=m2, fixed=True))
    engines(1.05)
    bond_first_step(1.05)
    p = phys()
    k1, k2 = 2 * 20e9 * 1e-3, 2 * 40e9 * 2e-3  # springs 2 E_i R_i in series
    assert p.kn == pytest.approx(k1 * k2 / (k1 + k2), rel=1e-12)
    assert p.ks == pytest.approx(NU * k1 * k2 / (k1 + k2), rel=1e-12)
    assert p.tensileLimit == pytest.approx(1e6 * 1e-6, rel=1e-12)  # smaller T, smaller R
    assert p.cohesionLimit == pytest.approx(5e6 * 1e-6, rel=1e-12)  # smaller C, smaller R
    assert p.tangensOfFrictionAngle == pytest.approx(math.tan(math.radians(25)), rel=1e-12)


def test_equal_moduli_unequal_radii_is_paper_formula():
    m = material()
    O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=m, fixed=True))
    O.bodies.append(utils.sphere((0, 0, 4e-3 - 1e-9), 3e-3, material=m, fixed=True))
    engines(1.05)
    bond_first_step(1.05)
    assert phys().kn == pytest.approx(E * 2 * 1e-3 * 3e-3 / 4e-3, rel=1e-12)


def test_bond_at_gap_starts_stress_free():
    gap = 1e-4  # 5% of 2R: inside a bonding range of 1.1
    two_spheres(2e-3 + gap, bond_range=1.1)
    bond_first_step(1.1)
    p = phys()
    assert p.bonded
    assert p.refPenetration == pytest.approx(-gap, rel=1e-9)
    assert p.normalForce.norm() == 0.0
    O.run(5, True)  # the interaction survives the reset of the range
    assert O.interactions[0, 1].isReal and phys().normalForce.norm() == 0.0


def test_tension_kn_u_then_breaks_at_tensile_limit():
    a, b = two_spheres(2e-3 - 1e-9)
    v = 1e-3
    O.bodies[b].state.vel = (0, 0, v)
    bond_first_step(1.05)
    kn, limit, u0 = phys().kn, phys().tensileLimit, phys().refPenetration
    peak = 0.0
    for _ in range(2000):
        O.step()
        i = O.interactions[0, 1] if O.interactions.has(0, 1) else None
        if i is None or not i.isReal:
            break
        fn = i.phys.normalForce.dot(i.geom.normal)
        u = i.geom.penetrationDepth - u0
        assert fn == pytest.approx(kn * u, rel=1e-9, abs=1e-12)  # Fn = Kn U
        peak = max(peak, -fn)
    else:
        pytest.fail("the bond never broke")
    assert limit - kn * v * O.dt <= peak <= limit  # within one step's increment
    assert O.engines[2].lawDispatcher.functors[0].bondsBrokenTension == 1
    assert not O.interactions.has(0, 1) or not O.interactions[0, 1].isReal


def shear_run(fn_target, v=2e-3, steps=6000):
    """Compress to fn_target, then slide sphere 2 sideways at v; returns the |Fs| history and the phys."""
    kn = E * 1e-3
    overlap = fn_target / kn
    two_spheres(2e-3 - overlap, bond_range=1.0)  # bonded at its overlap: zero force reference...
    O.engines[2].physDispatcher.functors[0].cohesiveThresholdIter = 10
    O.bodies[1].state.vel = (0, 0, 0)
    O.step()
    # ...so load it: push by the same overlap again, at a known rate
    p = phys()
    steps_push = 200
    O.bodies[1].state.vel = (0, 0, -overlap / (steps_push * O.dt))
    O.run(steps_push, True)
    O.bodies[1].state.vel = (v, 0, 0)
    hist = []
    for _ in range(steps):
        O.step()
        i = O.interactions[0, 1]
        hist.append((i.phys.shearForce.norm(), i.phys.normalForce.dot(i.geom.normal), i.phys.bonded))
    return hist, p


def test_shear_breaks_at_cohesion_plus_friction_then_slides_at_friction():
    fn0 = 2.0  # N, compressive
    hist, p = shear_run(fn0)
    first_broken = next(k for k, h in enumerate(hist) if not h[2])
    fs_peak = max(h[0] for h in hist[: first_broken + 1])
    fn_at_break = hist[first_broken][1]
    limit = p.cohesionLimit + fn_at_break * math.tan(MU)
    dfs = p.ks * 2e-3 * O.dt  # one step's shear increment
    assert limit - 2 * dfs <= fs_peak <= limit + 2 * dfs
    assert p.failureMode == 2
    # after the break: sliding at Fn tan(mu), Fn changes only by the second-order geometric change of overlap
    for fs, fn, bonded in hist[first_broken + 5 :]:
        assert not bonded
        assert fs == pytest.approx(fn * math.tan(MU), rel=1e-9)
    assert O.engines[2].lawDispatcher.functors[0].bondsBrokenShear == 1


def test_no_rebond_after_tension_break():
    a, b = two_spheres(2e-3 - 1e-9)
    O.bodies[b].state.vel = (0, 0, 1e-2)
    bond_first_step(1.05)
    O.run(200, True)
    assert not O.interactions.has(0, 1) or not O.interactions[0, 1].isReal
    O.bodies[b].state.vel = (0, 0, -1e-2)
    O.run(400, True)  # back into contact, deeper than before
    p = phys()
    assert not p.bonded and p.tensileLimit > 0  # strengths known, but no bond
    assert p.refPenetration == 0.0
    fn = p.normalForce.dot(O.interactions[0, 1].geom.normal)
    assert fn == pytest.approx(p.kn * O.interactions[0, 1].geom.penetrationDepth, rel=1e-9)


def test_contact_after_threshold_never_bonds():
    two_spheres(2.2e-3, bond_range=1.0, threshold=10)
    O.bodies[1].state.vel = (0, 0, -1.0)
    O.dt = 1e-6  # 1e-6 m per step: the 2e-4 gap closes at iteration 200
    O.run(100, True)  # still apart, long after iteration 10
    assert not O.interactions.has(0, 1) or not O.interactions[0, 1].isReal
    O.run(150, True)
    assert O.interactions[0, 1].isReal
    assert not phys().bonded
    assert O.engines[2].physDispatcher.functors[0].bondsMade == 0


def test_break_events_recorded_when_asked():
    a, b = two_spheres(2e-3 - 1e-9)
    O.bodies[b].state.vel = (0, 0, 1e-3)
    law = O.engines[2].lawDispatcher.functors[0]
    law.recordEvents = True
    bond_first_step(1.05)
    limit = phys().tensileLimit
    O.run(1000, True)  # breaks near step 667 (2 N / 3e7 N/m at 1e-10 m per step)
    ev = law.breakEvents()
    assert ev["mode"] == [1] and ev["id1"] == [0] and ev["id2"] == [1]
    assert -ev["fn"][0] == pytest.approx(limit, rel=1e-2)
    assert ev["z"][0] == pytest.approx(1e-3, rel=1e-3)  # contact point midway


def test_energy_traced():
    O.trackEnergy = True
    two_spheres(2e-3 - 1e-9)
    bond_first_step(1.05)
    O.bodies[1].state.vel = (0, 0, -1e-3)
    O.run(100, True)
    i = O.interactions[0, 1]
    fn = i.phys.normalForce.norm()
    assert O.energy["elastPotential"] == pytest.approx(fn**2 / (2 * i.phys.kn), rel=1e-9)
    assert O.engines[2].lawDispatcher.functors[0].elasticEnergy() == pytest.approx(fn**2 / (2 * i.phys.kn), rel=1e-9)


def test_sphere_against_frictmat_wall_uses_stock_functors():
    m = material()
    w = O.materials.append(FrictMat(young=E, poisson=NU, frictionAngle=MU, density=1000))
    O.bodies.append(utils.wall((0, 0, 0), axis=2, material=w))
    O.bodies.append(utils.sphere((0, 0, 1e-3 - 1e-6), 1e-3, material=m, fixed=True))
    engines(1.0)
    O.dt = 1e-7
    O.step()
    i = O.interactions[0, 1]
    assert type(i.phys).__name__ == "FrictPhys"
    assert i.phys.normalForce.norm() == pytest.approx(i.phys.kn * 1e-6, rel=1e-6)


@pytest.mark.parametrize(
    "attr,value",
    [("young", -1.0), ("young", float("nan")), ("poisson", -0.1), ("frictionAngle", 2.0), ("frictionAngle", -0.1),
     ("density", 0.0), ("cohesion", -1.0), ("cohesion", float("nan")), ("tensileStrength", -5.0)],
)
def test_bad_material_raises_naming_attribute(attr, value):
    with pytest.raises(ValueError, match=f"ConcreteMat.{attr}"):
        ConcreteMat(**{attr: value})


def test_bad_strength_set_later_raises():
    m = ConcreteMat(young=E)
    with pytest.raises(ValueError, match="ConcreteMat.tensileStrength"):
        m.tensileStrength = float("nan")


def test_bad_modulus_set_after_construction_stops_at_ip2_without_nan():
    mid = material()
    O.materials[mid].young = float("nan")  # base-class attribute: not checked on set
    two_spheres(2e-3 - 1e-9, mat=mid)
    O.run(20, True)
    ip2 = O.engines[2].physDispatcher.functors[0]
    assert "ConcreteMat.young" in ip2.materialError
    assert O.iter <= 2  # stopped at once
    for b in O.bodies:
        f = O.forces.f(b.id)
        assert all(math.isfinite(x) for x in f)


def test_confinement_raises_tensile_limit_by_beta_R2_sigma():
    """A-D bonded along x, each squeezed along z by B (on A) and E (on D); D and E then pulled along x.
    A and D each carry one compressive contact, Fn = kn delta at branch l = R - u/2 (u its overlap): their mean
    stress is Fn l / (3 * 4/3 pi R^3), and the A-D bond must break at T R^2 + beta R^2 sigma."""
    from yade.wrapper import ConcreteConfinement

    R, beta, delta = 1e-3, 0.8, 2e-6
    m = material()
    ids = [O.bodies.append(utils.sphere(p, R, material=m, fixed=True)) for p in
           [(0, 0, 0), (2 * R - 1e-9, 0, 0), (0, 0, 2 * R - 1e-9), (2 * R - 1e-9, 0, 2 * R - 1e-9)]]
    A, D, B, Ebody = ids
    engines(1.05)
    conf = ConcreteConfinement()
    O.engines = O.engines[:2] + [conf] + O.engines[2:]
    law = O.engines[3].lawDispatcher.functors[0]
    law.confinement, law.confinementFactor = conf, beta
    O.dt = 1e-7
    bond_first_step(1.05)
    for b in (B, Ebody):  # squeeze: delta in 100 steps
        O.bodies[b].state.vel = (0, 0, -delta / (100 * O.dt))
    O.run(100, True)
    for b in (B, Ebody):
        O.bodies[b].state.vel = (0, 0, 0)
    O.run(2, True)
    iz = O.interactions[A, B]
    fz = iz.phys.normalForce.dot(iz.geom.normal)
    assert fz == pytest.approx(iz.phys.kn * delta, rel=1e-6)
    sigma = fz * (R - iz.geom.penetrationDepth / 2) / (4 * math.pi * R**3)
    assert conf.meanStress[A] == pytest.approx(sigma, rel=1e-9)
    limit = iz.phys.tensileLimit + beta * R**2 * sigma
    peak, step_increment = pull_until_break(A, D, (D, Ebody))
    assert limit - 2 * step_increment <= peak <= limit
    assert peak > 1.5 * iz.phys.tensileLimit  # the option did something


def pull_until_break(a, d, movers, v=1e-3, steps=5000):
    """Move `movers` along +x at v until the a-d bond breaks; returns the peak tension on it and one step's
    force increment kn v dt."""
    kn = O.interactions[a, d].phys.kn
    for b in movers:
        O.bodies[b].state.vel = (v, 0, 0)
    peak = 0.0
    for _ in range(steps):
        O.step()
        if not (O.interactions.has(a, d) and O.interactions[a, d].isReal):
            return peak, kn * v * O.dt
        i = O.interactions[a, d]
        peak = max(peak, -i.phys.normalForce.dot(i.geom.normal))
    pytest.fail("the bond never broke")


def _splitmix64(x):
    M = (1 << 64) - 1
    x = (x + 0x9E3779B97F4A7C15) & M
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M
    return x ^ (x >> 31)


def test_weibull_scatter_of_bond_strength():
    m_w, seed = 4.0, 7
    two_spheres(2e-3 - 1e-9)
    ip2 = O.engines[2].physDispatcher.functors[0]
    ip2.weibullModulus, ip2.weibullSeed = m_w, seed
    bond_first_step(1.05)
    h = _splitmix64(_splitmix64(_splitmix64(seed) ^ 0) ^ 1)
    u = ((h >> 11) + 0.5) / 2.0**53
    f = (-math.log1p(-u)) ** (1 / m_w) / math.gamma(1 + 1 / m_w)
    assert phys().tensileLimit == pytest.approx(T * 1e-6 * f, rel=1e-12)
    assert phys().cohesionLimit == pytest.approx(C * 1e-6 * f, rel=1e-12)
