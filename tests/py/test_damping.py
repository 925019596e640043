"""ConcreteAffineDamping (Params.damping_frame "affine"): Cundall's damping, eq. (9), of the velocity fluctuation
about the best-fit affine field, against hand-computed one-step velocities; and how the scenes wire it.

The bodies sit at the 8 corners of a cube, (+-a, +-a, +-a). Their velocities are an affine field G x plus a
fluctuation c s_i along z, s_i = sign(x y z) of the corner: s is orthogonal to constants and to every linear function
on the corners, so the least-squares fit returns G exactly and the fluctuation is c s_i. With a constant force F along
z on every body, eq. (9) in NewtonIntegrator's second-order form gives the force (1 - alpha) F where F pushes along
the fluctuation (s_i = +1, c F > 0) and (1 + alpha) F where it pushes against it; x and y carry no force."""
import math

import pytest
from yade import O, utils
from yade.wrapper import ConcreteAffineDamping, ForceResetter, FrictMat, NewtonIntegrator

from yade import Vector3

from yade_concrete import measure, params as P

A, RADIUS, RHO = 0.1, 0.01, 2340.0
ALPHA, F, TORQUE, DT = 0.4, 2.0, 3e-4, 1e-6
K, OMEGA0 = 0.5, 0.8  # the field: compression -K along z, a rigid rotation OMEGA0 about z
C, W = 0.2, 0.3  # the fluctuations: velocity C s_i along z, spin W s_i about z


def corners():
    return [(sx * A, sy * A, sz * A) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]


def sgn(x):
    return (x > 0) - (x < 0)


def field(x):
    """G x with G = [[0, -OMEGA0, 0], [OMEGA0, 0, 0], [0, 0, -K]]: spin OMEGA0 about z, compression along z."""
    return (-OMEGA0 * x[1], OMEGA0 * x[0], -K * x[2])


def cube_scene(affine, energy=False):
    ids = []
    mat = O.materials.append(FrictMat(density=RHO))
    for x in corners():
        s = sgn(x[0] * x[1] * x[2])
        b = O.bodies.append(utils.sphere(x, RADIUS, material=mat))
        v = field(x)
        O.bodies[b].state.vel = (v[0], v[1], v[2] + C * s)
        O.bodies[b].state.angVel = (0, 0, OMEGA0 + W * s)
        O.forces.setPermF(b, (0, 0, F))
        O.forces.setPermT(b, (0, 0, TORQUE))
        ids.append((b, s, x))
    O.engines = [ForceResetter()] + ([ConcreteAffineDamping(damping=ALPHA, label="affineDamping")] if affine else []) + [
        NewtonIntegrator(damping=0.0 if affine else ALPHA)]
    O.dt = DT
    O.trackEnergy = energy
    return ids


def test_the_fluctuation_sets_the_sign_by_hand():
    ids = cube_scene(affine=True)
    m = 4 / 3 * math.pi * RADIUS**3 * RHO
    inertia = 0.4 * m * RADIUS**2
    assert O.dt * F / m < 0.01 * C and O.dt * TORQUE / inertia < 0.01 * W  # the half-step term does not flip a sign
    v0 = {b: tuple(O.bodies[b].state.vel) for b, s, x in ids}
    w0 = {b: tuple(O.bodies[b].state.angVel) for b, s, x in ids}
    O.step()
    d = O.engines[1]
    assert d.velGrad[2, 2] == pytest.approx(-K, rel=1e-9) and d.velGrad[1, 0] == pytest.approx(OMEGA0, rel=1e-9)
    assert d.velGrad[0, 1] == pytest.approx(-OMEGA0, rel=1e-9) and abs(d.velGrad[0, 0]) < 1e-9
    assert d.meanVel.norm() < 1e-12
    for b, s, x in ids:
        st = O.bodies[b].state
        # F along +z: the fluctuation C s along +z for s = +1 -> (1 - alpha) F; against it for s = -1 -> (1 + alpha) F
        assert st.vel[2] - v0[b][2] == pytest.approx((1 - ALPHA * s) * F / m * DT, rel=1e-9)
        assert st.vel[0] == pytest.approx(v0[b][0], abs=1e-15) and st.vel[1] == pytest.approx(v0[b][1], abs=1e-15)
        # the spin W s about the field's OMEGA0 sets the torque's sign, not OMEGA0 itself (which is > W: all positive)
        assert st.angVel[2] - w0[b][2] == pytest.approx((1 - ALPHA * s) * TORQUE / inertia * DT, rel=1e-9)


def test_absolute_damping_follows_the_steady_motion_instead():
    """The same bodies under NewtonIntegrator's own damping: the sign is that of the whole velocity, -K z + C s, which
    the field sets (K A = 0.05 < C = 0.2 here, so the fluctuation still wins along z) -- and of the whole spin,
    OMEGA0 + W s > 0 for every body: every torque is cut by alpha, whatever the body's own spin does."""
    ids = cube_scene(affine=False)
    m = 4 / 3 * math.pi * RADIUS**3 * RHO
    inertia = 0.4 * m * RADIUS**2
    w0 = {b: O.bodies[b].state.angVel[2] for b, s, x in ids}
    O.step()
    for b, s, x in ids:
        assert O.bodies[b].state.angVel[2] - w0[b] == pytest.approx((1 - ALPHA) * TORQUE / inertia * DT, rel=1e-9)


def test_dissipated_energy_by_hand():
    """O.energy['nonviscDamp'] of one step: sum over bodies and components of alpha |f| |v_fluct| dt (NewtonIntegrator's
    formula with the fluctuation): 8 (|F| C + |T| W) alpha dt."""
    cube_scene(affine=True, energy=True)
    O.step()
    assert O.energy["nonviscDamp"] == pytest.approx(8 * (F * C + TORQUE * W) * ALPHA * DT, rel=1e-9)


def stopped_with(capfd, message):
    """Run 3 steps: the engine must stop the run at its first step with `message`. O.wait() raises it, unless the run
    had already stopped when wait() began (YADE 2023.02a's pyOmega::wait then returns at once): the log has it anyway."""
    raised = ""
    try:
        O.run(3, True)
    except RuntimeError as e:
        raised = str(e)
    assert O.iter == 0  # nothing moved
    assert message in raised or message in capfd.readouterr().err


def test_both_dampings_at_once_stop_the_run_with_a_message(capfd):
    cube_scene(affine=True)
    O.engines[-1].damping = 0.4
    stopped_with(capfd, "NewtonIntegrator.damping is 0.4, so every body would be damped twice")


def test_a_bad_alpha_is_named(capfd):
    cube_scene(affine=True)
    O.engines[1].damping = 1.5
    stopped_with(capfd, "ConcreteAffineDamping.damping = 1.5 is invalid: it must be in [0, 1)")


def test_params_name_a_bad_frame():
    with pytest.raises(P.ParamError, match=r"damping_frame \(--damping-frame\) must be one of absolute, affine, running, got 'lab'"):
        P.resolve(test="compression", damping_frame="lab")


def test_the_scene_damps_the_fluctuation_in_place_of_newton():
    from yade_concrete import scene

    t = scene.build(test="compression", n=300, seed=1, calibration=P.PROVISIONAL_NAME, damping_frame="affine", verbose=False)
    names = [type(e).__name__ for e in O.engines]
    k = names.index("ConcreteNewtonIntegrator")
    assert names[k - 1] == "ConcreteAffineDamping" and names[k - 2] == "ConcreteForceFlush"
    assert O.engines[k].damping == 0 and O.engines[k - 1].damping == t.p.damping == 0.4
    assert O.engines[k].affineDamping.label == O.engines[k - 1].label == "affineDamping"  # the integrator applies the damping in its pass
    O.run(200, True)
    # the platens close along z: the fit finds the compression (negative G_zz) and a lateral expansion
    G = O.engines[k - 1].velGrad
    assert G[2, 2] < 0 and G[0, 0] > 0 and G[1, 1] > 0
    # one more step with NewtonIntegrator off, so that the engine fits the velocities still in place: numpy's
    # least squares (measure.affine_fit, pinv) on the same spheres gives the same field
    O.engines[k].dead = True
    O.step()
    bs = [O.bodies[int(i)] for i in t.ids]
    v0, Gnp, xc = measure.affine_fit([b.state.pos for b in bs], [b.state.vel for b in bs], [b.state.mass for b in bs])
    G = O.engines[k - 1].velGrad
    scale = abs(Gnp[2][2])
    assert max(abs(G[i, j] - Gnp[i][j]) for i in range(3) for j in range(3)) < 1e-9 * scale
    assert (O.engines[k - 1].meanVel - Vector3(*v0)).norm() < 1e-9 * scale * t.D


def test_mpi_and_periodic_refuse_it():
    from yade_concrete import mpi, periodic

    p = P.resolve(test="compression", damping_frame="affine", calibration=P.PROVISIONAL_NAME)
    with pytest.raises(P.ParamError, match="each worker would fit the velocity field of its own subdomain"):
        mpi.refuse(p)
    with pytest.raises(P.ParamError, match="NewtonIntegrator already damps the fluctuation about the cell's velocity gradient"):
        periodic.PeriodicTest(p, "compression")


def test_the_affine_study_keeps_its_own_runs_and_files():
    """scripts/tradeoff.py --quasi-static --damping-frame affine: its runs carry damping_frame, its table reads only
    them (an absolute run of the same point is another run), 0.25/s is its slowest rate at every size, and it is
    written to quasi_static[_<test>]_affine. By hand: n 20000 at 30.0 / 30.3 / 30.9 / 31.5 MPa (0.25-2/s): +1.0 % at
    0.5/s, +3.0 % at 1/s, so q = 0.5/s."""
    from yade_concrete import tradeoff as T

    assert T.qs_name("compression", "affine") == "quasi_static_affine" and T.qs_name("brazilian", "affine") == "quasi_static_brazilian_affine"
    assert T.qs_name("compression") == "quasi_static"
    assert T.qs_rates(20000, "affine") == [0.25, 0.5, 1.0, 2.0, 4.0]
    pts = T.qs_points((1,), (20000,), frame="affine")
    assert [p[1]["strain_rate"] for p in pts] == [4.0, 2.0, 1.0, 0.5, 0.25] and all(p[1]["damping_frame"] == "affine" for p in pts)

    def rec(rate, fc, frame):
        return {"test": "compression", "fields": dict(T.qs_base(frame), n=20000, strain_rate=rate), "seed": 1, "fc_MPa": fc,
                "steps": 1000 / rate, "wall_s": 1.0 / rate}

    recs = [rec(r, fc, "affine") for r, fc in zip((0.25, 0.5, 1.0, 2.0), (30.0, 30.3, 30.9, 31.5))]
    recs += [rec(r, 99.0, "absolute") for r in (0.125, 0.25, 0.5, 1.0, 2.0)]
    qs = T.quasi_static(recs, frame="affine")
    assert qs[20000]["rate"] == 0.5 and qs[20000]["rates"][1.0]["diff_pct"] == pytest.approx(3.0)
    assert T.quasi_static(recs)[20000]["rates"][0.25]["fc_MPa"] == 99.0  # the absolute study reads its own


def test_a_study_at_another_damping_keeps_its_own_runs_and_files():
    """scripts/tradeoff.py --quasi-static --damping 0.2: its runs carry damping 0.2 (BASE's 0.4 runs are the default
    study's), its file names say so, and BASE's damping keeps the names and fields of the studies run before it. By
    hand: n 4000 at 28.0 / 28.2 / 28.5 / 29.0 MPa (0.25-2/s): +0.7 % at 0.5/s, +1.8 % at 1/s, +3.6 % at 2/s, so q = 1/s."""
    from yade_concrete import tradeoff as T

    assert T.qs_name("compression", "affine", 0.2) == "quasi_static_affine_damping0.2"
    assert T.qs_name("brazilian", damping=0.8) == "quasi_static_brazilian_damping0.8"
    assert T.qs_name("compression", "affine", T.BASE["damping"]) == "quasi_static_affine"
    assert T.qs_base() == T.BASE and T.qs_base("affine") == dict(T.BASE, damping_frame="affine")
    assert T.qs_base("affine", 0.2) == dict(T.BASE, damping=0.2, damping_frame="affine")
    assert all(p[1]["damping"] == 0.2 for p in T.qs_points((1,), (4000,), frame="affine", damping=0.2))
    # the slower rate where the default study's peak still moved is that study's: another damping starts at 0.25/s
    assert T.qs_rates(10000, "affine") == [0.125, 0.25, 0.5, 1.0, 2.0, 4.0]
    assert T.qs_rates(10000, "affine", 0.2) == [0.25, 0.5, 1.0, 2.0, 4.0]
    # unless its own runs showed the peak still moving (QS_SLOWEST_STUDY): splitting at 0.2 at 20,000 spheres, where
    # session 19's three seeds gave 3.84 MPa at 0.25/s and 3.89 at 0.5/s (+1.3 %, past half the 2 % tolerance)
    assert T.qs_rates(20000, "affine", 0.2, "brazilian") == [0.125, 0.25, 0.5, 1.0, 2.0, 4.0]
    assert T.qs_rates(20000, "affine", 0.2) == T.qs_rates(10000, "affine", 0.2, "brazilian") == [0.25, 0.5, 1.0, 2.0, 4.0]
    assert [p[1]["strain_rate"] for p in T.qs_points((1,), (20000,), "brazilian", "affine", 0.2)][-1] == 0.125

    def rec(rate, fc, damping):
        return {"test": "compression", "fields": dict(T.qs_base("affine", damping), n=4000, strain_rate=rate), "seed": 1, "fc_MPa": fc,
                "steps": 1000 / rate, "wall_s": 1.0 / rate}

    recs = [rec(r, fc, 0.2) for r, fc in zip((0.25, 0.5, 1.0, 2.0, 4.0), (28.0, 28.2, 28.5, 29.0, 30.0))]
    recs += [rec(r, 99.0, 0.4) for r in (0.25, 0.5, 1.0, 2.0, 4.0)]
    qs = T.quasi_static(recs, frame="affine", damping=0.2)
    assert qs[4000]["rate"] == 1.0 and qs[4000]["rates"][2.0]["diff_pct"] == pytest.approx(100 * (29.0 / 28.0 - 1))
    assert T.quasi_static(recs, frame="affine")[4000]["rates"][0.25]["fc_MPa"] == 99.0  # BASE's damping reads its own

def test_damping_bias_by_hand():
    """measure.damping_bias on the cube's corners with a strong field: compression K = 5/s along z (K A = 0.5 m/s
    > C), spin OMEGA0; fluctuation C s along z; force F along z. By hand: every corner's field speed is
    A sqrt(2 OMEGA0^2 + K^2), its fluctuation C; v_z has the field's sign at every corner (share 1); and the damping
    sign along z, sgn(F v_z) = -sgn(z), differs from sgn(F C s) = s at 4 of the 8 corners: 4 of the 24 components
    (x and y carry no force: 0 on both sides)."""
    import numpy as np

    k = 5.0
    pos = np.array(corners())
    s = np.sign(pos.prod(axis=1))
    field = np.column_stack([-OMEGA0 * pos[:, 1], OMEGA0 * pos[:, 0], -k * pos[:, 2]])
    vel = field + np.column_stack([0 * s, 0 * s, C * s])
    force = np.tile([0.0, 0.0, F], (8, 1))
    b = measure.damping_bias(pos, vel, force, np.full(8, 2.0))
    assert b["field_rms"] == pytest.approx(A * math.sqrt(2 * OMEGA0**2 + k**2), rel=1e-12)
    assert b["fluct_rms"] == pytest.approx(C, rel=1e-12)
    assert b["field_sign_share"] == 1.0
    assert b["damping_sign_differs"] == pytest.approx(4 / 24)
    with pytest.raises(ValueError, match=r"affine_fit: pos and vel must be \(n, 3\) and mass \(n,\)"):
        measure.affine_fit(pos, vel[:, :2], np.ones(8))


def test_a_larger_specimen_with_the_affine_damping_gets_its_own_exponent():
    """The balanced preset's rate at n 2000 with the affine damping (compression 2/s, PRESET_FRAME), scaled to n 10000
    by the affine study's n^-0.581: 2 x 5^-0.581 = 0.7851 /s (NewtonIntegrator's damping: 1/s x 5^-0.598, 0.382 /s);
    the exponent is the kept study's (quasi_static_affine.json)."""
    import json
    import os

    from yade_concrete import tradeoff as T

    p = P.resolve(test="compression", n=10000, damping_frame="affine")
    assert p.strain_rate == 0.785 and "^-0.581 (affine damping)" in p.strain_rate_source
    assert P.resolve(test="compression", n=10000, calibration="provisional").strain_rate == 0.382
    # splitting: the affine study's n^-0.640 (over 1,000-10,000 spheres), steeper than NewtonIntegrator's n^-0.481:
    # 5^-0.640 = 0.3569 /s against 0.461 /s
    assert P.resolve(test="brazilian", n=10000, damping_frame="affine").strain_rate == 0.357
    for test in P.TESTS:
        path = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "tradeoff", T.qs_name(test, "affine") + ".json")
        with open(path) as f:
            qs = {int(n): v for n, v in json.load(f).items()}
        assert P.QS_RATE_EXPONENT_FRAME["affine"][test] == pytest.approx(T.qs_rate_exponent(qs, "fit_rate"), abs=5e-4)


def test_the_studys_damping_flags_are_checked_before_any_run():
    """scripts/tradeoff.py: --damping and --damping-frame belong to --quasi-static, and an alpha outside [0, 1) is
    refused by name, before YADE is started."""
    import os
    import subprocess
    import sys

    script = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "tradeoff.py")
    for args, msg in ((["--damping", "0.2"], "--damping goes with --quasi-static"),
                      (["--quasi-static", "--damping", "1.5"], "--damping must be in [0, 1), got 1.5"),
                      (["--damping-frame", "affine"], "--damping-frame goes with --quasi-static")):
        r = subprocess.run([sys.executable, script] + args, capture_output=True, text=True, timeout=60)
        assert r.returncode != 0 and msg in r.stderr, (args, r.stderr)


def test_the_presets_rate_under_the_affine_damping_by_hand():
    """tradeoff.preset_frame_study on hand-made runs (3 seeds, 2,000 spheres, steps 6000 / rate): the reference at
    30.0 MPa, E 25 GPa; 1 / 2 / 4 /s at 29.7 / 29.5 / 29.8 MPa (-1.0 / -1.7 / -0.7 %), each fast start equal to its
    constant-rate run. All three are within 2 %; 4/s is the cheapest, but scaled to 4,000 spheres by n^-0.581 it is
    4 x 2^-0.581 = 2.67/s, above that size's rate at 2 % off its fit 30 + 0.3 r (slowest 0.25/s: 30.075 x 1.02 = 30 +
    0.3 r, r = 2.255/s), so balanced is 2/s (1.33/s there) with the fast start 8/2 = 4; at 5 % the rate there is
    5.26/s, capped at the fastest run, 4/s: fast is 4/s with the fast start 2."""
    from yade_concrete import tradeoff as T

    def rec(fields, fc, seed, rate):
        return {"test": "compression", "fields": fields, "seed": seed, "fc_MPa": fc + 0.1 * (seed - 2), "E_GPa": 25.0,
                "steps": 6000 / rate, "wall_s": 1.0, "n_particles": 2000, "eps_peak": 2e-3}

    recs = [rec(dict(T.REFERENCE), 30.0, s, 0.25) for s in (1, 2, 3)]
    for rate, fc in ((1.0, 29.7), (2.0, 29.5), (4.0, 29.8)):
        f = T.pf_fields("compression", "affine", rate)
        assert f == dict(n=2000, dt_safety=0.8, strain_rate=rate, damping=0.4, damping_frame="affine")
        fs = T.fs_fields(f, T.pf_fast_start(rate), P.FAST_START_UNTIL)
        recs += [rec(f, fc, s, rate) for s in (1, 2, 3)] + [dict(rec(fs, fc, s, rate), steps=3000 / rate) for s in (1, 2, 3)]
    assert {p[1].get("fast_start") for p in T.pf_runs("compression")} == {None, 8.0, 4.0, 2.0}
    qs = {4000: {"rates": {0.25: {}, 4.0: {}}, "fit": {"f0": 30.0, "a": 0.3, "p": 1.0}}}
    st = T.preset_frame_study(recs, "compression", "affine", qs=qs)
    assert [r["rate"] for r in st["rows"]] == [1.0, 2.0, 4.0]
    assert st["rows"][1]["err_fc_MPa_pct"] == pytest.approx(100 * (29.5 / 30.0 - 1))
    assert st["rows"][2]["scaled"]["balanced"]["sizes"]["4000"] == pytest.approx((2.67, 2.255), abs=1e-3)
    assert not st["rows"][2]["scaled"]["balanced"]["ok"] and st["rows"][2]["scaled"]["fast"]["ok"]
    assert st["rows"][0]["fast_start"]["steps_saved_pct"] == pytest.approx(50.0)
    assert st["balanced"] == {"strain_rate": 2.0, "fast_start": 4.0}
    assert st["fast"] == {"strain_rate": 4.0, "fast_start": 2.0}
    # without the larger sizes' constraint the cheapest within 2 % wins
    assert T.preset_frame_study(recs, "compression", "affine")["balanced"] == {"strain_rate": 4.0, "fast_start": 2.0}


def test_the_presets_with_the_affine_damping_are_the_kept_studys_picks():
    """params.PRESET_FRAME holds what `scripts/tradeoff.py --presets --damping-frame affine` picked (presets_affine.json),
    and a scene resolved with --damping-frame affine gets it: the balanced compression at 2/s with a fast start of 4
    (platens at 8/s until the fast start ends, as the default balanced 1/s x 8), scaled for a larger specimen by the
    affine exponent: 2 x 5^-0.581 = 0.785/s at n 10000. The accurate preset and NewtonIntegrator's presets are unchanged."""
    import json
    import os

    path = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "tradeoff", "presets_affine.json")
    with open(path) as f:
        kept = json.load(f)
    for test in P.TESTS:
        for name in ("balanced", "fast"):
            assert P.PRESET_FRAME["affine"][name][test] == kept[test][name], (test, name)
    p = P.resolve(test="compression", damping_frame="affine", calibration=P.PROVISIONAL_NAME)
    assert (p.strain_rate, p.fast_start) == (2.0, 4.0) and "(affine damping)" in p.strain_rate_source
    assert P.resolve(test="compression", damping_frame="affine", n=10000).strain_rate == 0.785
    p = P.resolve(test="compression", damping_frame="affine", preset="fast", calibration=P.PROVISIONAL_NAME)
    assert (p.strain_rate, p.fast_start) == (4.0, 2.0)
    assert P.resolve(test="compression", damping_frame="affine", preset="accurate").strain_rate == 0.25
    p = P.resolve(test="compression", calibration=P.PROVISIONAL_NAME)
    assert (p.strain_rate, p.fast_start) == (1.0, 8.0)
    # an explicit rate or fast start wins over the frame's preset
    assert P.resolve(test="compression", damping_frame="affine", strain_rate=0.5).strain_rate == 0.5
    assert P.resolve(test="compression", damping_frame="affine", fast_start=1.0).fast_start == 1.0


def test_the_fast_starts_limit_with_the_affine_damping_lies_between_the_kept_runs():
    """loading.MAX_STRAIN_PER_TRANSIT_FRAME["affine"] lies between the fast starts of presets_affine.json (platens at 8/s,
    every measure within half the balanced tolerance: strength 1 %, E 2.5 %) and the 16/s ones kept from session 17's
    first pass (2/s x 8 and 4/s x 4 at n 2000: E 11.5 % and 7.8 % low in compression), and an asked-for fast start above
    it is refused by name before anything runs, while NewtonIntegrator's own limit lets it through. By hand: the runs'
    transit T is their strain per transit / 16/s (19.3 us); the largest fast start at 2/s is floor(10 x 1.6e-4 / (2 T)) / 10
    = 4.1."""
    import json
    import os

    from yade_concrete import loading, tradeoff as T

    here = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "tradeoff")
    with open(os.path.join(here, "presets_affine.json")) as f:
        kept = json.load(f)
    ok = [r["fast_start"]["strain_per_transit"] for t in P.TESTS for r in kept[t]["rows"]
          if abs(r["fast_start"]["diff_pct"]) <= 1.0 and abs(r["fast_start"].get("E_diff_pct") or 0) <= 2.5]
    bad = []
    for rate, factor in ((2.0, 8.0), (4.0, 4.0)):
        f = T.pf_fields("compression", "affine", rate)
        pairs = []
        for s in (1, 2, 3):
            runs = []
            for fields in (f, T.fs_fields(f, factor, P.FAST_START_UNTIL)):
                with open(os.path.join(here, "runs", T.key("compression", fields, s, "C25") + ".json")) as fh:
                    runs.append(json.load(fh))
            pairs.append((s, *runs))
        row = T.fs_paired("compression", pairs)
        assert row["E_diff_pct"] < -5
        bad.append(row["strain_per_transit"])
    assert len(ok) == 6 and max(ok) <= loading.MAX_STRAIN_PER_TRANSIT_FRAME["affine"] < min(bad)
    assert loading.MAX_STRAIN_PER_TRANSIT_FRAME["absolute"] == loading.MAX_STRAIN_PER_TRANSIT
    p = P.resolve(test="compression", n=2000, strain_rate=2.0, fast_start=8.0, damping_frame="affine", calibration=P.PROVISIONAL_NAME)
    transit = min(bad) / 16.0
    assert transit == pytest.approx(19.3e-6, abs=0.05e-6) and math.floor(10 * 1.6e-4 / (2 * transit)) / 10 == 4.1
    with pytest.raises(P.ParamError, match=r"fast_start \(--fast-start\) 8 at 2/s .* with the affine damping .* use --fast-start 4.1 or less"):
        loading.limit_fast_start(p, transit)
    p.damping_frame = "absolute"
    assert loading.limit_fast_start(p, transit) is None


def test_another_alpha_scales_a_larger_specimens_rate_by_its_own_exponent():
    """Alpha 0.2 with the affine damping has exponents of its own (QS_RATE_EXPONENT_DAMPING, its kept studies, session
    18): the balanced preset's 2/s at n 2000 with this damping (PRESET_FRAME), scaled to n 10000, is 2 x 5^-0.293 =
    1.248 /s (alpha 0.4: 0.785 /s); splitting's 1/s is 5^-0.630 = 0.3625 /s (5^-0.571 = 0.3989 /s until session 33's
    0.125/s at n 20000). An alpha without a study gets its frame's alpha 0.4 exponent, and the rate's source says so:
    NewtonIntegrator's damping at 0.8, 1/s x 5^-0.598 = 0.382 /s; an alpha above every one studied is warned of there,
    since the rate effect grows with alpha (session 17's sweep)."""
    import json
    import os

    from yade_concrete import tradeoff as T

    pin = dict(calibration="provisional")  # the preset's rate: the grades at this damping hold their own (session 23)
    p = P.resolve(test="compression", n=10000, damping_frame="affine", damping=0.2, **pin)
    assert p.damping == 0.2 and p.strain_rate == 1.25
    assert "^-0.293 (affine damping)" in p.strain_rate_source and "measured at" not in p.strain_rate_source
    assert P.resolve(test="brazilian", n=10000, damping_frame="affine", damping=0.2, **pin).strain_rate == 0.363
    # a grade calibrated at this damping scales its own 1/s and 0.5/s: to n 20000, 10^-0.293 = 0.5093 and 0.5 x 10^-0.630
    # = 0.1172. At n 10000 the grades load their calibrations there (sessions 26-28), whose models hold the rates of the
    # rule before session 33: 5^-0.293 = 0.6240 and 0.5 x 5^-0.571 = 0.1995 (the rule now: 0.5 x 5^-0.630 = 0.181)
    for grade in ("C20", "C25"):
        g = dict(grade=grade, damping_frame="affine", damping=0.2)
        assert (P.resolve(test="compression", n=20000, **g).strain_rate, P.resolve(test="brazilian", n=20000, **g).strain_rate) == (0.509, 0.117)
        assert (P.resolve(test="compression", n=10000, **g).strain_rate, P.resolve(test="brazilian", n=10000, **g).strain_rate) == (0.624, 0.199)
    q = P.resolve(test="compression", n=10000, damping=0.8)
    assert q.strain_rate == 0.382 and "^-0.598, measured at damping 0.4" in q.strain_rate_source
    # above every alpha studied in its frame (0.4 here; 0.2 and 0.4 with the affine damping) the rate may be too fast,
    # and the source says so even where the preset's rate is not scaled (n 2000 is the preset's own)
    for kw in (dict(n=10000, damping=0.8), dict(n=2000, damping=0.5), dict(n=2000, damping=0.8, damping_frame="affine")):
        assert "is above every alpha whose rate effect was measured (0.4)" in P.resolve(test="compression", **kw).strain_rate_source
    for kw in (dict(n=2000, damping=0.4), dict(n=2000, damping=0.2), dict(n=10000, damping=0.2, damping_frame="affine")):
        assert "above every alpha" not in P.resolve(test="compression", **kw).strain_rate_source
    assert P.rate_exponent("compression", "affine", 0.4) == (-0.581, 0.4)
    assert P.size_scaled_rate(2.0, 2000, 1000, "compression", "affine", 0.2) == 2.0  # a smaller specimen keeps the rate
    for test in P.TESTS:
        path = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "tradeoff", T.qs_name(test, "affine", 0.2) + ".json")
        with open(path) as f:
            qs = {int(n): v for n, v in json.load(f).items()}
        assert P.QS_RATE_EXPONENT_DAMPING[("affine", 0.2)][test] == pytest.approx(T.qs_rate_exponent(qs, "fit_rate"), abs=5e-4)
