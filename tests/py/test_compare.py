"""Our law against stock CohFrictMat (and CpmMat, JCFpm where the issue names them), with answers known
independently of either implementation: term-by-term equality on a matched packing, a two-sphere tension test
breaking at the step the hand computation gives, and one test per difference docs/compare.md claims.

Two-sphere scenes: both spheres fixed (blocked DOFs) and moved at prescribed velocities, so every displacement
is known exactly; the bond is made at the first step within a detection range of 1.05, then detection goes
back to touching (as scene.LabTest does).
"""
import math

import numpy as np
import pytest
from yade import O, utils
import yade.wrapper as w

E, NU, MU, T, C = 30e9, 0.2, math.radians(30), 2e6, 4e6
R = 1e-3
DT = 1e-7


# ---- two-sphere scenes, any law --------------------------------------------------------------------------------

def material(law, young=E, poisson=NU, T_=T, C_=C, frictionAngle=MU):
    if law == "concrete":
        return w.ConcreteMat(young=young, poisson=poisson, frictionAngle=frictionAngle, density=2340, tensileStrength=T_, cohesion=C_)
    if law == "cohfrict":
        return w.CohFrictMat(young=young, poisson=poisson, frictionAngle=frictionAngle, density=2340, normalCohesion=T_, shearCohesion=C_,
                             isCohesive=True, momentRotationLaw=False, fragile=True)
    if law == "cpm":
        return w.CpmMat(young=young, poisson=poisson, frictionAngle=frictionAngle, density=2340, sigmaT=C_, epsCrackOnset=1e-4, relDuctility=5)
    if law == "jcfpm":
        return w.JCFpmMat(young=young, poisson=poisson, frictionAngle=frictionAngle, density=2340, tensileStrength=T_, cohesion=C_)
    raise ValueError(law)


def functors(law, ip2kw=None, geom6d=None):
    ip2kw = ip2kw or {}
    if law == "concrete":
        ig = w.Ig2_Sphere_Sphere_ScGeom6D if geom6d else w.Ig2_Sphere_Sphere_ScGeom
        return ig, w.Ip2_ConcreteMat_ConcreteMat_ConcretePhys(**ip2kw), w.Law2_ScGeom_ConcretePhys_Concrete()
    if law == "cohfrict":
        ip2 = dict(setCohesionNow=True, setCohesionOnNewContacts=False)
        ip2.update(ip2kw)
        ig = w.Ig2_Sphere_Sphere_ScGeom if geom6d is False else w.Ig2_Sphere_Sphere_ScGeom6D
        return ig, w.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(**ip2), w.Law2_ScGeom6D_CohFrictPhys_CohesionMoment()
    if law == "cpm":
        return w.Ig2_Sphere_Sphere_ScGeom, w.Ip2_CpmMat_CpmMat_CpmPhys(**ip2kw), w.Law2_ScGeom_CpmPhys_Cpm()
    if law == "jcfpm":
        return w.Ig2_Sphere_Sphere_ScGeom, w.Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(**ip2kw), w.Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM()
    raise ValueError(law)


def pair(law, dist=2 * R, R1=R, R2=R, mats=None, ip2kw=None, geom6d=None, bond=True):
    """A fresh scene (O.reset()) of two fixed spheres along z at `dist`; engines of `law`; if bond, one bonding
    step (range 1.05) then range 1."""
    O.reset()
    m1, m2 = mats if mats else (material(law),) * 2
    i1, i2 = O.materials.append(m1), O.materials.append(m2) if m2 is not m1 else None
    i2 = i1 if i2 is None else i2
    O.bodies.append(utils.sphere((0, 0, 0), R1, material=i1, fixed=True))
    O.bodies.append(utils.sphere((0, 0, dist), R2, material=i2, fixed=True))
    ig, ip2, law2 = functors(law, ip2kw, geom6d)
    O.engines = [
        w.ForceResetter(),
        w.InsertionSortCollider([w.Bo1_Sphere_Aabb(aabbEnlargeFactor=1.05, label="bo1")], ompThreads=1),
        w.InteractionLoop([ig(interactionDetectionFactor=1.05, label="ig2")], [ip2], [law2], ompThreads=1, label="iloop"),
        w.NewtonIntegrator(damping=0),
    ]
    O.dt = DT
    if bond:
        O.step()
        detect_at_touching()
    return ip2, law2


def detect_at_touching():
    O.engines[1].boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
    O.engines[2].geomDispatcher.functors[0].interactionDetectionFactor = 1.0


def I01():
    return O.interactions[0, 1] if O.interactions.has(0, 1) and O.interactions[0, 1].isReal else None


def move(v):
    """Sphere 1 moves at v (tuple), sphere 0 stays."""
    O.bodies[1].state.vel = v


def fn_of(I):
    """Normal force, positive compressive (both laws store normalForce = Fn * normal, normal from 0 to 1)."""
    return I.phys.normalForce.dot(I.geom.normal)


def bonded(I):
    ph = I.phys
    return ph.bonded if isinstance(ph, w.ConcretePhys) else not ph.cohesionBroken


def break_step(law, v, max_steps=2000, **kw):
    """Iteration at which the interaction of the pair disappears under the prescribed motion."""
    pair(law, **kw)
    move(v)
    for _ in range(max_steps):
        O.step()
        if I01() is None:
            return O.iter
    return None


# ---- 1. matched packing: term by term ----------------------------------------------------------------------------

N_PACK, STEPS_PACK = 400, 100
# Positions stay bit-identical for these 100 steps and forces agree to ~5e-13: the two laws differ only in the
# rounding of the torque (ours (R - u/2) n x F, CohFrictMat (contact point - centre) x F). By 300 steps that
# rounding has moved positions by ~1e-16 m and the smallest forces differ by ~5e-6 of themselves (measured).


def _snapshot(law):
    import yade_concrete

    t = yade_concrete.compression(grade="C25", n=N_PACK, seed=1, law=law, progress=False, verbose=False, plots=False,
                                   calibration="provisional",  # the paper's law, which CohFrictMat is term by term
                                   fast_start=1.0)  # the constant rate of the measurement above (8x moves 8x as far)
    for e in O.engines:
        if type(e).__name__ in ("InsertionSortCollider", "InteractionLoop"):
            e.ompThreads = 1
    O.run(STEPS_PACK, True)
    assert sum(t.broken_by_mode()) == 0, "no bond broke yet"
    snap = {}
    for I in O.interactions:
        if I.isReal and I.id1 in t.index and I.id2 in t.index:
            ph = I.phys
            snap[(I.id1, I.id2)] = (ph.kn, ph.ks, np.array(ph.normalForce), np.array(ph.shearForce))
    pos = np.array([O.bodies[int(i)].state.pos for i in t.ids])
    return snap, pos, t


def test_matched_packing_kn_ks_forces_equal_cohfrict():
    """Same cached packing, same bonds, CohFrictMat made stress-free (unp) as scene.LabTest does, one thread:
    after STEPS_PACK steps of compression, before any break, every sphere-sphere interaction has the same kn, ks,
    normal and shear force in both laws to 1e-9 relative (and the same interactions exist, the same positions)."""
    a, pa, ta = _snapshot("concrete")
    b, pb, tb = _snapshot("cohfrict")
    assert set(a) == set(b) and len(a) > 1000
    fscale = max(np.linalg.norm(v[2]) for v in a.values())
    worst = 0.0
    for k, (kn, ks, fn, fs) in a.items():
        kn2, ks2, fn2, fs2 = b[k]
        assert kn2 == pytest.approx(kn, rel=1e-12) and ks2 == pytest.approx(ks, rel=1e-12)
        for x, y in ((fn, fn2), (fs, fs2)):
            d = np.linalg.norm(x - y) / max(np.linalg.norm(x), 1e-6 * fscale)
            worst = max(worst, d)
    assert worst < 1e-9, worst
    assert fscale > 0 and np.array_equal(pa, pb)


def test_stock_cohfrict_prestress_breaks_exactly_the_predicted_bonds():
    """Stock CohFrictMat (unp = 0) on our packing (no overlaps: every bond is across a gap g): a bond pulls with
    kn g from the first step and breaks at once iff kn g > T Rmin^2. Predicted from the geometry alone."""
    import yade_concrete
    from yade_concrete import compare

    t = yade_concrete.compression(grade="C25", n=N_PACK, seed=1, law="cohfrict", progress=False, verbose=False, plots=False,
                                   calibration="provisional")
    pred, total = 0, 0
    for I in O.interactions:
        if I.isReal and isinstance(I.phys, w.CohFrictPhys) and not I.phys.cohesionBroken:
            total += 1
            pred += I.phys.kn * (-I.geom.penetrationDepth) > I.phys.normalAdhesion
    compare.make_prestressed()
    O.step()
    bt, bs = t.broken_by_mode()
    assert bs == 0 and bt == pred and pred > 0.5 * total


# ---- 2. two-sphere tension ---------------------------------------------------------------------------------------

def test_two_sphere_tension_breaks_at_the_same_step():
    """Touching pair pulled apart at v: Fn = -kn v dt k after k displacement steps, the bond breaks at the first
    k with kn v dt k > T R^2; kn = E R. Both laws remove the interaction at that same iteration."""
    v = 0.0037  # m/s: kn v dt = 0.0111 N per step, T R^2 = 2 N: k = 181 (2 / 0.0111 = 180.2, not an integer)
    kn = E * R
    k = math.floor(T * R * R / (kn * v * DT)) + 1
    steps = {law: break_step(law, (0, 0, v)) for law in ("concrete", "cohfrict")}
    assert steps["concrete"] == steps["cohfrict"]
    # the bonding step (iteration 0) is made at rest; the geometry of iteration i >= 1 sees i - 1 displacements,
    # the break is at iteration k + 1 and O.iter is then k + 2
    assert steps["concrete"] == k + 2


# ---- 3. each difference ------------------------------------------------------------------------------------------

def _shear_under_normal(law, dn, vs=0.2, max_steps=5000):
    """Bond a touching pair, open (dn < 0: tension) or close it by |dn| and hold, then shear at vs along x.
    Returns (Fn at break, |Fs| just before, step of break, interaction after break or None, Fs after)."""
    pair(law)
    n_open = 50
    move((0, 0, -dn / (n_open * DT)))
    O.run(n_open, True)
    move((vs, 0, 0))
    prev = None
    for _ in range(max_steps):
        I = I01()
        prev = (fn_of(I), I.phys.shearForce.norm())
        O.step()
        I = I01()
        if I is None or not bonded(I):
            return prev, I
    raise AssertionError("no shear break")


def test_bonded_shear_strength_under_tension():
    """Bonded, in tension Fn < 0: ours |Fs| <= C R^2 (the frictional term never negative, as the paper's eq. 8
    with max(Fn, 0)); CohFrictMat |Fs| <= C R^2 + Fn tan(mu), lowered by the tension."""
    dn = -0.5 * T * R * R / (E * R)  # half the tensile limit
    fn_target = E * R * dn
    ks, step_fs = NU * E * R, NU * E * R * 0.2 * DT
    (fn, fs), _ = _shear_under_normal("concrete", dn)
    assert fn == pytest.approx(fn_target, rel=1e-2)  # (the shear displacement stretches the pair a little: 0.3 %)
    assert C * R * R - step_fs <= fs <= C * R * R
    (fn, fs), _ = _shear_under_normal("cohfrict", dn)
    assert fn == pytest.approx(fn_target, rel=1e-2)
    lim = C * R * R + fn * math.tan(MU)
    assert lim - step_fs <= fs <= lim and lim < 0.9 * C * R * R
    assert ks > 0


def test_bonded_shear_strength_under_compression_is_the_same():
    dn = 0.5 * T * R * R / (E * R)
    lim = C * R * R + E * R * dn * math.tan(MU)
    step_fs = NU * E * R * 0.2 * DT
    for law in ("concrete", "cohfrict"):
        O.reset()
        (fn, fs), I = _shear_under_normal(law, dn)
        assert lim - step_fs <= fs <= lim
        # after the shear break, under compression: frictional, |Fs| cut to Fn tan(mu), the contact stays
        assert I is not None and I.phys.shearForce.norm() == pytest.approx(fn_of(I) * math.tan(MU), rel=1e-9)


def test_shear_break_under_tension():
    """A bond breaking in shear while in tension: ours removes the interaction in that same step (an unbonded
    contact carries no tension); CohFrictMat keeps it one more step with zero force (normalForce zeroed, shear cut
    to max(0, Fn tan mu) = 0) and erases it at the next step (tension above its now zero adhesion)."""
    dn = -0.5 * T * R * R / (E * R)
    _, I = _shear_under_normal("concrete", dn)
    assert I is None
    O.reset()
    _, I = _shear_under_normal("cohfrict", dn)
    assert I is not None and I.phys.cohesionBroken
    assert I.phys.normalForce.norm() == 0 and I.phys.shearForce.norm() == 0
    O.step()
    assert I01() is None


def test_after_tensile_break_recontact_is_frictional_in_both():
    """After a tensile break both laws remove the interaction; pushed back into contact the pair makes a new,
    unbonded contact (ours: created after cohesiveThresholdIter; CohFrictMat: setCohesionNow is off by then and
    setCohesionOnNewContacts False): pulled again it is removed as soon as Fn < 0."""
    for law in ("concrete", "cohfrict"):
        O.reset()
        assert break_step(law, (0, 0, 1.0)) is not None
        O.run(20, True)  # past ours' cohesiveThresholdIter (10)
        move((0, 0, -1.0))
        for _ in range(3000):
            O.step()
            I = I01()
            if I is not None and fn_of(I) > 0:
                break
        assert I is not None and not bonded(I), law
        move((0, 0, 1.0))
        for _ in range(3000):
            O.step()
            I = I01()
            if I is None:
                break
            assert fn_of(I) >= 0
        assert I is None


def test_setCohesionNow_switches_off_only_at_a_later_Ip2_call():
    """CohFrictMat's setCohesionNow turns itself off in the Ip2 functor, at its first call in a later iteration
    than the one it first ran in. With no interaction (spheres apart) the functor is never called: the flag stays
    on for any number of steps and the first contact, however late, is bonded. Ours bonds only contacts made
    before cohesiveThresholdIter (10)."""
    for law in ("cohfrict", "concrete"):
        O.reset()
        ip2, _ = pair(law, dist=2.5 * R, bond=False)
        detect_at_touching()
        O.run(100, True)
        assert I01() is None
        if law == "cohfrict":
            assert ip2.setCohesionNow
        move((0, 0, -1.0))
        while I01() is None:
            O.step()
        assert O.iter > 100
        assert bonded(I01()) == (law == "cohfrict")
        if law == "cohfrict":
            O.step()
            assert not ip2.setCohesionNow  # a later call switched it off


def test_setCohesionNow_rebonds_broken_contacts_ours_never():
    """Setting setCohesionNow again re-bonds every current contact of CohFrictMat, including one broken in
    shear, with full adhesion (and unp unchanged). A broken bond of ours never returns."""
    dn = 0.5 * T * R * R / (E * R)
    _shear_under_normal("cohfrict", dn)
    I = I01()
    assert I.phys.cohesionBroken and I.phys.normalAdhesion == 0
    O.engines[2].physDispatcher.functors[0].setCohesionNow = True
    move((0, 0, 0))
    O.step()
    I = I01()
    assert not I.phys.cohesionBroken and I.phys.normalAdhesion == pytest.approx(T * R * R)
    O.reset()
    _shear_under_normal("concrete", dn)
    O.engines[2].physDispatcher.functors[0].cohesiveThresholdIter = -1  # "always bond": for new contacts only
    move((0, 0, 0))
    O.step()
    assert not I01().phys.bonded and I01().phys.failureMode == 2


def test_bonds_on_new_contacts_reference():
    """setCohesionOnNewContacts=True (CohFrictMat) / cohesiveThresholdIter=-1 (ours): a contact formed late is
    bonded in both. Its reference differs: CohFrictMat keeps unp = 0, so the overlap u0 at first detection is
    force kn u0; ours refPenetration = u0, zero force there. Pulled back to u = 0 CohFrictMat is at zero force,
    ours at -kn u0 (tension)."""
    res = {}
    for law in ("cohfrict", "concrete"):
        O.reset()
        kw = dict(setCohesionOnNewContacts=True, setCohesionNow=False) if law == "cohfrict" else dict(cohesiveThresholdIter=-1)
        pair(law, dist=2.2 * R, bond=False, ip2kw=kw)
        detect_at_touching()
        move((0, 0, -0.7))
        while I01() is None:
            O.step()
        I = I01()
        u0 = I.geom.penetrationDepth
        res[law] = (bonded(I), u0, fn_of(I))
    (b1, u1, f1), (b2, u2, f2) = res["cohfrict"], res["concrete"]
    assert b1 and b2 and u1 == u2 > 0
    assert f1 == pytest.approx(E * R * u1, rel=1e-9) and f2 == 0


def test_stiffness_unequal_radii_and_moduli():
    """Ra = 1 mm, Rb = 3 mm, Ea = 10 GPa, Eb = 40 GPa, nu 0.2 / 0.3: ours and CohFrictMat (and JCFpm) give the same
    kn = 2 Ea Ra Eb Rb/(Ea Ra + Eb Rb) and ks (springs nu_i E_i 2R_i in series); CpmMat gives kn = pi Rmin^2 (Ea+Eb)/2 / L."""
    Ra, Rb, Ea, Eb, na, nb = 1e-3, 3e-3, 10e9, 40e9, 0.2, 0.3
    kn = 2 * Ea * Ra * Eb * Rb / (Ea * Ra + Eb * Rb)
    ks = 2 * Ea * Ra * na * Eb * Rb * nb / (Ea * Ra * na + Eb * Rb * nb)
    got = {}
    for law in ("concrete", "cohfrict", "jcfpm", "cpm"):
        O.reset()
        pair(law, dist=Ra + Rb, R1=Ra, R2=Rb, mats=(material(law, young=Ea, poisson=na), material(law, young=Eb, poisson=nb)))
        got[law] = (I01().phys.kn, I01().phys.ks)
    for law in ("concrete", "cohfrict", "jcfpm"):
        assert got[law][0] == pytest.approx(kn, rel=1e-12) and got[law][1] == pytest.approx(ks, rel=1e-12), law
    L = Ra + Rb
    assert got["cpm"][0] == pytest.approx(math.pi * Ra**2 * 0.5 * (Ea + Eb) / L, rel=1e-12)


def test_min_radius_strength_rule():
    """Unequal radii 1 and 3 mm: the tensile force limit is T Rmin^2 in ours and CohFrictMat, T pi Rmin^2 in JCFpm
    (and CpmMat's cross-section is pi Rmin^2): a factor pi, which params.cpm_mat_kw divides out."""
    Ra, Rb = 1e-3, 3e-3
    got = {}
    for law in ("concrete", "cohfrict", "jcfpm", "cpm"):
        O.reset()
        pair(law, dist=Ra + Rb, R1=Ra, R2=Rb)
        ph = I01().phys
        got[law] = {"concrete": lambda: ph.tensileLimit, "cohfrict": lambda: ph.normalAdhesion, "jcfpm": lambda: ph.FnMax,
                    "cpm": lambda: ph.crossSection}[law]()
    assert got["concrete"] == pytest.approx(T * Ra**2, rel=1e-12)
    assert got["cohfrict"] == pytest.approx(T * Ra**2, rel=1e-12)
    assert got["jcfpm"] == pytest.approx(math.pi * T * Ra**2, rel=1e-12)
    assert got["cpm"] == pytest.approx(math.pi * Ra**2, rel=1e-12)


def test_geometry_ours_runs_on_plain_ScGeom_and_on_ScGeom6D_alike():
    """Ours needs only ScGeom; on ScGeom6D (a subclass, what CohFrictMat's law requires: its Ip2 and Law2
    YADE_CAST the geometry to ScGeom6D, so plain ScGeom is not an option there) it gives identical forces. The
    per-step cost of the 6D geometry is measured by scripts/bench_law.py (law concrete6d)."""
    res = {}
    for g6 in (False, True):
        pair("concrete", dist=2 * R - 1e-7, geom6d=g6)
        assert isinstance(I01().geom, w.ScGeom6D) == g6
        move((0.01, 0, -0.05))
        O.run(20, True)
        res[g6] = (np.array(I01().phys.normalForce), np.array(I01().phys.shearForce))
    assert np.array_equal(res[False][0], res[True][0]) and np.array_equal(res[False][1], res[True][1]) and np.linalg.norm(res[True][0]) > 0


# ---- bad material values ----------------------------------------------------------------------------------------

BAD = [("young", -1e9), ("young", float("nan")), ("strength", -1e6), ("strength", float("nan"))]


def _bad_kw(law, what, v):
    if what == "young":
        return dict(young=v)
    return dict(T_=v)


@pytest.mark.parametrize("what,v", BAD)
def test_bad_values_ours_refused(what, v):
    with pytest.raises(ValueError):
        material("concrete", **_bad_kw("concrete", what, v))


def _outcome(law, what, v):
    """Run a compressed pair 50 steps with the bad value; return 'error', 'nan', 'attract' or 'runs'."""
    try:
        m = material(law, **_bad_kw(law, what, v))
    except Exception:
        return "refused"
    pair(law, dist=2 * R - 1e-6, mats=(m, m))
    move((0, 0, -0.01))
    O.run(50, True)
    I = I01()
    if I is None:
        return "no contact"
    f = fn_of(I)
    if not math.isfinite(f):
        return "nan"
    return "attract" if f < 0 else "runs"


@pytest.mark.parametrize("law,what,v,expected", [
    ("cohfrict", "young", -1e9, "attract"),  # kn < 0: an overlap pulls (unstable), no message
    ("cohfrict", "young", float("nan"), "nan"),  # NaN forces, no message
    ("cohfrict", "strength", -1e6, "runs"),  # negative adhesion: the bond now "breaks" when its compression falls below |T| R^2
    ("cohfrict", "strength", float("nan"), "runs"),  # NaN comparisons are false: the bond never breaks, silently
    ("cpm", "young", -1e9, "attract"),
    ("cpm", "strength", -1e6, "runs"),  # sigmaT < 0 accepted (the compressed pair is not tested in shear)
    ("cpm", "strength", float("nan"), "runs"),
])
def test_bad_values_stock_laws_accepted_silently(law, what, v, expected):
    assert _outcome(law, what, v) == expected


def test_bad_young_nan_cpm_kills_the_process():
    """CpmMat with young = NaN: YADE_VERIFY(!isnan(sigmaN)) in Law2_ScGeom_CpmPhys_Cpm terminates the whole
    process (not an exception): checked in a child process."""
    import os
    import subprocess
    import sys

    here = os.path.dirname(os.path.abspath(__file__))
    code = ("import sys; sys.path.insert(0, %r); sys.path.insert(0, %r); from yade_concrete import boot; boot.boot(); "
            "import test_compare as tc; print(tc._outcome('cpm', 'young', float('nan')), flush=True)") % (os.path.join(here, "..", "..", "py"), here)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode != 0 and "isnan(sigmaN)" in (r.stdout + r.stderr)
