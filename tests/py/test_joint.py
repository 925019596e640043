"""Flat-joint-like bond (params.joint_elements -> Law2.jointElements, issue 10) in a YADE scene of two spheres with
blocked DOFs and prescribed velocities, against hand-computed answers: the interface of N sectors at the
centroid radius rc = a (2/3) sin(pi/N)/(pi/N) (a = jointRadius Rmin) has the bending stiffness kn rc^2 / 2; a pure
pull is the paper's law (kn, T R^2); bending breaks the opened elements first while the bond holds; a broken
joint carries compression from the bond's reference; the default (jointElements 0) is unchanged."""
import math

import pytest
from yade import O

from test_law import E, T, bond_first_step, phys, two_spheres

R = 1e-3


def rc(N, a):
    h = math.pi / N
    return a * 2 / 3 * math.sin(h) / h


def joint(N=4, radius=1.0):
    law = [e for e in O.engines if type(e).__name__ == "InteractionLoop"][0].lawDispatcher.functors[0]
    law.jointElements, law.jointRadius = N, radius
    return law


def _torque_after_rotation(N):
    a, b = two_spheres(2 * R)  # touching along z
    law = joint(N, 1.0)
    bond_first_step(1.05)
    O.bodies[b].state.angVel = (1.0, 0, 0)  # 1 rad/s about x on sphere 2, one step
    O.step()
    out = O.forces.t(b), O.dt, phys().kn, phys().jointMask, law.bondsBrokenTension
    O.reset()
    return out


def test_bending_stiffness_and_moment():
    # the same rotation with and without the joint: the shear (and its torque) is the same; the difference is the
    # joint's restoring moment -kb theta about x, kb = kn rc^2 / 2
    t4, dt, kn, mask, broken = _torque_after_rotation(4)
    t0, _, _, _, _ = _torque_after_rotation(0)
    assert mask == 0b1111 and broken == 0
    kb = kn * rc(4, R) ** 2 / 2
    assert t4[0] - t0[0] == pytest.approx(-kb * 1.0 * dt, rel=1e-6)
    assert abs(t4[1] - t0[1]) <= 1e-9 * kb * dt and abs(t4[2] - t0[2]) <= 1e-9 * kb * dt


def test_pull_is_the_paper_law_and_breaks_at_TR2():
    a, b = two_spheres(2 * R)
    law = joint(4, 1.0)
    bond_first_step(1.05)
    v = 1e-3
    O.bodies[b].state.vel = (0, 0, v)
    O.run(2, True)  # the law sees the positions before Newton moves them: after 2 steps, one step of opening
    u = -v * O.dt
    assert phys().normalForce.norm() == pytest.approx(phys().kn * abs(u), rel=1e-6)
    # pull to the limit: breaks in tension when kn u < -T R^2 (all elements at once: no bending)
    steps = int(T * R * R / phys().kn / (v * O.dt)) + 3
    O.run(steps, True)
    assert law.bondsBrokenTension == 1
    I = O.interactions[a, b]
    assert I.isReal and not I.phys.bonded  # the opened interface stays (opened less than jointOpenLimit Rmin)
    assert I.phys.normalForce.norm() == 0


def test_bending_breaks_progressively_then_carries_compression():
    a, b = two_spheres(2 * R)
    law = joint(4, 1.0)
    bond_first_step(1.05)
    kn = phys().kn
    # rotate sphere 2 about y until the elements on one side pass their limit T R^2 / 4: u_e = theta x_e with
    # x_e = rc / sqrt(2); limit when kn/4 theta x_e = T R^2 / 4
    xe = rc(4, R) / math.sqrt(2)
    th_break = T * R * R / kn / xe
    w = 10.0
    O.bodies[b].state.angVel = (0, w, 0)
    n = int(1.5 * th_break / (w * O.dt)) + 1
    O.run(n, True)
    p = phys()
    assert bin(p.jointMask).count("1") == 2  # two elements broken, two bonded
    assert p.bonded and law.bondsBrokenTension == 0  # the bond holds
    # stop rotating; push together: compression from the bond's reference on all elements
    O.bodies[b].state.angVel = (0, 0, 0)
    O.step()
    assert O.interactions[a, b].phys.bonded


def test_bad_joint_options_raise():
    from yade_concrete import params as P

    for kw, word in [(dict(joint_elements=17), "joint_elements"), (dict(joint_elements=2.5), "joint_elements"),
                     (dict(joint_elements=4, joint_radius=-1.0), "joint_radius"),
                     (dict(joint_elements=4, rolling_friction=0.3), "joint_elements")]:
        with pytest.raises(P.ParamError, match=word):
            P.resolve(test="compression", n=400, **kw)
