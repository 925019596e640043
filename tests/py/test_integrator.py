"""ConcreteNewtonIntegrator (Params.integrator "concrete", and auto's with the affine damping): against hand-computed leap-frog steps, and against YADE's
NewtonIntegrator to the last bit (the same arithmetic per body, only the collider maxima kept per thread), with the
absolute damping, the affine damping applied in its own pass, clumps, blocked DOFs, and what it hands to YADE's.

By hand, one free sphere of mass m from rest under a constant force F along x, gravity g along z and the absolute
damping alpha: the sign of a (v + a dt / 2) is always that of F (or g), so every step adds (1 - alpha) F / m dt to v,
and the leap-frog x_n = x_0 + sum_k v_k dt = x_0 + (1 - alpha) F / m dt^2 n (n + 1) / 2. dampGravity False leaves
gravity undamped: v_z = g n dt. A torque T about z likewise: w_n = (1 - alpha) T / I n dt, the rotation angle
sum_k w_k dt."""
import math

import pytest
from yade import O, pack, utils
from yade.wrapper import (
    Bo1_Sphere_Aabb,
    ConcreteAffineDamping,
    ConcreteMat,
    ConcreteNewtonIntegrator,
    ForceResetter,
    FrictMat,
    Ig2_Sphere_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_ConcreteMat_ConcreteMat_ConcretePhys,
    Law2_ScGeom_ConcretePhys_Concrete,
    NewtonIntegrator,
)

from yade_concrete import params as P

R, RHO = 0.01, 2340.0
F, G, T, ALPHA, DT, STEPS = 2.0, -9.81, 3e-4, 0.3, 1e-5, 40


def free_sphere(integrator, **kw):
    mat = O.materials.append(FrictMat(density=RHO))
    b = O.bodies.append(utils.sphere((0, 0, 0), R, material=mat))
    O.forces.setPermF(b, (F, 0, 0))
    O.forces.setPermT(b, (0, 0, T))
    O.engines = [ForceResetter(), integrator(gravity=(0, 0, G), **kw)]
    O.dt = DT
    return O.bodies[b]


@pytest.mark.parametrize("damp_gravity", [True, False])
def test_free_sphere_by_hand(damp_gravity):
    b = free_sphere(ConcreteNewtonIntegrator, damping=ALPHA, dampGravity=damp_gravity)
    O.run(STEPS, True)
    m = 4 / 3 * math.pi * R**3 * RHO
    inertia = 0.4 * m * R**2
    n = STEPS
    assert b.state.vel[0] == pytest.approx((1 - ALPHA) * F / m * n * DT, rel=1e-12)
    assert b.state.pos[0] == pytest.approx((1 - ALPHA) * F / m * DT**2 * n * (n + 1) / 2, rel=1e-12)
    assert b.state.vel[2] == pytest.approx((1 - ALPHA if damp_gravity else 1) * G * n * DT, rel=1e-12)
    assert b.state.angVel[2] == pytest.approx((1 - ALPHA) * T / inertia * n * DT, rel=1e-12)
    angle = (1 - ALPHA) * T / inertia * DT**2 * n * (n + 1) / 2
    assert b.state.ori.toAngleAxis()[0] == pytest.approx(angle, rel=1e-9)
    assert O.engines[-1].ownSteps == STEPS and O.engines[-1].yadeSteps == 0


def test_blocked_dofs_by_hand():
    """blockedDOFs 'xZ': no motion along x, no spin about z; y free (no force), gravity along z still acts."""
    b = free_sphere(ConcreteNewtonIntegrator, damping=ALPHA)
    b.state.blockedDOFs = "xZ"
    O.run(STEPS, True)
    assert b.state.vel[0] == 0 and b.state.pos[0] == 0 and b.state.angVel[2] == 0
    assert b.state.vel[2] == pytest.approx((1 - ALPHA) * G * STEPS * DT, rel=1e-12)


def test_free_sphere_same_as_newton_to_the_last_bit():
    runs = []
    for integrator in (NewtonIntegrator, ConcreteNewtonIntegrator):
        O.reset()
        b = free_sphere(integrator, damping=ALPHA)
        O.run(STEPS, True)
        runs.append((tuple(b.state.pos), tuple(b.state.vel), tuple(b.state.angVel), tuple(b.state.ori), O.engines[-1].maxVelocitySq))
    assert runs[1] == runs[0]


def block(integrator, affine=False, damping=0.0):
    """test_law_packing's breaking block (one thread in the collider and the loop: the same contact forces, in the same
    order, whatever the integrator's threads), with gravity; affine: ConcreteAffineDamping before the integrator, which
    ConcreteNewtonIntegrator then applies in its own pass."""
    mm = 1e-3
    m = O.materials.append(ConcreteMat(young=30e9, poisson=0.2, frictionAngle=math.radians(30), density=2340, tensileStrength=2e6, cohesion=4e6))
    O.bodies.append(pack.regularHexa(pack.inAlignedBox((0, 0, 0), (12 * mm, 12 * mm, 12 * mm)), radius=mm, gap=0, material=m))
    d = ConcreteAffineDamping(damping=0.4) if affine else None
    kw = dict(damping=damping, gravity=(0, 0, -9.81e3))
    if d is not None and integrator is ConcreteNewtonIntegrator:
        kw["affineDamping"] = d
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=1.2)], ompThreads=1),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=1.2)], [Ip2_ConcreteMat_ConcreteMat_ConcretePhys()],
                        [Law2_ScGeom_ConcretePhys_Concrete()], ompThreads=1),
    ] + ([d] if d is not None else []) + [integrator(**kw)]
    for b in O.bodies:
        b.state.vel = (0.0, 0.0, 50.0 * (b.state.pos[2] - 6 * mm))
    O.dt = 0.5 * math.sqrt(4 / 3 * math.pi * mm**3 * 2340 / (30e9 * mm))
    O.step()
    O.engines[1].boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
    O.engines[2].geomDispatcher.functors[0].interactionDetectionFactor = 1.0
    return O.engines[2].lawDispatcher.functors[0]


def run_block(integrator, steps=1200, **kw):
    O.reset()
    law = block(integrator, **kw)
    O.run(steps, True)
    return ([tuple(b.state.pos) + tuple(b.state.vel) + tuple(b.state.angVel) + tuple(b.state.ori) for b in O.bodies],
            law.bondsBrokenTension + law.bondsBrokenShear, O.engines[1].numAction, O.engines[-1].maxVelocitySq)


@pytest.mark.parametrize("kw", [dict(damping=0.0), dict(damping=0.4), dict(affine=True)], ids=["undamped", "absolute", "affine"])
def test_breaking_block_same_as_newton_to_the_last_bit(kw):
    """Bonds break (not under the absolute damping), the collider runs on the integrator's maxima: every position, velocity, spin and orientation, the
    broken bonds and the collider's runs the same to the last bit; with affine, the damping applied in the integrator's
    pass instead of the damping engine's."""
    ref = run_block(NewtonIntegrator, **kw)
    got = run_block(ConcreteNewtonIntegrator, **kw)
    # bonds broke and the collider ran again (the absolute damping holds the block back: neither)
    assert (ref[1] > 0 and ref[2] > 1) or kw.get("damping")
    assert got == ref
    if kw.get("affine"):
        assert O.engines[3].handedOver == O.iter - 1  # the last step's damping was the integrator's


def test_affine_damping_applied_by_the_engine_when_the_integrator_comes_first():
    """An integrator before the damping engine would integrate before the fit: the engine applies the damping itself
    then (into O.forces, for the next step's integration), as with YADE's NewtonIntegrator in that place."""
    runs = []
    for integrator in (NewtonIntegrator, ConcreteNewtonIntegrator):
        O.reset()
        block(integrator, affine=True)
        e = O.engines
        d = e[3]
        newton = integrator(damping=0.0, gravity=(0, 0, -9.81e3), **({"affineDamping": d} if integrator is ConcreteNewtonIntegrator else {}))
        O.engines = e[:3] + [newton, d]
        O.run(50, True)
        assert d.handedOver == -1
        runs.append([tuple(b.state.pos) + tuple(b.state.vel) for b in O.bodies])
    assert runs[1] == runs[0]


def clump_scene(integrator):
    mat = O.materials.append(FrictMat(density=RHO))
    cid, ids = O.bodies.appendClumped([utils.sphere((0, 0, 0), R, material=mat), utils.sphere((1.5 * R, 0, 0), R, material=mat),
                                       utils.sphere((0, 1.2 * R, 0.4 * R), 0.8 * R, material=mat)])
    O.forces.setPermF(ids[1], (0, F, 0))
    O.forces.setPermT(ids[2], (T, 0, T))
    O.bodies[cid].state.angVel = (3.0, -2.0, 1.0)
    O.engines = [ForceResetter(), integrator(damping=ALPHA, gravity=(0, 0, G))]
    O.dt = DT
    return cid, ids


def test_clump_same_as_newton_to_the_last_bit():
    """A clump (aspherical: Allen's rotation integrator) moved and its members placed, as NewtonIntegrator does."""
    runs = []
    for integrator in (NewtonIntegrator, ConcreteNewtonIntegrator):
        O.reset()
        cid, ids = clump_scene(integrator)
        O.run(STEPS, True)
        runs.append([tuple(O.bodies[i].state.pos) + tuple(O.bodies[i].state.vel) + tuple(O.bodies[i].state.ori) for i in [cid] + list(ids)])
    assert runs[0][0][:3] != (0, 0, 0)  # it moved
    assert runs[1] == runs[0]


def test_energy_tracking_goes_through_newton():
    """O.trackEnergy: YADE's own step, which counts the kinetic energy and the damping's dissipation."""
    b = free_sphere(ConcreteNewtonIntegrator, damping=ALPHA)
    O.trackEnergy = True
    O.run(5, True)
    assert O.engines[-1].yadeSteps == 5 and O.engines[-1].ownSteps == 0
    # NewtonIntegrator counts the kinetic energy of the velocities the step starts from: those after 4 steps
    m = 4 / 3 * math.pi * R**3 * RHO
    inertia = 0.4 * m * R**2
    v2 = ((1 - ALPHA) * 4 * DT) ** 2 * ((F / m) ** 2 + G**2)
    w2 = ((1 - ALPHA) * T / inertia * 4 * DT) ** 2
    assert O.energy["kinetic"] == pytest.approx(0.5 * m * v2 + 0.5 * inertia * w2, rel=1e-9)


def test_the_scenes_use_it_and_a_bad_name_is_refused():
    from yade_concrete import scene

    scene.build(test="compression", n=300, seed=1, calibration=P.PROVISIONAL_NAME, damping_frame="affine", verbose=False)
    names = [type(e).__name__ for e in O.engines]
    k = names.index("ConcreteNewtonIntegrator")
    assert names[k - 1] == "ConcreteAffineDamping"
    O.engines[k - 1].damping = 0.3  # the integrator's affineDamping is that engine itself
    assert O.engines[k].affineDamping.damping == 0.3
    for kw, name in ((dict(damping_frame="affine", integrator="yade"), "NewtonIntegrator"), (dict(), "NewtonIntegrator"),
                     (dict(integrator="concrete"), "ConcreteNewtonIntegrator")):  # auto: ours only with the affine damping
        O.reset()
        scene.build(test="compression", n=300, seed=1, calibration=P.PROVISIONAL_NAME, verbose=False, **kw)
        assert name in [type(e).__name__ for e in O.engines]
    with pytest.raises(P.ParamError, match=r"integrator \(--integrator\) must be one of auto, concrete, yade, got 'verlet'"):
        P.resolve(test="compression", integrator="verlet")
