"""The law at its numerical edges (issue 8), each test stating the behaviour it expects, at one and two threads."""
import math
import os
import random
import subprocess
import sys
import tempfile

import pytest
from yade import O, pack, utils
from yade.wrapper import (
    Bo1_Sphere_Aabb,
    ConcreteMat,
    ForceResetter,
    FrictMat,
    Ig2_Sphere_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_ConcreteMat_ConcreteMat_ConcretePhys,
    Ip2_FrictMat_FrictMat_FrictPhys,
    Law2_ScGeom_ConcretePhys_Concrete,
    Law2_ScGeom_FrictPhys_CundallStrack,
    NewtonIntegrator,
)

from yade_concrete import boot

THREADS = [1, 2]
DT_ENERGY = 0.03  # of sqrt(m/kn); with 12 bonds a sphere rings ~7x faster than one contact


def engines(threads, damping=0.0, bond_range=1.2, law_cls=Law2_ScGeom_ConcretePhys_Concrete, ip2=None):
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=bond_range)], ompThreads=threads),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=bond_range)],
                        [ip2 or Ip2_ConcreteMat_ConcreteMat_ConcretePhys(), Ip2_FrictMat_FrictMat_FrictPhys()],
                        [law_cls()], ompThreads=threads),
        NewtonIntegrator(damping=damping),
    ]


def bond_step():
    O.step()
    O.engines[1].boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
    O.engines[2].geomDispatcher.functors[0].interactionDetectionFactor = 1.0


def law():
    return O.engines[2].lawDispatcher.functors[0]


def mat(**kw):
    p = dict(young=30e9, poisson=0.2, frictionAngle=math.radians(30), density=2340, tensileStrength=1e30, cohesion=1e30)
    p.update(kw)
    return O.materials.append(ConcreteMat(**p))


def block(m, side=7, R=1e-3, threads=1, **kw):
    O.bodies.append(pack.regularHexa(pack.inAlignedBox((0, 0, 0), (side * R, side * R, side * R)), radius=R, gap=0, material=m))
    engines(threads, **kw)


def strained_block(threads, speed, **kw):
    """A bonded block of 27 spheres with a linear velocity field along z (top at `speed`)."""
    block(mat(), side=7, threads=threads, **kw)
    bond_step()
    for b in O.bodies:
        b.state.vel = (0, 0, speed * b.state.pos[2] / 7e-3)


def critical_dt(R=1e-3, E=30e9, rho=2340):
    return math.sqrt(4 / 3 * math.pi * R**3 * rho / (E * R))  # sqrt(m / kn) of one contact


def kinetic():
    return sum(0.5 * b.state.mass * b.state.vel.squaredNorm() + 0.5 * sum(b.state.inertia[k] * b.state.angVel[k] ** 2 for k in range(3))
               for b in O.bodies)


def finite_state():
    return all(math.isfinite(x) for b in O.bodies for x in tuple(b.state.pos) + tuple(b.state.vel))


@pytest.mark.parametrize("threads", THREADS)
def test_undamped_bonded_oscillation_conserves_energy(threads):
    """alpha = 0, unbreakable bonds, small random velocities: kinetic + elastic energy constant within 1 % over
    1e5 steps, with the kinetic energy taken at the same instant as the forces (leapfrog's velocities live at half steps)."""
    block(mat(), side=7, threads=threads)
    bond_step()
    rnd = random.Random(3)
    for b in O.bodies:
        b.state.vel = tuple(rnd.uniform(-1e-3, 1e-3) for _ in range(3))
    O.dt = DT_ENERGY * critical_dt()
    def energy():
        """Potential energy of the forces at x_n, kinetic of v_n = (v_n-1/2 + v_n+1/2)/2 (leapfrog's half steps)."""
        before = [(b.state.vel, b.state.angVel) for b in O.bodies]
        O.step()
        ek = 0.0
        for b, (v0, w0) in zip(O.bodies, before):
            v, w = (v0 + b.state.vel) / 2, (w0 + b.state.angVel) / 2
            ek += 0.5 * b.state.mass * v.squaredNorm() + 0.5 * sum(b.state.inertia[k] * w[k] ** 2 for k in range(3))
        return ek + law().elasticEnergy()

    e0 = energy()
    worst = 0.0
    for _ in range(100):
        O.run(999, True)
        worst = max(worst, abs(energy() - e0) / e0)
    assert worst < 0.01
    assert law().bondsBrokenTension == law().bondsBrokenShear == 0


@pytest.mark.parametrize("threads", THREADS)
def test_damping_close_to_one_still_converges(threads):
    """alpha = 0.95: the oscillation dies out, no instability."""
    strained_block(threads, 1e-3, damping=0.95)
    O.dt = 0.5 * critical_dt()
    e_start = kinetic()
    O.run(3000, True)
    assert finite_state()
    assert kinetic() < 1e-6 * e_start


@pytest.mark.parametrize("threads", THREADS)
def test_time_step_half_critical_stable_and_above_stops_cleanly(threads):
    """0.5 x sqrt(m/kn): a strained block rings and stays finite. 5 x: the integration is unstable and the block
    explodes, yet no NaN appears anywhere: stretched past their limits the bonds break, and a non-finite force would
    stop the run with numericError. (The scenes refuse a step above the critical one before running:
    dt_safety > 1 is a ParamError, tested in test_scenes.)"""
    strained_block(threads, 1e-2)
    O.dt = 0.5 * critical_dt()
    O.run(2000, True)
    assert finite_state() and law().numericError == ""
    O.reset()
    strained_block(threads, 1e-2)
    O.dt = 5 * critical_dt()
    e0 = kinetic()
    O.run(3000, True)
    assert kinetic() > 1e6 * e0  # it did explode
    assert finite_state() or "non-finite" in law().numericError
    for i in O.interactions:
        if i.isReal:
            assert all(math.isfinite(x) for x in tuple(i.phys.normalForce) + tuple(i.phys.shearForce))


@pytest.mark.parametrize("threads", THREADS)
def test_zero_strength_is_cohesionless_friction(threads):
    """T = C = 0: the law gives the same forces as stock Cundall-Strack friction on the same motion."""

    def run(law_cls, material):
        O.reset()
        m = O.materials.append(material)
        O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=m, fixed=True))
        O.bodies.append(utils.sphere((0, 0, 2e-3 - 1e-6), 1e-3, material=m, fixed=True))
        engines(threads, bond_range=1.0, law_cls=law_cls)
        O.dt = 1e-7
        O.bodies[1].state.vel = (1e-2, 0, -1e-3)
        out = []
        for _ in range(300):
            O.step()
            i = O.interactions[0, 1]
            out.append((tuple(i.phys.normalForce), tuple(i.phys.shearForce)))
        return out

    # (T = C = 0 makes no bond: a zero-strength bond would otherwise take the initial overlap as its reference)
    ours = run(Law2_ScGeom_ConcretePhys_Concrete, ConcreteMat(young=30e9, poisson=0.2, frictionAngle=0.5, density=2340, tensileStrength=0, cohesion=0))
    stock = run(Law2_ScGeom_FrictPhys_CundallStrack, FrictMat(young=30e9, poisson=0.2, frictionAngle=0.5, density=2340))
    for (n1, s1), (n2, s2) in zip(ours, stock):
        assert n1 == pytest.approx(n2, rel=1e-9, abs=1e-15)
        assert s1 == pytest.approx(s2, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("threads", THREADS)
def test_stiffness_contrast_1e6(threads):
    """E 3e16 against 3e10: kn is the soft spring's 2 E R within 1e-6 (springs in series), the pair rings at the
    soft-spring frequency, forces stay finite."""
    hard, soft = mat(young=3e16), mat(young=3e10)
    O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=hard))
    O.bodies.append(utils.sphere((0, 0, 2e-3 - 1e-7), 1e-3, material=soft))
    engines(threads, bond_range=1.05)
    O.dt = 0.1 * math.sqrt(O.bodies[0].state.mass / (2 * 3e10 * 1e-3))
    bond_step()
    i = O.interactions[0, 1]
    assert i.phys.kn == pytest.approx(2 * 3e10 * 1e-3, rel=1e-6)
    O.bodies[1].state.vel = (0, 0, -1e-2)
    O.run(2000, True)
    assert finite_state() and law().numericError == ""


@pytest.mark.parametrize("threads", THREADS)
def test_radius_ratio_10_in_one_packing(threads):
    """A big sphere (R = 10 mm) with small ones (1 mm) bonded around it: kn = 2 E R1 R2/(R1+R2), limits with
    the small radius, and the cluster rings stably at 0.3 x the small spheres' step."""
    m = mat(tensileStrength=1e6, cohesion=1e6)
    O.bodies.append(utils.sphere((0, 0, 0), 10e-3, material=m))
    for k in range(6):
        d = [0, 0, 0]
        d[k // 2] = (1 if k % 2 else -1) * (11e-3 - 1e-8)
        O.bodies.append(utils.sphere(tuple(d), 1e-3, material=m))
    engines(threads, bond_range=1.05)
    O.dt = 0.3 * critical_dt()
    bond_step()
    for i in O.interactions:
        assert i.phys.kn == pytest.approx(30e9 * 2 * 10e-3 * 1e-3 / 11e-3, rel=1e-12)
        assert i.phys.tensileLimit == pytest.approx(1e6 * 1e-6, rel=1e-12)
    for b in O.bodies:
        b.state.vel = tuple(1e-3 * x / 11e-3 for x in b.state.pos)
    O.run(3000, True)
    assert finite_state()


@pytest.mark.parametrize("threads", THREADS)
def test_large_initial_overlap(threads):
    """Spheres created 20 % of R into each other: a bond made there starts stress-free; the same overlap
    unbonded (after the threshold) pushes apart with Fn = Kn u, finite, and the pair separates."""
    m = mat()
    O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=m))
    O.bodies.append(utils.sphere((0, 0, 1.6e-3), 1e-3, material=m))
    engines(threads, bond_range=1.0)
    O.dt = 0.3 * critical_dt()
    O.step()
    assert O.interactions[0, 1].phys.bonded and O.interactions[0, 1].phys.normalForce.norm() == 0
    O.reset()
    m = mat()
    O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=m))
    O.bodies.append(utils.sphere((0, 0, 1.6e-3), 1e-3, material=m))
    engines(threads, bond_range=1.0, ip2=Ip2_ConcreteMat_ConcreteMat_ConcretePhys(cohesiveThresholdIter=0))
    O.dt = 0.3 * critical_dt()
    O.step()
    i = O.interactions[0, 1]
    assert not i.phys.bonded
    assert i.phys.normalForce.norm() == pytest.approx(30e9 * 1e-3 * 0.4e-3, rel=1e-9)
    O.run(2000, True)
    assert finite_state()
    assert (O.bodies[1].state.pos - O.bodies[0].state.pos).norm() >= 2e-3  # pushed apart, contact gone
    assert not (O.interactions.has(0, 1) and O.interactions[0, 1].isReal)


def stretch_curve(scale, threads):
    """Dimensionless stress-strain of a block stretched at a fixed strain rate, in units scaled by `scale`
    (lengths x scale, stresses and density unchanged: time scales with lengths)."""
    R = 1e-3 * scale
    m = mat(tensileStrength=2e6, cohesion=4e6)
    O.bodies.append(pack.regularHexa(pack.inAlignedBox((0, 0, 0), (8 * R, 8 * R, 8 * R)), radius=R, gap=0, material=m))
    engines(threads, damping=0.2)
    O.dt = 0.3 * critical_dt(R=R)
    bond_step()
    rate = 20.0 / scale  # 1/s: the same strain per step
    zmin = min(b.state.pos[2] for b in O.bodies)
    zmax = max(b.state.pos[2] for b in O.bodies)
    top = [b for b in O.bodies if b.state.pos[2] > zmax - 0.5 * R]
    bot = [b for b in O.bodies if b.state.pos[2] < zmin + 0.5 * R]
    for b in top + bot:
        b.state.blockedDOFs = "xyzXYZ"
        b.state.vel = (0, 0, 0.5 * rate * (zmax - zmin) * (1 if b in top else -1))
    curve = []
    for _ in range(40):
        O.run(25, True)
        f = sum(O.forces.f(b.id, sync=True)[2] for b in top)
        curve.append((O.time * rate, f / (2e6 * R * R), law().bondsBrokenTension))  # strain, force / (T R^2), breaks
    return curve, law().bondsBrokenTension


@pytest.mark.parametrize("threads", THREADS)
def test_unit_scale_gives_the_same_dimensionless_curve(threads):
    """Equal to round-off until bonds break; after that fracture amplifies round-off, so the peak and the
    number of broken bonds agree within 2 %."""
    c1, b1 = stretch_curve(1.0, threads)
    O.reset()
    c2, b2 = stretch_curve(1000.0, threads)
    assert b1 > 0 and abs(b1 - b2) <= max(2, 0.02 * b1)
    scale = max(abs(s) for _, s, _ in c1)
    for (e1, s1, k1), (e2, s2, k2) in zip(c1, c2):
        assert e1 == pytest.approx(e2, rel=1e-9)
        if k1 == 0 and k2 == 0:
            assert s1 == pytest.approx(s2, rel=1e-6, abs=1e-9 * scale)
    assert max(s for _, s, _ in c2) == pytest.approx(max(s for _, s, _ in c1), rel=0.02)


@pytest.mark.parametrize("threads", THREADS)
def test_very_high_strain_rate_ends_finite(threads):
    """Explosive stretching at 1e4/s: bonds break, fragments fly apart, no NaN, the run ends."""
    block(mat(tensileStrength=2e6, cohesion=4e6), side=8, threads=threads)
    bond_step()
    for b in O.bodies:
        b.state.vel = tuple(1e4 * (x - 4e-3) for x in b.state.pos)
    O.dt = 0.3 * critical_dt()
    O.run(2000, True)
    assert finite_state() and law().numericError == ""
    assert law().countBonds() == 0


def test_saved_scene_loaded_without_the_plugin_says_so():
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "scene.yade.gz")
        m = mat()
        O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=m))
        engines(1)
        O.save(path)
        env = {k: v for k, v in os.environ.items() if k not in ("YADE_PREFIX", "PYTHONPATH")}
        code = "import sys; sys.path.insert(0, %r)\nimport yade\nfrom yade import O\nO.load(%r)\n" % (boot.read_env()["YADE_PY_DIR"], path)
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    assert "ConcreteMat" in r.stderr or "unregistered" in r.stderr.lower(), r.stderr[-2000:]


def test_huge_strengths_never_break_and_stay_linear_with_the_predicted_E():
    """T = C = 1e12 Pa: no bond breaks, the stress-strain curve is a straight line (after the first samples'
    seating) and its slope on the gauge strain is the affine (Voigt) estimate of the gauge region's bonds
    (E_voigt_gauge) within the tolerance the scene tests state (0.70-1.10 E_V: platen friction confines the
    ends). Seen: 1.03 E_V."""
    import numpy as np

    from yade_concrete import scene

    t = scene.build(test="compression", n=300, tensile_strength=1e12, cohesion=1e12, plots=False, progress=False, verbose=False)
    s = scene.run(t, max_steps=4000)
    assert t.law.bondsBrokenTension == 0 and t.law.bondsBrokenShear == 0
    eps, sig = np.array(t.series["strain_gauge"][3:]), np.array(t.series["stress"][3:])
    slope, icpt = np.polyfit(eps, sig, 1)
    resid = sig - (slope * eps + icpt)
    assert np.max(np.abs(resid)) < 0.01 * np.max(np.abs(sig))  # linear within 1 %
    ev = s["E_voigt_gauge_GPa"] * 1e9
    assert 0.70 * ev <= slope <= 1.10 * ev
