"""The law's optional sub-models added for the strength-ratio study (issue 10), in scenes of 2-3 spheres with
prescribed motions, against hand-computed answers: the signed mean stress of ConcreteConfinement, the cap of
the confinement gain (Law2.confinementCap), and rolling resistance (Law2.rollingStiffness, rollingFriction)."""
import math

import pytest
from yade import O, utils
from yade.wrapper import ConcreteConfinement

from test_law import E, NU, T, bond_first_step, engines, material, pull_until_break

R = 1e-3


def confined_engines(**attrs):
    """test_law's engines (bonding range 1.05) with a ConcreteConfinement(**attrs) placed before InteractionLoop."""
    engines(1.05)
    conf = ConcreteConfinement(**attrs)
    O.engines = O.engines[:2] + [conf] + O.engines[2:]
    return conf


def law():
    return O.engines[2].lawDispatcher.functors[0] if len(O.engines) == 4 else O.engines[3].lawDispatcher.functors[0]


def squeeze(bodies, vel, steps):
    for b in bodies:
        O.bodies[b].state.vel = vel(b)
    O.run(steps, True)
    for b in bodies:
        O.bodies[b].state.vel = (0, 0, 0)


@pytest.mark.parametrize("signed", [False, True])
def test_signed_mean_stress_counts_tension(signed):
    """A with B on top (pushed down by delta: compression Fc) and D beside it (pulled along x by d: bond tension
    Ft): sigma_A = (Fc l_c - Ft l_t) / (4 pi R^3) signed, Fc l_c / (4 pi R^3) compressive-only."""
    m = material(tensileStrength=1e12, cohesion=1e12)
    A, B, D = (O.bodies.append(utils.sphere(p, R, material=m, fixed=True)) for p in [(0, 0, 0), (0, 0, 2 * R), (2 * R, 0, 0)])
    conf = confined_engines(signedStress=signed)
    O.dt = 1e-7
    bond_first_step(1.05)
    delta, d = 2e-6, 1e-6
    O.bodies[B].state.vel = (0, 0, -delta / (100 * O.dt))
    O.bodies[D].state.vel = (d / (100 * O.dt), 0, 0)
    O.run(100, True)
    O.bodies[B].state.vel = O.bodies[D].state.vel = (0, 0, 0)
    O.run(2, True)
    ic, it = O.interactions[A, B], O.interactions[A, D]
    fc, ft = ic.phys.normalForce.dot(ic.geom.normal), it.phys.normalForce.dot(it.geom.normal)
    assert fc == pytest.approx(E * R * delta, rel=1e-6)  # Kn = Ec R
    assert ft == pytest.approx(-E * R * d, rel=1e-6)
    lc, lt = R - ic.geom.penetrationDepth / 2, R - it.geom.penetrationDepth / 2
    want = (fc * lc + (ft * lt if signed else 0.0)) / (4 * math.pi * R**3)
    assert conf.meanStress[A] == pytest.approx(want, rel=1e-9)


@pytest.mark.parametrize("all_contacts", [False, True])
def test_mean_stress_counts_the_platen_when_asked(all_contacts):
    """Spheres A and B, bonded side by side, pressed by a wall (a FrictMat platen) moved down by delta onto them:
    each platen force Fw = kn delta reaches its sphere's mean stress, Fw (R - delta) / (4 pi R^3), only with
    allContacts (the unloaded A-B bond adds nothing); the wall gets no share."""
    from yade.wrapper import FrictMat

    m = material(tensileStrength=1e12, cohesion=1e12)
    pm = O.materials.append(FrictMat(young=2 * E, poisson=0.3, frictionAngle=0, density=7800))
    A, B = (O.bodies.append(utils.sphere(p, R, material=m, fixed=True)) for p in [(0, 0, 0), (2 * R, 0, 0)])
    W = O.bodies.append(utils.wall(R, axis=2, sense=-1, material=pm))
    conf = confined_engines(signedStress=True, allContacts=all_contacts)
    O.dt = 1e-7
    bond_first_step(1.05)
    delta = 2e-6
    O.bodies[W].state.vel = (0, 0, -delta / (100 * O.dt))
    O.run(100, True)
    O.bodies[W].state.vel = (0, 0, 0)
    O.run(2, True)
    iw = O.interactions[W, A]
    assert iw.geom.penetrationDepth == pytest.approx(delta, rel=1e-6)
    fw = iw.phys.normalForce.norm()
    # Ip2_FrictMat_FrictMat_FrictPhys: kn = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2), the wall's "radius" is the sphere's
    kn = 2 * (2 * E * R) * (E * R) / (2 * E * R + E * R)
    assert fw == pytest.approx(kn * delta, rel=1e-6)
    want = fw * (R - delta) / (4 * math.pi * R**3) if all_contacts else 0.0
    assert conf.meanStress[A] == pytest.approx(want, rel=1e-9, abs=1e-6)
    assert conf.meanStress[B] == pytest.approx(want, rel=1e-9, abs=1e-6)
    assert conf.meanStress[W] == 0.0  # a wall has no volume: it gets no share


def test_per_contact_mean_stress_is_the_mean_field_value():
    """A row A-B-C of bonded spheres, the ends pushed in by delta each: both bonds carry Fn = kn delta (kn = E R for
    equal radii), a share s = Fn (R - delta/2) / (4 pi R^3) per contact, so the raw sums are s, 2s, s. With
    perContact each particle gets its mean contact term times the mean coordination zbar = (1 + 2 + 1) / 3:
    s zbar / 1 = 2s zbar / 2 = 4s/3 for all three, as in the bulk of a uniformly stressed packing."""
    m = material(tensileStrength=1e12, cohesion=1e12)
    A, B, C_ = (O.bodies.append(utils.sphere((x, 0, 0), R, material=m, fixed=True)) for x in (0, 2 * R, 4 * R))
    conf = confined_engines(signedStress=True, perContact=True)
    O.dt = 1e-7
    bond_first_step(1.05)
    delta = 1e-6
    O.bodies[A].state.vel = (delta / (100 * O.dt), 0, 0)
    O.bodies[C_].state.vel = (-delta / (100 * O.dt), 0, 0)
    O.run(100, True)
    for b in (A, C_):
        O.bodies[b].state.vel = (0, 0, 0)
    O.run(2, True)
    for i, j in ((A, B), (B, C_)):
        assert O.interactions[i, j].geom.penetrationDepth == pytest.approx(delta, rel=1e-6)
        assert O.interactions[i, j].phys.normalForce.norm() == pytest.approx(E * R * delta, rel=1e-6)
    s = E * R * delta * (R - delta / 2) / (4 * math.pi * R**3)
    assert conf.meanCoordination == pytest.approx(4 / 3, rel=1e-12)
    for b in (A, B, C_):
        assert conf.meanStress[b] == pytest.approx(4 * s / 3, rel=1e-6)
    conf.perContact = False
    O.run(1, True)
    assert [conf.meanStress[b] / s for b in (A, B, C_)] == pytest.approx([1, 2, 1], rel=1e-6)


def test_confinement_cap_limits_the_gain():
    """The confined A-D bond of test_law's confinement test, with a cap 0.25: it breaks at 1.25 T R^2, not at
    T R^2 + beta R^2 sigma (which is > 1.5 T R^2 there)."""
    beta, delta, cap = 0.8, 2e-6, 0.25
    m = material()
    A, D, B, Eb = (O.bodies.append(utils.sphere(p, R, material=m, fixed=True)) for p in
                   [(0, 0, 0), (2 * R - 1e-9, 0, 0), (0, 0, 2 * R - 1e-9), (2 * R - 1e-9, 0, 2 * R - 1e-9)])
    conf = confined_engines()
    lw = law()
    lw.confinement, lw.confinementFactor, lw.confinementCap = conf, beta, cap
    O.dt = 1e-7
    bond_first_step(1.05)
    squeeze((B, Eb), lambda b: (0, 0, -delta / (100 * O.dt)), 100)
    O.run(2, True)
    iz = O.interactions[A, B]
    sigma = conf.meanStress[A]
    assert beta * R**2 * sigma > 0.5 * T * R**2  # uncapped the gain would exceed the cap by far
    limit = T * R**2 * (1 + cap)
    peak, step_increment = pull_until_break(A, D, (D, Eb))
    assert limit - 2 * step_increment <= peak <= limit
    assert iz.phys.tensileLimit == pytest.approx(T * R**2)


def rolling_pair(eta, alpha, delta=2e-6, tensile=False):
    """a at the origin, b on top: bonded, then pressed together by delta (or pulled apart by delta/2)."""
    m = material(tensileStrength=1e12, cohesion=1e12)
    a = O.bodies.append(utils.sphere((0, 0, 0), R, material=m, fixed=True))
    b = O.bodies.append(utils.sphere((0, 0, 2 * R), R, material=m, fixed=True))
    engines(1.05)
    lw = law()
    lw.rollingFriction, lw.rollingStiffness = eta, alpha
    O.dt = 1e-7
    bond_first_step(1.05)
    dz = delta / 2 if tensile else -delta
    squeeze((b,), lambda _: (0, 0, dz / (100 * O.dt)), 100)
    O.step()
    return a, b


def test_rolling_moment_elastic_then_cut_at_eta_R_Fn():
    """a spins +w about y, b -w: pure rolling (the contact points move together, no shear); the relative rotation
    grows by -2 w dt per step about y, the moment on a by kr (-2 w dt), kr = alpha Ks R R, up to eta R Fn."""
    eta, alpha, w = 0.2, 0.5, 1.0
    a, b = rolling_pair(eta, alpha)
    I = O.interactions[a, b]
    fn = I.phys.normalForce.dot(I.geom.normal)
    assert fn == pytest.approx(E * R * 2e-6, rel=1e-6)
    kr = alpha * (NU * E * R) * R * R  # Ks = nu_c Ec R
    O.bodies[a].state.angVel = (0, w, 0)
    O.bodies[b].state.angVel = (0, -w, 0)
    n = 5
    O.run(n, True)
    # elastic: after n steps (the torque is of the last step)
    assert I.phys.shearForce.norm() < 1e-9 * fn
    assert O.forces.t(a)[1] == pytest.approx(-kr * 2 * w * O.dt * n, rel=1e-6)
    assert O.forces.t(b)[1] == pytest.approx(kr * 2 * w * O.dt * n, rel=1e-6)
    lim = eta * R * fn
    n_el = lim / (kr * 2 * w * O.dt)
    O.run(int(2 * n_el) + 10, True)
    I = O.interactions[a, b]
    assert I.phys.rollingMoment.norm() == pytest.approx(eta * R * I.phys.normalForce.dot(I.geom.normal), rel=1e-6)
    assert O.forces.t(a).norm() == pytest.approx(lim, rel=1e-3)


def test_rolling_none_in_tension_and_none_when_off():
    a, b = rolling_pair(0.2, 0.5, tensile=True)  # a bond in tension carries no moment
    O.bodies[a].state.angVel = (0, 1.0, 0)
    O.bodies[b].state.angVel = (0, -1.0, 0)
    O.run(5, True)
    I = O.interactions[a, b]
    assert I.phys.normalForce.dot(I.geom.normal) < 0
    assert I.phys.rollingMoment.norm() == 0
    assert O.forces.t(a).norm() < 1e-12
    O.reset()
    a, b = rolling_pair(0.0, 0.5)  # the paper's law: no moment
    O.bodies[a].state.angVel = (0, 1.0, 0)
    O.bodies[b].state.angVel = (0, -1.0, 0)
    O.run(5, True)
    assert O.forces.t(a).norm() < 1e-12


def test_options_default_off_and_one_name_per_concept():
    """params field <-> CLI flag <-> C++ attribute; `--law concrete` on the provisional set (the paper's law) has none
    of the options."""
    from yade_concrete import cli, params as P

    assert P.law_options_on(P.resolve(test="compression", calibration=P.PROVISIONAL_NAME)) == {}
    a = vars(cli.parser("compression").parse_args(["--confinement-factor", "0.5", "--confinement-signed", "--confinement-cap", "3",
                                                     "--confinement-per-contact", "--weibull-modulus", "2", "--rolling-friction", "0.3", "--rolling-stiffness", "0.5"]))
    p = P.resolve(test="compression", **{k: v for k, v in a.items() if k in P.LAW_OPTIONS})
    assert P.law_options_on(p) == dict(confinement_factor=0.5, confinement_signed=True, confinement_cap=3.0, confinement_per_contact=True, weibull_modulus=2.0,
                                       rolling_friction=0.3)
    assert vars(cli.parser("compression").parse_args([]))["confinement_signed"] is None
    with pytest.raises(P.ParamError):
        P.resolve(test="compression", law="cohfrict", weibull_modulus=2.0)


def test_scene_applies_the_options():
    import yade.wrapper as w
    from yade_concrete import scene

    t = scene.build(test="compression", n=600, plots=False, progress=False, verbose=False, confinement_factor=0.5,
                    confinement_signed=True, confinement_cap=3.0, weibull_modulus=2.0, rolling_friction=0.3, rolling_stiffness=0.5)
    kinds = [type(e) for e in O.engines]
    assert kinds.index(w.ConcreteConfinement) == kinds.index(w.InteractionLoop) - 1
    assert t.law.confinement is not None and t.law.confinement.signedStress
    assert (t.law.confinementFactor, t.law.confinementCap, t.law.rollingFriction, t.law.rollingStiffness) == (0.5, 3.0, 0.3, 0.5)
    assert (t.ip2.weibullModulus, t.ip2.weibullSeed) == (2.0, 1)
    limits = [I.phys.tensileLimit for I in O.interactions if isinstance(I.phys, w.ConcretePhys) and I.phys.bonded]
    assert min(limits) < 0.5 * max(limits)  # the scatter acted at bonding
    O.reset()
    t = scene.build(test="compression", n=600, plots=False, progress=False, verbose=False, calibration="provisional")
    assert w.ConcreteConfinement not in [type(e) for e in O.engines]
    assert (t.law.confinementFactor, t.law.rollingFriction, t.ip2.weibullModulus) == (0, 0, 0)
