"""ConcreteRunningDamping (Params.damping_frame "running"): Cundall's damping, eq. (9), of each body's velocity
fluctuation about its own exponential running mean, against hand-computed one-step velocities; and how the scenes
wire it.

One free sphere of mass m, a constant force F along z (O.forces.setPermF), dt = DT, no gravity. Eq. (9) in
NewtonIntegrator's second-order form changes the force to (1 - alpha) F where F pushes along the velocity it acts on
(here v - vbar, plus the half step dt F / 2m) and (1 + alpha) F where it pushes against it. The running mean moves by
w = 1 - exp(-dt / tau) of the fluctuation every step; a body first seen starts from its velocity."""
import math

import pytest
from yade import O, Vector3, utils
from yade.wrapper import ConcreteRunningDamping, ForceResetter, FrictMat, NewtonIntegrator

from yade_concrete import params as P
from test_damping import stopped_with  # runs 3 steps: the engine must stop the run at its first one with the message

RADIUS, RHO = 0.01, 2340.0
ALPHA, F, DT, TAU = 0.4, 2.0, 1e-6, 1e-4
V = 0.3  # a steady speed along z, far above what F changes in a step (dt F / m ~ 5e-5 m/s)


def mass():
    return 4 / 3 * math.pi * RADIUS**3 * RHO


def one_body(vel, force=(0, 0, F), engine=True, energy=False):
    mat = O.materials.append(FrictMat(density=RHO))
    b = O.bodies.append(utils.sphere((0, 0, 0), RADIUS, material=mat))
    O.bodies[b].state.vel = vel
    O.forces.setPermF(b, force)
    O.engines = [ForceResetter()] + ([ConcreteRunningDamping(damping=ALPHA, timeScale=TAU, label="runningDamping")] if engine else []) + [
        NewtonIntegrator(damping=0.0 if engine else ALPHA, gravity=(0, 0, 0))]
    O.dt = DT
    O.trackEnergy = energy
    return b


def test_a_steady_motion_is_not_damped_against_by_hand():
    """A body moving steadily at V along +z, braked by F along -z. NewtonIntegrator's damping of the absolute
    velocity sees F against the motion and brakes harder, (1 + alpha) F; the running mean has followed V (the body
    started from it), so the fluctuation is 0 and only the half step's dt F / 2m, along F, sets the sign:
    (1 - alpha) F, as for a body at rest. Step by hand: dv = -(1 - alpha) F / m dt."""
    b = one_body((0, 0, V), force=(0, 0, -F))
    O.step()
    assert O.bodies[b].state.vel[2] - V == pytest.approx(-(1 - ALPHA) * F / mass() * DT, rel=1e-9)
    O.reset()
    b = one_body((0, 0, V), force=(0, 0, -F), engine=False)
    O.step()
    assert O.bodies[b].state.vel[2] - V == pytest.approx(-(1 + ALPHA) * F / mass() * DT, rel=1e-9)


def test_a_vibration_about_the_mean_is_damped_by_hand():
    """The body at rest for one step (its mean starts at 0, and moves by w of the step's dv), then given +c or -c
    along z by hand: the fluctuation's sign against F along +z gives (1 - alpha) F for +c, (1 + alpha) F for -c; the
    mean moves to vbar + w (v - vbar) with v the velocity the engine saw."""
    m, w = mass(), -math.expm1(-DT / TAU)
    c = 0.01
    for sign in (1, -1):
        O.reset()
        b = one_body((0, 0, 0))
        O.step()
        dv1 = (1 - ALPHA) * F / m * DT  # at rest: the half step along F sets the sign
        assert O.bodies[b].state.vel[2] == pytest.approx(dv1, rel=1e-9)
        d = O.engines[1]
        assert d.meanVel[b][2] == 0.0  # first seen at rest, and its fluctuation that step was 0
        O.bodies[b].state.vel = (0, 0, sign * c)
        O.step()
        assert O.bodies[b].state.vel[2] - sign * c == pytest.approx((1 - ALPHA * sign) * F / m * DT, rel=1e-9)
        assert d.meanVel[b][2] == pytest.approx(w * sign * c, rel=1e-9)


def test_the_mean_follows_a_new_velocity_over_tau_by_hand():
    """No force: the body keeps v = V after its mean started at 0, so after k steps vbar = V (1 - exp(-k dt / tau))."""
    b = one_body((0, 0, 0), force=(0, 0, 0))
    O.step()
    O.bodies[b].state.vel = (0, 0, V)
    k = 150  # 1.5 tau
    O.run(k, True)
    assert O.engines[1].meanVel[b][2] == pytest.approx(V * (1 - math.exp(-k * DT / TAU)), rel=1e-9)


def test_dissipated_energy_by_hand():
    """O.energy['nonviscDamp'] of one step: alpha |f| |v - vbar| dt. Started at V, then given V + c by hand: |F| c alpha dt."""
    c = 0.02
    b = one_body((0, 0, V), energy=True)
    O.step()
    assert O.energy["nonviscDamp"] == 0.0  # no fluctuation
    vbar = O.engines[1].meanVel[b][2]
    O.bodies[b].state.vel = (0, 0, vbar + c)
    O.step()
    assert O.energy["nonviscDamp"] == pytest.approx(F * c * ALPHA * DT, rel=1e-9)


def test_both_dampings_at_once_stop_the_run_with_a_message(capfd):
    one_body((0, 0, V))
    O.engines[-1].damping = 0.4
    stopped_with(capfd, "ConcreteRunningDamping: NewtonIntegrator.damping is 0.4, so every body would be damped twice")


@pytest.mark.parametrize("tau", [0.0, -1e-4, float("nan"), float("inf")])
def test_a_bad_time_scale_is_named(capfd, tau):
    one_body((0, 0, V))
    O.engines[1].timeScale = tau
    stopped_with(capfd, f"ConcreteRunningDamping.timeScale = {tau:g} is invalid: it must be finite and > 0")


def test_params_name_a_bad_time_scale():
    for bad in (0, -2.0, float("nan"), "ten"):
        with pytest.raises(P.ParamError, match=r"damping_transits \(--damping-transits\) must be a finite number > 0"):
            P.resolve(test="brazilian", damping_frame="running", damping_transits=bad)


def test_the_means_are_saved_with_the_scene():
    b = one_body((0, 0, V))
    O.run(5, True)
    before = Vector3(O.engines[1].meanVel[b])
    O.saveTmp("running")
    O.loadTmp("running")
    assert O.engines[1].meanVel[b] == before and O.engines[1].timeScale == TAU


def test_the_scene_damps_the_fluctuation_over_its_transits():
    """The splitting scene with damping_frame "running": ConcreteRunningDamping right before NewtonIntegrator (whose own
    damping is 0), its time scale damping_transits bar-wave transits of the loaded length, by hand L0 / sqrt(E / (rho
    (1 - porosity)))."""
    from yade_concrete import scene

    t = scene.build(test="brazilian", n=300, seed=1, calibration=P.PROVISIONAL_NAME, damping_frame="running", damping_transits=4.0,
                    verbose=False)
    names = [type(e).__name__ for e in O.engines]
    k = names.index("NewtonIntegrator")
    assert names[k - 1] == "ConcreteRunningDamping" and O.engines[k].damping == 0 and O.engines[k - 1].damping == t.p.damping
    transit = t.L0 / math.sqrt(t.p.young / (t.p.density * (1 - float(t.pk["porosity"]))))
    assert O.engines[k - 1].timeScale == pytest.approx(4.0 * transit, rel=1e-12)
    O.run(100, True)
    assert len(O.engines[k - 1].meanVel) == len(O.bodies)


def test_the_running_study_keeps_its_time_scale_in_its_runs_and_files():
    """scripts/tradeoff.py --quasi-static --damping-frame running [--damping-transits T]: every run's fields carry the
    time scale (Params' by default), a study at another T reads only its own runs and writes _transitsT, and its grid
    goes up to 16/s. By hand: n 4000 at 28.0 / 28.1 / 28.3 / 28.4 / 28.5 / 29.0 / 30.0 MPa at 0.25-16/s: +1.8 % at 4/s,
    +3.6 % at 8/s, so q = 4/s."""
    from yade_concrete import tradeoff as T

    assert T.qs_base("running", 0.2) == dict(T.BASE, damping=0.2, damping_frame="running", damping_transits=P.Params.damping_transits)
    assert T.qs_base("running", 0.2, 3)["damping_transits"] == 3.0 and "damping_transits" not in T.qs_base("affine", 0.2, 3)
    assert T.qs_name("brazilian", "running", 0.2) == T.qs_name("brazilian", "running", 0.2, P.Params.damping_transits) == "quasi_static_brazilian_running_damping0.2"
    assert T.qs_name("compression", "running", 0.2, 3) == "quasi_static_running_damping0.2_transits3"
    assert T.qs_rates(20000, "running", 0.2) == [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0]

    def rec(rate, fc, transits):
        return {"test": "compression", "fields": dict(T.qs_base("running", 0.2, transits), n=4000, strain_rate=rate), "seed": 1, "fc_MPa": fc,
                "steps": 1000 / rate, "wall_s": 1.0 / rate}

    recs = [rec(r, fc, 3) for r, fc in zip((0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0), (28.0, 28.1, 28.3, 28.4, 28.5, 29.0, 30.0))]
    recs += [rec(r, 99.0, None) for r in (0.25, 0.5, 1.0)]
    qs = T.quasi_static(recs, frame="running", damping=0.2, transits=3)
    assert qs[4000]["rate"] == 4.0 and qs[4000]["rates"][8.0]["diff_pct"] == pytest.approx(100 * (29.0 / 28.0 - 1))
    assert T.quasi_static(recs, frame="running", damping=0.2)[4000]["rates"][0.25]["fc_MPa"] == 99.0  # the default T reads its own


def test_a_larger_specimen_gets_the_running_frames_own_rate_rule():
    """The running frame has no presets of its own: NewtonIntegrator's balanced 1/s at n 2000, scaled to n 10000 by its
    alpha 0.2 study's exponents, 5^-0.588 = 0.388 /s in compression and 5^-0.590 = 0.387 /s in splitting; at alpha 0.4
    (not studied) by the steeper of the other two frames' exponents, 5^-0.640 = 0.357 /s in splitting. The exponents are
    those of the kept studies' fits (bench/tradeoff/quasi_static[_brazilian]_running_damping0.2.json)."""
    import json
    import os

    from yade_concrete import tradeoff as T

    pin = dict(calibration=P.PROVISIONAL_NAME, n=10000, damping_frame="running")
    assert P.resolve(test="compression", damping=0.2, **pin).strain_rate == 0.388
    assert P.resolve(test="brazilian", damping=0.2, **pin).strain_rate == 0.387
    p = P.resolve(test="brazilian", **pin)
    assert p.strain_rate == 0.357 and "^-0.64 (running damping)" in p.strain_rate_source
    for test in P.TESTS:
        path = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "tradeoff", T.qs_name(test, "running", 0.2) + ".json")
        with open(path) as f:
            qs = {int(n): v for n, v in json.load(f).items()}
        assert P.QS_RATE_EXPONENT_DAMPING[("running", 0.2)][test] == pytest.approx(T.qs_rate_exponent(qs, "fit_rate"), abs=5e-4)
