"""The fast start (loading.py): platens fast until damage begins, then a ramp down to the test's rate.

Answers known independently: the rate schedule computed by hand, the platens' speed and the strain per sample from
the kinematics (v = rate L0 / 2 per platen, strain increment = rate dt steps), the bar-wave transit time from
sqrt(E / rho) by hand, and the end of the fast start read off the series' own bond counts."""
import math
import os

import numpy as np
import pytest

from yade_concrete import loading, params as P


def test_rate_schedule_by_hand():
    # before damage: 8 x 0.25/s; halfway down a 1000-step ramp: 0.25 + 7 x 0.25 x 0.5 = 1.125; after it: 0.25
    assert loading.fast_start_rate(0.25, 8, None, 1000) == 2.0
    assert loading.fast_start_rate(0.25, 8, 0, 1000) == 2.0
    assert loading.fast_start_rate(0.25, 8, 500, 1000) == pytest.approx(1.125, rel=1e-15)
    assert loading.fast_start_rate(0.25, 8, 1000, 1000) == 0.25
    assert loading.fast_start_rate(0.25, 8, 5000, 1000) == 0.25
    assert loading.fast_start_rate(0.25, 8, 0, 0) == 0.25  # no ramp: straight down
    for since in (None, 0, 10, 10**6):
        assert loading.fast_start_rate(0.5, 1, since, 100) == 0.5  # factor 1 = a constant rate, exactly


def test_onset_count_and_transit_time_by_hand():
    assert loading.onset_count(26277, 2e-4) == 6  # ceil(5.2554)
    assert loading.onset_count(100, 2e-4) == 1  # at least one bond
    assert loading.onset_count(10000, 1e-3) == 10
    # c = sqrt(26e9 / (2340 x 0.6)) = sqrt(18518518.5) = 4303.315 m/s; 0.1 m / c = 23.2379 us
    assert loading.transit_time(0.1, 26e9, 2340.0, 0.4) == pytest.approx(0.1 / 4303.3148, rel=1e-6)


def test_onset_stress_by_hand():
    # half of C25's lab fc' 29.08 MPa and of its splitting ft 1.20 MPa; no scatter (Weibull modulus 0): damage ends it
    assert loading.anticipated_strength(P.LAB["C25"], "compression") == pytest.approx(29.08e6, rel=1e-15)
    assert loading.anticipated_strength(P.LAB["C25"], "brazilian") == pytest.approx(1.20e6, rel=1e-15)
    assert loading.onset_stress(1.0, 0.5, 29.08e6) == pytest.approx(14.54e6, rel=1e-15)
    assert loading.onset_stress(0.0, 0.5, 29.08e6) is None


@pytest.mark.parametrize("field,value,needle", [
    ("fast_start", 0.5, "fast_start (--fast-start) must be >= 1"),
    ("fast_start", 0.0, "fast_start (--fast-start) must be a finite positive"),
    ("fast_start", float("nan"), "fast_start (--fast-start) must be a finite positive"),
    ("fast_start_until", 0.0, "fast_start_until (--fast-start-until) must be a finite positive"),
    ("fast_start_until", 1.0, "fast_start_until (--fast-start-until) must be in (0, 1)"),
    ("fast_start_ramp", -1.0, "fast_start_ramp (--fast-start-ramp) must be a finite non-negative"),
    ("fast_start_load", 0.0, "fast_start_load (--fast-start-load) must be a finite positive"),
    ("fast_start_load", 1.0, "fast_start_load (--fast-start-load) must be in (0, 1)"),
])
def test_bad_fast_start_named(field, value, needle):
    with pytest.raises(P.ParamError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        P.resolve(test="compression", n=400, calibration="provisional", **{field: value})


@pytest.fixture(scope="module")
def runs(private_packing_cache):
    import yade_concrete
    from yade import O

    out = {}
    for name, fs in (("fast", 4.0), ("constant", 1.0)):
        t = yade_concrete.compression(grade="C25", n=400, seed=3, strain_rate=1.0, fast_start=fs, progress=False, verbose=False,
                                      calibration="provisional")
        speed0 = abs(O.bodies[t.platens[0]].state.vel[t.axis])
        res = yade_concrete.run(t)
        out[name] = dict(res=res, series={k: np.array(v, float) for k, v in t.series.items()}, L0=t.L0, dt=O.dt, speed0=speed0,
                         bonds=len(t.pairs), ramp_steps=t.ramp_steps, every=t.p.sample_every, p=t.p)
        O.reset()
    return out


def test_platens_fast_then_at_the_rate(runs):
    d = runs["fast"]
    s, res, rate = d["series"], d["res"], 1.0
    assert d["speed0"] == pytest.approx(0.5 * 4.0 * rate * d["L0"], rel=1e-12)  # each platen: rate x L0 / 2
    # a row's strain_rate is the platens' rate over the sample period it ends
    onset = loading.onset_count(d["bonds"], d["p"].fast_start_until)  # the preset's end (params.FAST_START_UNTIL)
    k = int(np.argmax(s["broken_total"] >= onset))  # the sample at which damage began
    assert k > 3 and (s["strain_rate"][:k + 1] == 4.0 * rate).all() and s["strain_rate"][k + 1] < 4.0 * rate
    assert res["fast_start_end_strain"] == s["strain"][k] and res["fast_start_end_step"] == int(s["step"][k])
    # the sampler runs 4x as often while the platens are 4x faster: 25 steps apart, then 100
    dstep, dstrain = np.diff(s["step"]), np.diff(s["strain"])
    assert (dstep[1:k] == 25).all()
    # strain per sample from the kinematics: the platens close at 4 x rate x L0 over 25 steps of dt, the same strain
    # as 100 steps at the rate
    assert dstrain[1:k] == pytest.approx(4.0 * rate * d["dt"] * 25, rel=1e-6)
    assert 4.0 * rate * d["dt"] * 25 == pytest.approx(rate * d["dt"] * d["every"], rel=1e-15)
    # the ramp: 2 bar-wave transits of L0 at sqrt(young / (density (1 - porosity))), by hand
    c = math.sqrt(d["p"].young / (d["p"].density * (1 - res["porosity"])))
    assert d["ramp_steps"] == round(2 * d["L0"] / c / d["dt"])
    # the ramp: the rate falls monotonically from 4x to 1x, within ramp_steps (+ one sample period) of the onset
    after = s["step"] >= s["step"][k] + d["ramp_steps"] + d["every"]
    j = int(np.argmax(after))
    assert after.any() and j < len(dstrain) - 1, "the run goes on past the ramp"
    ramp = s["strain_rate"][k + 1:j]
    assert (np.diff(ramp) <= 0).all() and (ramp > rate).any() and (ramp >= rate).all()
    assert (s["strain_rate"][j:] == rate).all() and (dstep[j:] == d["every"]).all()
    assert dstrain[j + 1:] == pytest.approx(rate * d["dt"] * d["every"], rel=1e-6)
    assert res["i_peak"] > j, "the peak is reached at the test's own rate"


def test_fast_start_keeps_the_peak_and_saves_steps(runs):
    """Same specimen and rate: a 4x fast start until the first bond breaks ends well before the peak, so fc' and E
    stay within the run-to-run scatter of a 400-sphere specimen: this pair gave fc' +1.4 % (-j1), -2.2 % and +5.2 % (CI
    runs on two threads, which sum the forces in another order each run, session 34), E -0.6 %, 41 % fewer steps. The
    accuracy itself is measured paired over seeds at 2,000-20,000 spheres (bench/README.md, session 14); this test
    catches a broken fast start (E -44 % when the platens outrun the specimen), so fc' is held to 10 %, about twice
    the scatter seen, and E, which does not scatter so, to 3 %."""
    f, c = runs["fast"]["res"], runs["constant"]["res"]
    assert f["fc_MPa"] == pytest.approx(c["fc_MPa"], rel=0.10)
    assert f["E_GPa"] == pytest.approx(c["E_GPa"], rel=0.03)
    assert f["steps"] < 0.9 * c["steps"]
    assert "fast_start" not in c and np.all(runs["constant"]["series"]["strain_rate"] == 1.0)


def _rec(test, fields, seed, **kw):
    return dict(test=test, fields=dict(fields), seed=seed, **kw)


def test_fast_start_study_pairs_seeds_and_choice_by_hand():
    from yade_concrete import tradeoff as T

    bal = T.fs_points("compression")["balanced"][0]
    assert bal == {"n": 2000, "dt_safety": 0.8, "strain_rate": 1.0, "damping": 0.4}  # the constant-rate fields of the preset
    recs = [_rec("compression", bal, 1, fc_MPa=30.0, E_GPa=25.0, steps=6000, wall_s=10.0),
            _rec("compression", bal, 2, fc_MPa=31.0, E_GPa=25.0, steps=6200, wall_s=12.0),
            _rec("compression", bal, 3, fc_MPa=99.0, E_GPa=99.0, steps=1, wall_s=1.0),  # no fast-start partner: left out
            _rec("compression", dict(bal, fast_start=8.0), 1, fc_MPa=30.15, E_GPa=25.5, steps=3000, wall_s=5.0,
                 fast_start_end_strain=0.001, eps_peak=0.0016),
            _rec("compression", dict(bal, fast_start=8.0), 2, fc_MPa=31.15, E_GPa=25.5, steps=3100, wall_s=6.0,
                 fast_start_end_strain=0.001, eps_peak=0.0016)]
    (r,) = T.fast_start_study(recs, "compression")
    assert r["label"] == "balanced" and r["fast_start"] == 8.0 and r["seeds"] == [1, 2]
    assert r["constant"] == pytest.approx(30.5) and r["fast"] == pytest.approx(30.65)
    assert r["diff_pct"] == pytest.approx(100 * 0.15 / 30.5)  # +0.4918 %
    assert r["E_diff_pct"] == pytest.approx(2.0)
    assert r["steps_saved_pct"] == pytest.approx(100 * (1 - 3050 / 6100))  # 50 %
    assert r["end_pct"] == pytest.approx(62.5)
    rows = [dict(r, test="compression")]
    assert T.fs_choice(rows, 2.0) == 8.0  # +0.49 % <= 1 %, E +2 % <= 2.5 %
    assert T.fs_choice(rows, 0.5) == 1.0  # +0.49 % > 0.25 %: no fast start
    # a factor must have been run at every point of the study: 8 was not run at the second point
    rows.append(dict(r, test="brazilian", label="n4000", fast_start=4.0, diff_pct=0.1, E_diff_pct=None))
    assert T.fs_choice(rows, 2.0) == 1.0
    # a later end (fs_until_choice): run at 8 at every point of its test, each within 1 % / 2.5 %; fs_choice ignores it
    r = dict(r, test="compression")
    assert r["until"] == 2e-4
    late = dict(r, until=2e-3, diff_pct=0.9, E_diff_pct=-2.0)
    assert T.fs_until_choice([r, late], "compression", 2.0) == 2e-3
    assert T.fs_until_choice([r, dict(late, diff_pct=1.1)], "compression", 2.0) == 2e-4  # 1.1 % > 1 %
    assert T.fs_until_choice([r, dict(r, label="n4000"), late], "compression", 2.0) == 2e-4  # not run at n4000
    assert T.fs_choice([r, dict(late, diff_pct=5.0)], 2.0) == 8.0


def test_too_fast_a_fast_start_is_refused_by_name(tmp_path, capsys, private_packing_cache):
    """8/s x 16 at n 400: 128/s over a wave transit of ~12 us is ~1.5e-3 of strain, 5x the limit: an error that names
    the option and the largest factor allowed, before anything runs or is written."""
    from yade_concrete import cli

    out = str(tmp_path / "run")
    with pytest.raises(SystemExit) as e:
        cli.main("compression", ["--calibration", "provisional", "--n", "400", "--strain-rate", "8", "--fast-start", "16", "--out", out, "--no-plots"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "fast_start (--fast-start) 16 at 8/s" in err and "per wave transit" in err and "use --fast-start" in err
    assert not os.path.exists(out)


def test_a_presets_fast_start_is_capped_to_the_specimen(monkeypatch, private_packing_cache):
    import yade_concrete
    from yade import O

    monkeypatch.setitem(P.PRESETS["balanced"]["compression"], "fast_start", 16.0)
    t = yade_concrete.compression(grade="C25", n=400, seed=3, strain_rate=8.0, progress=False, verbose=False, calibration="provisional")
    p = t.p
    T = t.L0 / math.sqrt(p.young / (p.density * (1 - float(t.pk["porosity"]))))  # the bar-wave transit, by hand
    assert t.transit == pytest.approx(T, rel=1e-12)
    cap = p.fast_start
    assert 1 < cap < 16 and round(10 * cap) == 10 * cap  # one decimal
    assert 8.0 * cap * T <= loading.MAX_STRAIN_PER_TRANSIT < 8.0 * (cap + 0.1) * T
    assert "balanced preset" in p.fast_start_source and "capped from 16" in p.fast_start_source
    assert abs(O.bodies[t.platens[0]].state.vel[t.axis]) == pytest.approx(0.5 * 8.0 * cap * t.L0, rel=1e-12)


def test_the_presets_fast_start_and_its_limit_match_the_kept_study():
    """params.FAST_START is tradeoff.fs_choice of the kept study (bench/tradeoff/fast_start.json) at the balanced
    preset's 2 %; loading.MAX_STRAIN_PER_TRANSIT lies between the fastest start that kept every measure within half
    that tolerance and the slowest one that did not."""
    import json

    from yade_concrete import tradeoff as T

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "bench", "tradeoff", "fast_start.json")
    with open(path) as f:
        rows = json.load(f)
    assert T.fs_choice(rows, 2.0) == P.FAST_START == 8.0
    for name in ("fast", "balanced", "accurate", "lab"):
        for test in P.TESTS:
            assert P.PRESETS[name][test]["fast_start"] == P.FAST_START
            assert P.PRESETS[name][test]["fast_start_until"] == P.FAST_START_UNTIL == T.fs_until_choice(rows, test, 2.0) == 2e-3
    rows = [r for r in rows if r.get("until", 2e-4) == 2e-4]  # the limit: from the factors at the default end
    ok = [r["strain_per_transit"] for r in rows if abs(r["diff_pct"]) <= 1.0 and abs(r.get("E_diff_pct") or 0) <= 2.5]
    bad = [r["strain_per_transit"] for r in rows if not (abs(r["diff_pct"]) <= 1.0 and abs(r.get("E_diff_pct") or 0) <= 2.5)]
    assert bad and max(ok) <= loading.MAX_STRAIN_PER_TRANSIT < min(bad)


def test_a_calibrated_grade_starts_fast_only_where_measured():
    cal = os.path.join(P.calibration_dir(), "C25.json")
    if not os.path.isfile(cal):
        pytest.skip("no calibration/C25.json")
    assert P.CALIBRATED_FAST_START_TESTS == ()  # session 24: at 0.5/s the splitting test's fast start took 1.8 % off C25's ft
    p = P.resolve(test="compression", grade="C25")
    assert p.calibrated and p.fast_start == 1.0 and p.fast_start_source is None
    assert P.resolve(test="compression", grade="C25", fast_start=8.0).fast_start == 8.0
    b = P.resolve(test="brazilian", grade="C25")
    assert b.calibrated and b.weibull_modulus > 0 and b.fast_start == 1.0 and b.fast_start_source is None
    assert P.resolve(test="brazilian", grade="C25", fast_start=8.0).fast_start == 8.0
    q = P.resolve(test="compression", grade="C25", calibration="provisional")
    assert q.fast_start == P.FAST_START and q.fast_start_source == "the balanced preset"
    assert P.resolve(test="compression", grade="C25", calibration="provisional", preset="accurate").fast_start_source == "the accurate preset"


def test_scattered_bonds_end_the_fast_start_at_a_stress(private_packing_cache):
    """Weibull-scattered bonds (the calibrated C25, modulus 1) break from the first steps, so the damage rule would end
    a fast start within the first samples; the stress rule ends it at the first sample whose stress reaches
    fast_start_load x the grade's lab fc' (0.3 x 29.08 = 8.724 MPa), read off the series itself."""
    import yade_concrete
    from yade import O

    if not os.path.isfile(os.path.join(P.calibration_dir(), "C25.json")):
        pytest.skip("no calibration/C25.json")
    t = yade_concrete.compression(grade="C25", n=400, seed=3, fast_start=4.0, fast_start_load=0.3, progress=False, verbose=False)
    assert t.p.calibrated and t.p.weibull_modulus > 0
    res = yade_concrete.run(t)
    s = {k: np.array(v, float) for k, v in t.series.items()}
    bonds, until = len(t.pairs), t.p.fast_start_until
    O.reset()
    assert res["fast_start_load"] == 0.3 and res["fast_start_stress_MPa"] == pytest.approx(8.724, rel=1e-12)
    assert "fast_start_until" not in res
    k = int(np.argmax(s["stress"] >= 8.724e6))
    assert k > 0 and s["stress"][k] >= 8.724e6 > s["stress"][:k].max()
    assert (s["strain_rate"][:k + 1] == 4.0 * t.p.strain_rate).all() and s["strain_rate"][k + 1] < 4.0 * t.p.strain_rate
    assert res["fast_start_end_strain"] == s["strain"][k] and res["fast_start_end_step"] == int(s["step"][k])
    # the damage rule would have ended it at least 3 samples earlier: bonds broke long before
    j = int(np.argmax(s["broken_total"] >= loading.onset_count(bonds, until)))
    assert s["broken_total"][j] >= loading.onset_count(bonds, until) and j + 3 <= k
    assert res["i_peak"] > k


def test_calibrated_fast_start_study_pairs_seeds_by_hand():
    """fs_grade_row: per-seed pairs, their mean change and its standard error, by hand; fs_grade_choice keeps a test
    only where every grade stayed within half the tolerance."""
    from yade_concrete import tradeoff as T

    c = [dict(ft_MPa=1.0, steps=3000), dict(ft_MPa=1.2, steps=2800), dict(ft_MPa=1.1, steps=3200)]
    f = [dict(ft_MPa=1.01, steps=1500, fast_start_end_strain=3e-4, eps_peak=6e-4), dict(ft_MPa=1.2, steps=1400, fast_start_end_strain=3e-4, eps_peak=5e-4),
         dict(ft_MPa=1.089, steps=1600, fast_start_end_strain=3e-4, eps_peak=6e-4)]
    pairs = [(31, c[0], f[0]), (32, c[1], f[1]), (33, c[2], f[2]), (34, c[0], None)]  # seed 34 has no fast run: left out
    r = T.fs_grade_row("C20", "brazilian", pairs)
    assert r["seeds"] == [31, 32, 33] and r["fast_start"] == P.FAST_START and r["load"] == 0.5
    assert r["constant"] == pytest.approx(1.1) and r["fast"] == pytest.approx(3.299 / 3)
    assert r["diff_pct"] == pytest.approx(100 * (3.299 / 3.3 - 1))  # -0.0303 %
    # per seed: +1 %, 0 %, -1 %: mean 0, sample stdev 1, standard error 1 / sqrt(3)
    assert r["paired_pct"] == pytest.approx(0.0, abs=1e-12) and r["paired_se_pct"] == pytest.approx(1 / math.sqrt(3))
    assert r["steps_saved_pct"] == pytest.approx(50.0) and r["end_pct"] == pytest.approx(100 * (0.5 + 0.6 + 0.5) / 3)
    assert r["E_diff_pct"] is None
    rows = [r, dict(r, grade="C25", paired_pct=0.9, diff_pct=-0.2)]
    assert T.fs_grade_choice(rows, 2.0) == ["brazilian"]  # 0.9 % <= 1 %
    assert T.fs_grade_choice(rows + [dict(r, grade="C30", paired_pct=-1.2)], 2.0) == []  # C30 -1.2 % > 1 %
    assert T.fs_grade_choice(rows + [dict(r, grade="C30", fast_start=4.0)], 2.0) == []  # 8 was not run at C30
    assert T.fs_grade_choice(rows + [dict(r, test="compression", E_diff_pct=3.0)], 2.0) == ["brazilian"]  # E +3 % > 2.5 %


def test_calibrated_fast_start_tests_match_the_kept_study():
    """params.CALIBRATED_FAST_START_TESTS is tradeoff.fs_grade_choice of the kept studies (params.FS_GRADE_STUDIES: each
    test's rows from the newest study that ran it; session 24's grades in splitting, session 15's in compression) at the
    balanced preset's 2 %, over all three grades and both tests."""
    import json

    from yade_concrete import tradeoff as T

    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    rows = []
    for study in P.FS_GRADE_STUDIES:
        with open(os.path.join(repo, study)) as f:
            kept = json.load(f)
        done = {r["test"] for r in rows}
        rows += [r for r in kept if r["test"] not in done]
    assert {r["test"] for r in json.load(open(os.path.join(repo, P.FS_GRADE_STUDIES[0])))} == {"brazilian"}
    assert {(r["grade"], r["test"]) for r in rows if r["fast_start"] == P.FAST_START and r["load"] == 0.5} == \
        {(g, t) for g in P.GRADES for t in P.TESTS}
    assert all(len(r["seeds"]) >= 10 for r in rows)
    assert tuple(T.fs_grade_choice(rows, 2.0)) == P.CALIBRATED_FAST_START_TESTS


def test_a_peak_inside_the_fast_start_is_named(private_packing_cache):
    """Scattered bonds weaker than the grade's lab strength: the stress never reaches half of it (14.54 MPa), so the
    whole test ran fast. The summary says so, and how to run it right; loading.peak_while_fast by hand."""
    import yade_concrete
    from yade import O

    assert loading.peak_while_fast(None, 500) and loading.peak_while_fast(600, 500) and not loading.peak_while_fast(400, 500)
    assert not loading.peak_while_fast(None, None)
    t = yade_concrete.compression(grade="C25", n=400, seed=3, calibration="provisional", weibull_modulus=1.0, tensile_strength=3e6,
                                  cohesion=3e6, fast_start=4.0, progress=False, verbose=False)
    res = yade_concrete.run(t)
    O.reset()
    assert res["fc_MPa"] < 14.54 and res["fast_start_end_step"] is None
    w = res["fast_start_warning"]
    assert "never reached 14.5 MPa (--fast-start-load)" in w and "4x faster" in w and "--fast-start 1" in w
