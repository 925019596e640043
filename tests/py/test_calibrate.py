"""Calibration by scaling (issue 6): the closed-form steps, checked against hand-computed values."""
import pytest

from yade_concrete import calibrate as C
from yade_concrete import params as P


def test_scaling_hits_both_targets_when_the_ratio_is_right():
    # a reference run at young0 30 GPa, T0 10 MPa measured E 29.4 GPa, fc' 48 MPa, ft 2 MPa (fc'/ft = 24).
    # Target E 25.3, fc' 29.08, ft 29.08/24: young = 30 * 25.3 / 29.4 = 25.8163 GPa; T = 10 * 29.08/48 = 6.0583 MPa
    young, T = C.scale_material(30e9, 10e6, 29.4, 48.0, 2.0, 25.3, 29.08, 29.08 / 24)
    assert young == pytest.approx(25.816326530612e9, rel=1e-12)
    assert T == pytest.approx(6.058333333333e6, rel=1e-12)


def test_scaling_splits_the_error_when_the_ratio_is_wrong():
    # fc'/ft of the model 8 (a = 4.8, b = 0.6 per MPa of T), targets fc' 29.08, ft 1.2 (ratio 24.2).
    # T = (a/fc + b/ft) / (a^2/fc^2 + b^2/ft^2) = (0.165062 + 0.5) / (0.027245 + 0.25) = 2.398820 MPa (by hand),
    # fc' = 11.51 MPa (-60 %), ft = 1.439 MPa (+20 %): no T matches both, least squares of relative errors
    _, T = C.scale_material(30e9, 10e6, 30.0, 48.0, 6.0, 30.0, 29.08, 1.2)
    assert T == pytest.approx(2.398820e6, rel=1e-6)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_scaling_refuses_bad_measures(bad):
    with pytest.raises(ValueError, match="positive"):
        C.scale_material(30e9, 10e6, bad, 48.0, 2.0, 25.3, 29.08, 1.2)


def test_default_resolution_is_the_balanced_preset():
    from yade_concrete import params as P

    assert C.Setup().n == P.PRESETS["balanced"]["compression"]["n"]


def test_a_calibration_folder_supplies_the_grade(tmp_path):
    """--calibration FOLDER: FOLDER/<grade>.json gives the material, the law options and the default n; an explicit
    option still wins; a missing folder or grade file is an error that names --calibration."""
    import json

    import pytest

    from yade_concrete import params as P

    cal = {"material": {"young": 26.5e9, "tensile_strength": 3.6e6, "cohesion": 3.6e6, "poisson": 0.2},
           "model": {"confinement_factor": 1.05, "confinement_signed": True, "weibull_modulus": 1.0}, "resolution": {"n": 2000}}
    (tmp_path / "C25.json").write_text(json.dumps(cal))
    p = P.resolve(test="compression", grade="C25", calibration=str(tmp_path))
    assert p.calibrated and p.young == 26.5e9 and p.tensile_strength == 3.6e6 and p.cohesion == 3.6e6
    assert (p.confinement_factor, p.confinement_signed, p.weibull_modulus, p.n) == (1.05, True, 1.0, 2000)
    q = P.resolve(test="compression", grade="C25", calibration=str(tmp_path), n=800, young=30e9)
    assert q.n == 800 and q.young == 30e9 and q.confinement_factor == 1.05
    for bad, what in ((str(tmp_path / "nowhere"), "not a folder"), (str(tmp_path), "no C20.json")):
        with pytest.raises(P.ParamError, match=what) as e:
            P.resolve(test="compression", grade="C20" if what.startswith("no") else "C25", calibration=bad)
        assert "--calibration" in str(e.value)


@pytest.mark.parametrize("grade", ["C20", "C25", "C30"])
def test_the_grades_load_their_calibration_and_provisional_pins_the_paper_law(grade):
    """--grade G alone takes calibration/G.json (its material and law options); the file's targets are the lab
    table (params.LAB, the paper's Table 2) and ACI 318's E = 4700 sqrt(fc') MPa; calibration="provisional"
    (--calibration provisional) gives the paper's law with the stated provisional set."""
    import json
    import math
    import os

    from yade_concrete import params as P

    with open(os.path.join(C.CAL_DIR, f"{grade}.json")) as f:
        cal = json.load(f)
    assert cal["target"]["fc_MPa"] == P.LAB[grade]["fc_MPa"] and cal["target"]["ft_MPa"] == P.LAB[grade]["ft_MPa"]
    assert cal["target"]["E_GPa"] == pytest.approx(4.7 * math.sqrt(P.LAB[grade]["fc_MPa"]), rel=1e-12)
    for test in ("compression", "brazilian"):
        p = P.resolve(test=test, grade=grade)
        assert p.calibrated and p.n == cal["resolution"]["n"]
        assert (p.young, p.tensile_strength, p.cohesion) == tuple(cal["material"][k] for k in ("young", "tensile_strength", "cohesion"))
        # the compression test takes the whole model; the splitting test all but the compression-only options
        # (end caps: its specimen has bearing strips, no cut ends), which stay at their defaults there; a test's own
        # fields (its rate, held under its name) go to that test
        given = P.for_test(cal["model"], test)
        assert {k: getattr(p, k) for k in given} == given
        assert all(getattr(p, k) == getattr(P.Params(), k) for k in set(cal["model"]) - set(given) - set(P.TESTS))
    q = P.resolve(test="brazilian", grade=grade, calibration="provisional")
    assert not q.calibrated and P.law_options_on(q) == {}
    assert (q.young, q.tensile_strength) == (P.PROVISIONAL[grade]["young"], P.PROVISIONAL[grade]["tensile_strength"])


def test_validation_on_the_calibration_seeds_reuses_the_calibration_runs(monkeypatch):
    """validate() keys its runs exactly as the calibration did: on the calibration's own seeds it finds every run in
    calibration/runs/ (no simulation: building a scene fails here) and gives back the recorded means."""
    import json
    import os

    from yade_concrete import scene

    def no_run(*a, **k):
        raise AssertionError("validate() started a simulation: its run keys differ from the calibration's")

    monkeypatch.setattr(scene, "build", no_run)
    with open(os.path.join(C.CAL_DIR, "C25.json")) as f:
        r = json.load(f)
    v = C.validate(r, r["resolution"]["seeds"])
    for k in ("fc", "ft", "E"):
        assert v["per_seed"][k] == r["per_seed"][k]
        assert v["error_pct"][k] == pytest.approx(r["error_pct"][k], rel=1e-12)


def test_calibrate_recovers_an_exactly_scaling_model(monkeypatch, tmp_path):
    """A stand-in for the simulations with the model's exact scaling: fc' = 10 x T, ft = T, E = 0.9 young (x the
    shape). For C25 (fc' 29.08, ft 1.20, E 4.7 sqrt(29.08) GPa) the answer is known by hand: x = 29.08 / (10 * 1.20)
    = 2.4233, T = 1.20 MPa, young = E / 0.9. brentq stops within 1 % of the bracket, so the strengths come within
    that; E is exact. Every distinct run is counted once, with its wall time."""
    import math

    calls = []

    def fake_run_one(fields, runs_dir):
        calls.append(C.run_key(fields))
        x, T, young = fields["confinement_factor"], fields["tensile_strength"], fields["young"]
        return {"fc_MPa": 10 * x * T / 1e6, "ft_MPa": T / 1e6, "E_GPa": 0.9 * young / 1e9, "wall_s": 2.0}

    monkeypatch.setattr(C, "run_one", fake_run_one)
    s = C.Setup(seeds=(1, 2), shape="confinement_factor", bracket=(1.0, 4.0), young0=30e9, tensile0=10e6, runs_dir=str(tmp_path))
    r = C.calibrate("C25", s)
    E_t = 4.7 * math.sqrt(29.08)
    assert r["model"]["confinement_factor"] == pytest.approx(29.08 / 12.0, abs=0.03)
    assert r["material"]["young"] == pytest.approx(E_t / 0.9 * 1e9, rel=1e-12)
    assert r["material"]["tensile_strength"] == pytest.approx(1.2e6, rel=0.01)
    assert abs(r["error_pct"]["fc"]) < 1.0 and abs(r["error_pct"]["ft"]) < 1.0 and r["error_pct"]["E"] == pytest.approx(0, abs=1e-9)
    assert r["runs"] == len(set(calls)) and r["runs_wall_s"] == 2.0 * len(set(calls))
    assert len(r["rounds"]) == 1  # within the goal after one round: no refinement


def test_calibrate_without_a_shape_holds_the_model_and_scales_T_by_least_squares(monkeypatch, tmp_path):
    """No --shape (session 8's recalibration on 18 seeds): the model is held, so fc'/ft stays what it is and T
    splits the two strengths' errors. Stand-in with fc' = 20 T, ft = T: for C25 (29.08 / 1.20) the least-squares
    T = (20/29.08 + 1/1.2) / (400/29.08^2 + 1/1.2^2) = 1.30292 MPa by hand (fc' -10.4 %, ft +8.6 %), young = E / 0.9;
    two sets (reference, scaled) x 2 seeds x 2 tests = 8 runs."""
    import math

    def fake_run_one(fields, runs_dir):
        assert fields["confinement_factor"] == 2.0
        T, young = fields["tensile_strength"], fields["young"]
        return {"fc_MPa": 20 * T / 1e6, "ft_MPa": T / 1e6, "E_GPa": 0.9 * young / 1e9, "wall_s": 1.0}

    monkeypatch.setattr(C, "run_one", fake_run_one)
    s = C.Setup(seeds=(1, 2), model={"confinement_factor": 2.0}, young0=30e9, tensile0=3e6, runs_dir=str(tmp_path))
    r = C.calibrate("C25", s)
    assert r["model"] == {"confinement_factor": 2.0}
    assert r["material"]["tensile_strength"] == pytest.approx(1.30292e6, rel=1e-5)
    assert r["material"]["young"] == pytest.approx(4.7 * math.sqrt(29.08) / 0.9 * 1e9, rel=1e-12)
    assert r["error_pct"]["fc"] == pytest.approx(-10.39, abs=0.01) and r["error_pct"]["ft"] == pytest.approx(8.58, abs=0.01)
    assert r["runs"] == 8 and "no shape solved" in r["method"] and "by scaling" in r["method"]
    assert [x["scaled"] for x in r["rounds"]] == [True]


def test_calibrate_keeps_the_reference_set_when_its_scaled_set_misses_by_more(monkeypatch, tmp_path):
    """Session 28 (C25 at n 10000): scaling T by least squares is exact only in the static limit; when the scaled set
    misses by more than the reference did, the reference is the answer. Stand-in with ft = T, fc' = 20 T at the reference
    T0 = 1.2 MPa (fc' 24.00: -17.47 % of 29.08, ft 0 %) and fc' = 1.4 x 20 T at any other T: the scaled T = 1.30292 MPa
    (by hand, as in the test above) gives fc' 36.48 (+25.45 %) and ft +8.58 %, so the reference set is kept."""

    def fake_run_one(fields, runs_dir):
        T, young = fields["tensile_strength"], fields["young"]
        return {"fc_MPa": 20 * T / 1e6 * (1.0 if T == 1.2e6 else 1.4), "ft_MPa": T / 1e6, "E_GPa": 0.9 * young / 1e9, "wall_s": 1.0}

    monkeypatch.setattr(C, "run_one", fake_run_one)
    s = C.Setup(seeds=(1, 2), model={"confinement_factor": 2.0}, young0=28.1e9, tensile0=1.2e6, runs_dir=str(tmp_path))
    r = C.calibrate("C25", s)
    assert r["material"]["young"] == 28.1e9 and r["material"]["tensile_strength"] == 1.2e6
    assert r["error_pct"]["fc"] == pytest.approx(-17.469, abs=0.001) and r["error_pct"]["ft"] == pytest.approx(0, abs=1e-9)
    assert r["per_seed"]["fc"] == [24.0, 24.0] and r["runs"] == 8 and "round 1's reference set" in r["method"]
    (rd,) = r["rounds"]
    assert rd["scaled"] and rd["tensile_strength"] == pytest.approx(1.30292e6, rel=1e-5)
    assert rd["error_pct"]["fc"] == pytest.approx(25.45, abs=0.01) and rd["reference_error_pct"]["fc"] == pytest.approx(-17.469, abs=0.001)


def test_calibrate_keeps_a_reference_set_that_meets_the_goal(monkeypatch, tmp_path):
    """Session 9: given Ec and T whose set is within 2 % on all the seeds, that set is the answer, unscaled. Stand-in
    with fc' = 24.25 T and ft = T at T = 1.2 MPa: fc' 29.10 (+0.07 % of 29.08), ft 1.20 (0 %), E = 0.9 young at
    young = 28.1 GPa: 25.29 GPa against ACI's 4.7 sqrt(29.08) = 25.345 (-0.218 %); one set x 2 seeds x 2 tests = 4 runs."""

    def fake_run_one(fields, runs_dir):
        T, young = fields["tensile_strength"], fields["young"]
        return {"fc_MPa": 24.25 * T / 1e6, "ft_MPa": T / 1e6, "E_GPa": 0.9 * young / 1e9, "wall_s": 1.0}

    monkeypatch.setattr(C, "run_one", fake_run_one)
    s = C.Setup(seeds=(1, 2), model={"confinement_factor": 2.0}, young0=28.1e9, tensile0=1.2e6, runs_dir=str(tmp_path))
    r = C.calibrate("C25", s)
    assert r["material"]["young"] == 28.1e9 and r["material"]["tensile_strength"] == 1.2e6
    assert r["error_pct"]["fc"] == pytest.approx(0.069, abs=0.001) and r["error_pct"]["ft"] == pytest.approx(0, abs=1e-9)
    assert r["error_pct"]["E"] == pytest.approx(-0.218, abs=0.001)
    assert r["runs"] == 4 and [x["scaled"] for x in r["rounds"]] == [False] and "no scaled set" in r["method"]


def test_validation_against_other_platens_changes_only_the_compression_runs():
    """--validate S --platen-friction 0: the compression runs get frictionless platens; the splitting runs keep the
    calibration's fields (so their runs are found again in calibration/runs/), and without the option the fields hold
    no platen_friction at all (the run keys of every earlier calibration stay valid)."""
    base, frictionless = C.Setup(model={"end_cap": 2.0}), C.Setup(model={"end_cap": 2.0}, platen_friction=0.0)
    c, c0 = (s.fields("compression", 1, 27e9, 3.8e6) for s in (base, frictionless))
    b, b0 = (s.fields("brazilian", 1, 27e9, 3.8e6) for s in (base, frictionless))
    assert "platen_friction" not in c and c0 == dict(c, platen_friction=0.0)
    assert b0 == b and C.run_key(b0) == C.run_key(b) and "end_cap" not in b
    assert C.validation_key() == "validation" and C.validation_key(0.0) == "validation_platen_friction_0"


def test_validation_at_another_rate_scales_both_tests_and_pairs_each_seed_with_its_kept_run():
    """--validate S --rate-factor 0.25: both tests at a quarter of the balanced preset's constant rate (affine alpha
    0.2: 2/s and 1/s, README), every other field as calibrated; without it the fields are unchanged. Paired by hand:
    seeds 2 and 3 of a calibration on 1-3 with fc' 30, 20, 40 and ft 1.0, 1.2, 1.1, E 25; the validation has fc' 19, 42
    (-5 %, +5 %: mean 0, standard deviation 5 sqrt 2, standard error 5), ft 1.2, 1.1 (0 ± 0), E 25.5, 25.5 (+2 %)."""
    m = {"end_cap": 2.0, "damping_frame": "affine", "damping": 0.2}
    base, slow = C.Setup(model=m), C.Setup(model=m, rate_factor=0.25)
    for test, rate in (("compression", 2.0), ("brazilian", 1.0)):
        f, f4 = base.fields(test, 1, 27e9, 3.8e6), slow.fields(test, 1, 27e9, 3.8e6)
        assert f["strain_rate"] == rate and f4 == dict(f, strain_rate=rate / 4)
    assert C.Setup(model=m, rate_factor=None).fields("compression", 1, 27e9, 3.8e6) == base.fields("compression", 1, 27e9, 3.8e6)
    assert C.validation_key(rate_factor=0.25) == "validation_rate_factor_0.25"
    assert C.validation_key(0.0, 0.5) == "validation_platen_friction_0_rate_factor_0.5"
    assert [C.validation_name(C.validation_key(*a)) for a in ((), (0.0,), (None, 0.25), (0.0, 0.5))] == \
        ["validation", "platens 0 deg", "rate x 0.25", "platens 0 deg, rate x 0.5"]
    result = {"resolution": {"seeds": [1, 2, 3]}, "per_seed": {"fc": [30.0, 20.0, 40.0], "ft": [1.0, 1.2, 1.1], "E": [25.0] * 3}}
    p = C.paired_change(result, {"seeds": [2, 3], "per_seed": {"fc": [19.0, 42.0], "ft": [1.2, 1.1], "E": [25.5, 25.5]}})
    assert p["fc"] == pytest.approx((0.0, 5.0), abs=1e-12) and p["ft"] == pytest.approx((0.0, 0.0), abs=1e-12)
    assert p["E"] == pytest.approx((2.0, 0.0), abs=1e-12)
    assert C.paired_change(result, {"seeds": [3, 4], "per_seed": {}}) is None  # seed 4 has no kept run to pair with


def test_a_validation_at_another_n_runs_the_grades_own_rates_scaled_to_it_and_pairs_with_nothing(monkeypatch):
    """--validate S --n 10000 of a grade calibrated at n 2000 whose model holds 0.5/s in both tests: each test at the rate
    `--grade G --n 10000` runs at, scaled by the default damping's size rule (by hand: 0.5 x 5^-0.598 = 0.19099 -> 0.191/s,
    0.5 x 5^-0.481 = 0.23056 -> 0.231/s); --rate-factor halves those. At the calibration's own n nothing changes, and a
    calibration run at n 10000 keeps its model's rate (it holds at its own n). The key and name say the n; such a
    validation ran other packings, so it pairs with none of the calibration's runs and moves no set (rescaled_set)."""
    from yade_concrete import scene

    m = {"end_cap": 2.0, "compression": {"strain_rate": 0.5}, "brazilian": {"strain_rate": 0.5}}
    cal = {"grade": "C25", "material": {"young": 27e9, "tensile_strength": 3.9e6, "cohesion": 3.9e6}, "model": m,
           "resolution": {"n": 2000, "seeds": [1, 2]}, "per_seed": {"fc": [30.0, 28.0], "ft": [1.2, 1.2], "E": [25.0, 25.0]},
           "target": {"fc_MPa": 29.08, "ft_MPa": 1.2, "E_GPa": 25.3}}
    rates = lambda setup: [C._grade_setup(cal, setup).fields(t, 1, 27e9, 3.9e6)["strain_rate"] for t in ("compression", "brazilian")]
    assert rates(C.Setup(validate_n=10000)) == [0.191, 0.231]
    assert rates(C.Setup(validate_n=10000, rate_factor=0.5)) == [0.0955, 0.1155]
    assert rates(C.Setup(validate_n=2000)) == rates(C.Setup()) == [0.5, 0.5]
    assert C._grade_setup(cal, C.Setup(validate_n=10000)).fields("compression", 1, 27e9, 3.9e6)["n"] == 10000
    assert C.Setup(n=10000, model=m).fields("compression", 1, 27e9, 3.9e6)["strain_rate"] == 0.5
    assert [C.validated_n(cal, C.Setup(validate_n=n)) for n in (None, 2000, 10000)] == [None, None, 10000]
    assert C.validation_key(n=10000) == "validation_n10000" and C.validation_key(None, 0.5, 10000) == "validation_n10000_rate_factor_0.5"
    assert [C.validation_name(k) for k in ("validation_n10000", "validation_n10000_rate_factor_0.5")] == ["n 10000", "n 10000, rate x 0.5"]
    monkeypatch.setattr(C, "measure", lambda setup, *a: {"fc": [29.0, 27.0], "ft": [1.1, 1.1], "E": [25.0, 25.0], "fc_mean": 28.0, "ft_mean": 1.1,
                                                         "E_mean": 25.0, "ratio_mean": 25.5, "fc_spread_pct": 5.0, "ft_spread_pct": 0.0,
                                                         "E_spread_pct": 0.0, "wall": 1.0, "n_seen": setup.n})
    monkeypatch.setattr(scene, "build", lambda *a, **k: pytest.fail("a simulation started"))
    assert "paired_pct" not in C.validate(cal, (1, 2), C.Setup(validate_n=10000, rate_factor=0.5))
    assert "paired_pct" in C.validate(cal, (1, 2), C.Setup(rate_factor=0.5))
    with pytest.raises(ValueError, match="another resolution"):
        C.rescaled_set(dict(cal, **{"validation_n10000_rate_factor_0.5": {}}), "validation_n10000_rate_factor_0.5")

def test_measure_only_keeps_the_set_as_given_whatever_its_errors(monkeypatch, tmp_path):
    """--measure (a pilot, or the base of a step at a new n): the set is run once and kept even with E and fc' outside
    the goal. Stand-in fc' = 30 T, ft = T, E = 0.96 young at T = 1.2 MPa, young = 28.1 GPa: fc' 36.0 (+23.8 % of
    29.08), ft 1.20 (0 %), E 26.976 GPa (+6.43 % of 4.7 sqrt(29.08) = 25.345); one set x 2 seeds x 2 tests = 4 runs."""

    def fake_run_one(fields, runs_dir):
        T, young = fields["tensile_strength"], fields["young"]
        return {"fc_MPa": 30 * T / 1e6, "ft_MPa": T / 1e6, "E_GPa": 0.96 * young / 1e9, "wall_s": 1.0}

    monkeypatch.setattr(C, "run_one", fake_run_one)
    s = C.Setup(seeds=(1, 2), model={"confinement_factor": 2.0}, young0=28.1e9, tensile0=1.2e6, runs_dir=str(tmp_path),
                measure_only=True, refine=3)
    r = C.calibrate("C25", s)
    assert r["material"]["young"] == 28.1e9 and r["material"]["tensile_strength"] == 1.2e6
    assert r["error_pct"]["fc"] == pytest.approx(23.80, abs=0.01) and r["error_pct"]["E"] == pytest.approx(6.43, abs=0.01)
    assert r["runs"] == 4 and [x["scaled"] for x in r["rounds"]] == [False] and "measured only" in r["method"]
    assert r["target"]["E_GPa"] == pytest.approx(25.345, abs=0.001)  # the lab's target, kept for a step from it (step_set)


@pytest.mark.parametrize("args, message", [
    (["--validate", "1,2", "--rate-factor", "0"], "--rate-factor 0: a positive factor that goes with --validate"),
    (["--validate", "1,2", "--rate-factor", "nan"], "--rate-factor nan: a positive factor"),
    (["--rate-factor", "0.5"], "--rate-factor 0.5: a positive factor that goes with --validate"),
    (["--base", "calibration/affine_damping0.2"], "--base goes with --predict"),
    (["--validate", "1", "--n", "0"], "--n 0: a number of particles"),
    (["--measure", "--validate", "1,2", "--out", "/nonexistent"], "--measure runs the set as given: it does not go with --validate"),
    (["--measure"], "--measure writes a measurement, not a grade: give it an --out folder"),
])
def test_calibrate_py_refuses_a_rate_factor_or_base_out_of_place(args, message):
    """Refused with a message that names the option, before any run (and so before any kept run is touched)."""
    import os
    import subprocess

    path = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "calibrate.py")
    r = subprocess.run(["/usr/bin/python3", path, "--grades", "C25", *args], capture_output=True, text=True, timeout=120)
    assert r.returncode != 0 and message in r.stderr, r.stderr[-500:]


def test_a_calibration_loads_at_the_rate_its_grade_will_run_at():
    """At the balanced preset's n 2000 the calibration keeps its 1/s (the run keys of calibration/runs/ stay valid);
    at n 10000 it loads at 0.382/s = 5^-0.598, the rate a run of a set that holds no rate of its own gets at n 10000."""
    assert C.Setup().fields("compression", 1, 27e9, 3.8e6)["strain_rate"] == 1.0
    big = C.Setup(n=10000)
    assert big.fields("compression", 1, 27e9, 3.8e6)["strain_rate"] == 0.382
    assert big.fields("compression", 1, 27e9, 3.8e6)["strain_rate"] == P.resolve(test="compression", n=10000, calibration="provisional").strain_rate


def test_kept_run_finds_the_calibrations_runs_and_names_the_command_for_a_missing_one():
    """calibrate.kept_run keys a grade's runs as the calibration did: on its own seeds it reads back the per-seed fc'
    and ft of calibration/C25.json; a seed that was never run is a LookupError naming the command that runs it."""
    import json
    import os

    with open(os.path.join(C.CAL_DIR, "C25.json")) as f:
        r = json.load(f)
    for i, s in enumerate(r["resolution"]["seeds"]):
        assert C.kept_run(r, "compression", s)["fc_MPa"] == r["per_seed"]["fc"][i]
        assert C.kept_run(r, "brazilian", s)["ft_MPa"] == r["per_seed"]["ft"][i]
    with pytest.raises(LookupError, match=r"seed 999 --platen-friction 0: .*calibrate.py --grades C25 --validate 999 --platen-friction 0"):
        C.kept_run(r, "compression", 999, platen_friction=0.0)


def test_a_grade_calibrated_at_another_damping_loads_at_that_damping(tmp_path, monkeypatch):
    """calibration/<frame>_damping<alpha>/<grade>.json (a model holding damping_frame and damping): a run of the grade
    at that damping loads it; --calibration FOLDER alone runs at its damping, with that frame's balanced preset
    (affine, n 2000: compression 2/s, splitting 1/s, both at a constant rate as calibrated); at a
    damping the grade has no calibration for, the default one loads with a note naming the calibrated dampings."""
    import json

    monkeypatch.setattr(P, "calibration_dir", lambda: str(tmp_path))
    mat = {"young": 26e9, "tensile_strength": 3.8e6, "cohesion": 3.8e6}
    (tmp_path / "C25.json").write_text(json.dumps({"material": mat, "model": {"weibull_modulus": 1.0}, "resolution": {"n": 2000}}))
    folder = tmp_path / "affine_damping0.2"
    folder.mkdir()
    (folder / "C25.json").write_text(json.dumps({"material": dict(mat, young=25e9), "resolution": {"n": 2000},
                                                 "model": {"weibull_modulus": 1.0, "damping_frame": "affine", "damping": 0.2}}))
    for kw in ({"damping_frame": "affine", "damping": 0.2}, {"calibration": str(folder)}):
        c, b = (P.resolve(test=t, **kw) for t in ("compression", "brazilian"))
        for p in (c, b):
            assert p.calibrated and p.young == 25e9 and (p.damping_frame, p.damping) == ("affine", 0.2)
            assert p.calibration == str(folder) and p.calibration_note is None
        assert (c.strain_rate, c.fast_start) == (2.0, 1.0) and (b.strain_rate, b.fast_start) == (1.0, 1.0)
    # the default calibration's tests start fast only where CALIBRATED_FAST_START_TESTS says (none since session 24)
    assert P.resolve(test="brazilian").fast_start == (8.0 if "brazilian" in P.CALIBRATED_FAST_START_TESTS else 1.0)
    other = P.resolve(test="compression", damping_frame="affine", damping=0.3)
    assert other.young == 26e9 and "calibrated at absolute damping 0.4, not at affine 0.3" in other.calibration_note
    assert "calibrated dampings: absolute 0.4, affine 0.2" in other.calibration_note
    assert P.resolve(test="compression").calibration_note is None
    q = P.resolve(test="compression", damping_frame="affine", damping=0.2, calibration="provisional")
    assert not q.calibrated and q.calibration_note is None
    # an explicit damping wins over the calibration's, and is noted
    r = P.resolve(test="compression", calibration=str(folder), damping=0.4)
    assert r.damping == 0.4 and r.damping_frame == "affine" and "not at affine 0.4" in r.calibration_note


def test_a_calibration_at_another_damping_loads_with_that_dampings_preset():
    """Setup.fields of a model holding a damping: that frame's balanced preset (affine: compression 2/s, splitting 1/s,
    README), the model's alpha in place of the preset's 0.4, at a constant rate; without one, the fields are as before."""
    s = C.Setup(model={"end_cap": 2.0, "damping_frame": "affine", "damping": 0.2})
    c, b = s.fields("compression", 1, 27e9, 3.8e6), s.fields("brazilian", 1, 27e9, 3.8e6)
    assert (c["strain_rate"], c["damping"], c["damping_frame"], c["end_cap"]) == (2.0, 0.2, "affine", 2.0)
    assert (b["strain_rate"], b["damping"], b["damping_frame"]) == (1.0, 0.2, "affine") and "end_cap" not in b
    assert not any(k in c or k in b for k in P.FAST_START_FIELDS)
    assert C.Setup(model={"end_cap": 2.0}).fields("compression", 1, 27e9, 3.8e6)["damping"] == 0.4


def test_predict_set_interpolates_the_shape_and_scales_to_all_the_seeds():
    """By hand: the base (seeds 1-4) has fc' 32, 32, 25.6, 25.6 and ft 4/3, 4/3, 16/15, 16/15, so all its seeds' means
    are 0.9 of seeds 1-2's (28.8 / 32 and 1.2 / (4/3)). The changed model on seeds 1-2: shape 1.0 gives fc'/ft 21/1 and
    shape 1.1 gives 27/1; the target 28.8/1.2 = 24 lies half way (the 0.9 cancels in the ratio): shape 1.05, fc' 24 and
    ft 1 there, 21.6 and 0.9 over all seeds. T = 3 MPa x 28.8/21.6 = 4 MPa hits both targets; E (25 and 24 -> 24.5)
    gives Ec = 24.5 GPa x 25/24.5 = 25 GPa."""
    mat = {"young": 24.5e9, "tensile_strength": 3e6}
    base = {"resolution": {"seeds": [1, 2, 3, 4]}, "material": mat,
            "per_seed": {"fc": [32, 32, 25.6, 25.6], "ft": [4 / 3, 4 / 3, 16 / 15, 16 / 15], "E": [25.0] * 4},
            "achieved": {"fc": 28.8, "ft": 1.2, "E": 25.0}, "target": {"fc_MPa": 28.8, "ft_MPa": 1.2, "E_GPa": 25.0, "fc_over_ft": 24.0}}
    at0 = {"resolution": {"seeds": [1, 2]}, "material": mat, "model": {"confinement_factor": 1.0},
           "per_seed": {"fc": [20, 22], "ft": [1.0, 1.0], "E": [25.0, 25.0]}}
    at1 = {"resolution": {"seeds": [1, 2]}, "material": mat, "model": {"confinement_factor": 1.1},
           "per_seed": {"fc": [26, 28], "ft": [1.0, 1.0], "E": [24.0, 24.0]}}
    r = C.predict_set(base, at0, at1, "confinement_factor")
    assert r["shape"] == pytest.approx(1.05, rel=1e-12)
    assert r["tensile_strength"] == pytest.approx(4e6, rel=1e-12) and r["young"] == pytest.approx(25e9, rel=1e-12)
    assert r["predicted"]["fc"] == pytest.approx(28.8, rel=1e-12) and r["predicted"]["ft"] == pytest.approx(1.2, rel=1e-12)
    with pytest.raises(ValueError, match="same seeds"):
        C.predict_set(base, at0, dict(at1, resolution={"seeds": [1, 5]}), "confinement_factor")
    with pytest.raises(ValueError, match="different confinement_factor"):
        C.predict_set(base, at0, dict(at1, model={"confinement_factor": 1.0}), "confinement_factor")


def test_step_set_steps_the_shape_from_the_base_by_the_measurements_slope():
    """By hand: the measurements (any material, seeds 1-2) go from shape 1.0 to 1.1 with fc' 25 -> 30.25 (x 1.21, so
    ln fc' has the slope 20 ln 1.1), ft and E unchanged. The base, at shape 1.1, has fc'/ft 26.4 = 1.1 x the target's
    24: the step is ln(1/1.1) / (20 ln 1.1) = -0.05, to shape 1.05, where fc' is 26.4 / 1.1 = 24 and ft stays 1.0, both
    0.8333 of the targets 28.8 and 1.2, so T = 1.2 x 3 MPa = 3.6 MPa; E 25 on a 24 target gives Ec = 24 GPa x 24/25."""
    base = {"resolution": {"seeds": [1, 2, 3, 4]}, "material": {"young": 24e9, "tensile_strength": 3e6},
            "model": {"confinement_factor": 1.1, "damping": 0.2},
            "achieved": {"fc": 26.4, "ft": 1.0, "E": 25.0}, "target": {"fc_MPa": 28.8, "ft_MPa": 1.2, "E_GPa": 24.0, "fc_over_ft": 24.0}}
    mat = {"young": 30e9, "tensile_strength": 5e6}
    at0 = {"resolution": {"seeds": [1, 2]}, "material": mat, "model": {"confinement_factor": 1.0, "damping": 0.2},
           "per_seed": {"fc": [24, 26], "ft": [1.0, 1.0], "E": [25.0, 25.0]}}
    at1 = {"resolution": {"seeds": [1, 2]}, "material": mat, "model": {"confinement_factor": 1.1, "damping": 0.2},
           "per_seed": {"fc": [30.25, 30.25], "ft": [1.0, 1.0], "E": [25.0, 25.0]}}
    r = C.step_set(base, at0, at1, "confinement_factor")
    assert r["shape"] == pytest.approx(1.05, rel=1e-12)
    assert r["tensile_strength"] == pytest.approx(3.6e6, rel=1e-12) and r["young"] == pytest.approx(24e9 * 24 / 25, rel=1e-12)
    assert r["predicted"]["fc"] == pytest.approx(28.8, rel=1e-12) and r["predicted"]["ft"] == pytest.approx(1.2, rel=1e-12)
    assert r["predicted"]["E"] == pytest.approx(24.0, rel=1e-12)
    with pytest.raises(ValueError, match="base's model but for confinement_factor"):
        C.step_set(base, at0, dict(at1, model={"confinement_factor": 1.1, "damping": 0.4}), "confinement_factor")
    with pytest.raises(ValueError, match="same seeds and material"):
        C.step_set(base, at0, dict(at1, material={"young": 30e9, "tensile_strength": 6e6}), "confinement_factor")
    with pytest.raises(ValueError, match="does not change"):
        C.step_set(base, at0, dict(at1, per_seed={"fc": [27.5, 27.5], "ft": [1.1, 1.1], "E": [25.0, 25.0]}), "confinement_factor")


@pytest.mark.parametrize("grade", ["C20", "C25", "C30"])
def test_the_grades_at_alpha_0_2_affine_load_by_their_damping_and_find_their_runs(grade, monkeypatch):
    """calibration/affine_damping0.2/<grade>.json: its targets are the lab table, its model holds that damping, and
    `--grade G --damping-frame affine --damping 0.2` loads its material and model at the rates it was calibrated at, held
    in its model (session 23): 1/s in compression and 0.5/s in splitting, half the affine balanced preset's, both at a
    constant rate. Its runs are found again in calibration/runs/ (no simulation): validate() on its own seeds gives back
    its per-seed values."""
    import json
    import os

    from yade_concrete import scene

    folder = P.damping_calibration_dir("affine", 0.2)
    with open(os.path.join(folder, f"{grade}.json")) as f:
        cal = json.load(f)
    assert cal["target"]["fc_MPa"] == P.LAB[grade]["fc_MPa"] and cal["target"]["ft_MPa"] == P.LAB[grade]["ft_MPa"]
    assert (cal["model"]["damping_frame"], cal["model"]["damping"]) == ("affine", 0.2)
    assert (cal["model"]["compression"], cal["model"]["brazilian"]) == ({"strain_rate": 1.0}, {"strain_rate": 0.5})
    for test, rate in (("compression", 1.0), ("brazilian", 0.5)):
        p = P.resolve(test=test, grade=grade, damping_frame="affine", damping=0.2)
        assert p.calibrated and p.calibration == folder and p.calibration_note is None and p.fast_start == 1.0
        assert (p.young, p.tensile_strength) == (cal["material"]["young"], cal["material"]["tensile_strength"])
        assert p.confinement_factor == cal["model"]["confinement_factor"] and p.strain_rate == rate
    monkeypatch.setattr(scene, "build", lambda *a, **k: pytest.fail("validate() started a simulation"))
    v = C.validate(cal, cal["resolution"]["seeds"])
    assert v["per_seed"] == cal["per_seed"]


@pytest.mark.parametrize("grade", ["C20", "C25", "C30"])
def test_the_grades_at_alpha_0_2_affine_calibrated_at_n_10000_load_at_that_n_and_find_their_runs(grade, monkeypatch):
    """calibration/affine_damping0.2/n10000/<grade>.json (C20 and C30 session 27, C25 session 28): calibrated at n 10000
    against the lab table, the model holding the damping and the rates the n 2000 grades run at there (their 1/s and
    0.5/s scaled by alpha 0.2's rule as it was then: 0.624/s and 0.199/s, 0.5 x 5^-0.571; since session 33's 0.125/s at
    n 20000 the rule gives 0.5 x 5^-0.630 = 0.181/s in splitting). `--grade G --n 10000 --damping-frame affine --damping 0.2`
    loads it at those rates, unscaled and without a size note; at n 2000 the n 2000 grade loads. Its runs are found
    again in calibration/runs/."""
    import json
    import os

    from yade_concrete import scene

    folder = P.sized_calibration_dir(P.damping_calibration_dir("affine", 0.2), 10000)
    assert folder == os.path.join(P.calibration_dir(), "affine_damping0.2", "n10000")
    with open(os.path.join(folder, f"{grade}.json")) as f:
        cal = json.load(f)
    assert cal["resolution"]["n"] == 10000 and cal["target"]["fc_MPa"] == P.LAB[grade]["fc_MPa"]
    assert (cal["model"]["damping_frame"], cal["model"]["damping"]) == ("affine", 0.2)
    for test, rate in (("compression", 0.624), ("brazilian", 0.199)):
        assert cal["model"][test]["strain_rate"] == rate
        p = P.resolve(test=test, grade=grade, n=10000, damping_frame="affine", damping=0.2)
        assert p.calibration == folder and p.size_note is None and p.calibration_note is None and p.strain_rate == rate
        assert (p.young, p.confinement_factor) == (cal["material"]["young"], cal["model"]["confinement_factor"])
        assert P.resolve(test=test, grade=grade, damping_frame="affine", damping=0.2).calibration == P.damping_calibration_dir("affine", 0.2)
    monkeypatch.setattr(scene, "build", lambda *a, **k: pytest.fail("validate() started a simulation"))
    assert C.validate(cal, cal["resolution"]["seeds"])["per_seed"] == cal["per_seed"]

def test_a_model_gives_a_test_its_own_fields():
    """A model holds a test's own fields under the test's name; they win over the shared ones, go to that test only, and
    a test's entry that is not an object is refused by name."""
    m = {"damping": 0.2, "end_cap": 2.0, "strain_rate": 3.0, "brazilian": {"strain_rate": 0.5}}
    assert P.for_test(m, "brazilian") == {"damping": 0.2, "strain_rate": 0.5}  # no end cap: compression only
    assert P.for_test(m, "compression") == {"damping": 0.2, "end_cap": 2.0, "strain_rate": 3.0}
    with pytest.raises(P.ParamError, match="'brazilian' entry"):
        P.for_test({"brazilian": 0.5}, "compression")


def test_a_grade_calibrated_at_its_own_splitting_rate_runs_at_it(tmp_path):
    """A calibration whose model holds the splitting test's rate: that test runs at it at the calibrated n, scaled to a
    larger specimen by the damping's rate rule (by hand: 0.5 (10000/2000)^-0.630 = 0.18139 -> 0.181/s at affine 0.2);
    compression keeps its frame's balanced preset (2/s; 2 (10000/2000)^-0.293 = 1.248 -> 1.25/s); --strain-rate and an
    asked-for preset win; Setup.fields pins the model's rate in a run's fields, and --rate-factor scales that rate."""
    import json

    cal = {"material": {"young": 27e9, "tensile_strength": 4.2e6, "cohesion": 4.2e6},
           "model": {"damping_frame": "affine", "damping": 0.2, "end_cap": 2.0, "brazilian": {"strain_rate": 0.5}},
           "resolution": {"n": 2000}}
    (tmp_path / "C25.json").write_text(json.dumps(cal))
    kw = dict(grade="C25", calibration=str(tmp_path))
    b = P.resolve(test="brazilian", **kw)
    assert b.strain_rate == 0.5 and b.fast_start == 1.0 and b.end_cap == 0.0 and "C25's calibrated 0.5/s at n 2000" in b.strain_rate_source
    b = P.resolve(test="brazilian", n=10000, **kw)
    assert b.strain_rate == 0.181 and "scaled to n 10000" in b.strain_rate_source
    c = P.resolve(test="compression", **kw)
    assert c.strain_rate == 2.0 and c.end_cap == 2.0 and "balanced preset" in c.strain_rate_source
    assert P.resolve(test="compression", n=10000, **kw).strain_rate == 1.25
    assert P.resolve(test="brazilian", strain_rate=0.3, **kw).strain_rate == 0.3
    assert P.resolve(test="brazilian", preset="fast", **kw).strain_rate == 2.0  # the affine fast preset's
    s = C.Setup(model=cal["model"])
    assert s.fields("brazilian", 1, 27e9, 4.2e6)["strain_rate"] == 0.5 and s.fields("compression", 1, 27e9, 4.2e6)["strain_rate"] == 2.0
    s = C.Setup(model=cal["model"], rate_factor=0.5)
    assert s.fields("brazilian", 1, 27e9, 4.2e6)["strain_rate"] == 0.25 and s.fields("compression", 1, 27e9, 4.2e6)["strain_rate"] == 1.0


def test_two_validations_are_paired_on_the_seeds_both_ran(tmp_path):
    """paired_between: v1 against v0 seed by seed on their common seeds (by hand: fc' 20 -> 21 (+5 %), 40 -> 38 (-5 %):
    mean 0, standard error stdev(+5, -5) / sqrt(2) = 7.071 / 1.414 = 5 %); scripts/calibrate.py --paired
    prints it, and names a missing validation."""
    import json
    import os
    import subprocess

    v0 = {"seeds": [1, 2, 3], "per_seed": {"fc": [30.0, 20.0, 40.0], "ft": [1.0, 1.2, 1.1], "E": [25.0] * 3}}
    v1 = {"seeds": [2, 3, 4], "per_seed": {"fc": [21.0, 38.0, 99.0], "ft": [1.2, 1.1, 9.0], "E": [25.5, 25.5, 1.0]}}
    p = C.paired_between(v0, v1)
    assert p["seeds"] == [2, 3] and p["fc"] == pytest.approx((0.0, 5.0), abs=1e-12)
    assert p["ft"] == pytest.approx((0.0, 0.0), abs=1e-12) and p["E"] == pytest.approx((2.0, 0.0), abs=1e-12)
    assert C.paired_between(v0, dict(v1, seeds=[3, 4, 5])) is None  # one common seed
    (tmp_path / "C25.json").write_text(json.dumps({"validation_rate_factor_0.5": v0, "validation_rate_factor_0.25": v1}))
    path = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "calibrate.py")
    run = lambda keys: subprocess.run(["/usr/bin/python3", path, "--grades", "C25", "--paired", keys, "--out", str(tmp_path)],
                                      capture_output=True, text=True, timeout=120)
    r = run("validation_rate_factor_0.5,validation_rate_factor_0.25")
    assert r.returncode == 0 and "C25: rate x 0.25 against rate x 0.5 on seeds 2,3: fc' +0.0 % ± 5.0 %, ft +0.0 % ± 0.0 %, E +2.0 % ± 0.0 %" in r.stdout
    r = run("validation,validation_rate_factor_0.25")
    assert r.returncode != 0 and "has no validation 'validation'" in r.stderr


def test_a_validation_of_several_grades_pools_their_pairs():
    """validation_md of two grades at half their rates: each grade's paired change, and all pairs pooled. By hand:
    C20 fc' 10 -> 11 (+10 %), 20 -> 19 (-5 %); C30 10 -> 10.5 (+5 %), 10 -> 10 (0 %): pooled mean 2.5 %, standard
    deviation sqrt((7.5^2 + 7.5^2 + 2.5^2 + 2.5^2) / 3) = 6.455, standard error 3.227 %; ft 1 -> 1 (0 %) in every pair,
    E +1 % in every pair. A grade whose validation has no pairs (other seeds) is not pooled; one grade pools nothing."""
    def grade(name, cal_fc, v_fc, v_seeds=(1, 2)):
        tg = {"fc_MPa": 20.0, "ft_MPa": 1.0, "E_GPa": 20.0}
        per = {"fc": cal_fc, "ft": [1.0, 1.0], "E": [20.0, 20.0]}
        v = {"seeds": list(v_seeds), "per_seed": {"fc": v_fc, "ft": [1.0, 1.0], "E": [20.2, 20.2]}}
        r = {"grade": name, "target": tg, "resolution": {"n": 10000, "seeds": [1, 2]}, "per_seed": per,
             "achieved": {"fc": 15.0, "ft": 1.0, "E": 20.0}, "error_pct": {"fc": 0.0, "ft": 0.0, "E": 0.0},
             "seed_spread_pct": {"fc": 1.0, "ft": 1.0, "E": 1.0}}
        v.update(achieved=r["achieved"], error_pct=r["error_pct"], seed_spread_pct=r["seed_spread_pct"])
        p = C.paired_change(r, v)
        if p:
            v["paired_pct"] = p
        return dict(r, **{"validation_rate_factor_0.5": v})
    c20, c30 = grade("C20", [10.0, 20.0], [11.0, 19.0]), grade("C30", [10.0, 10.0], [10.5, 10.0])
    p, pairs = C.paired_pooled([c20, c30], "validation_rate_factor_0.5")
    assert pairs == 4 and p["fc"] == pytest.approx((2.5, 6.455 / 2), abs=1e-3)
    assert p["ft"] == pytest.approx((0.0, 0.0), abs=1e-12) and p["E"] == pytest.approx((1.0, 0.0), abs=1e-9)
    md = C.validation_md([c20, c30], "cmd", "validation_rate_factor_0.5")
    assert "- C20: fc' +2.5 % ± 7.5 %" in md and "- C30: fc' +2.5 % ± 2.5 %" in md
    assert "- the 2 grades pooled (4 pairs): fc' +2.5 % ± 3.2 %, ft +0.0 % ± 0.0 %, E +1.0 % ± 0.0 %" in md
    other = grade("C25", [10.0, 20.0], [30.0, 30.0], v_seeds=(5, 6))  # seeds not among its calibration's: no pairs
    assert C.paired_pooled([c20, other], "validation_rate_factor_0.5") is None
    assert "pooled" not in C.validation_md([c20, other], "cmd", "validation_rate_factor_0.5")


def test_rescaled_set_moves_a_grade_to_its_validations_rates_by_the_paired_change(tmp_path):
    """By hand: the calibration (seeds 1-4) has fc' 30, ft 1.25, E 25 at Ec 25 GPa, T 3 MPa; its validation at half the
    rates ran seeds 1-2 with fc' 27, 26 against 30, 30 (-10 %, -13.33 %: mean -11.67 %) and ft 1.125 (-10 %), E 25.
    Moved by the paired change: fc' 30 x 0.88333 = 26.5, ft 1.125, E 25. The targets 29.15 and 1.2375 are both 1.1 x
    those, so T = 3.3 MPa hits both, and Ec stays 25 GPa. The rates: the balanced preset's 1/s in compression (the
    grade holds none) and the grade's own 0.5/s in splitting, each halved. scripts/calibrate.py --rescale prints it."""
    import json
    import os
    import subprocess

    base = {"grade": "C25", "resolution": {"n": 2000, "seeds": [1, 2, 3, 4]},
            "material": {"young": 25e9, "tensile_strength": 3e6, "cohesion": 3e6},
            "model": {"confinement_factor": 1.0, "brazilian": {"strain_rate": 0.5}},
            "per_seed": {"fc": [30.0] * 4, "ft": [1.25] * 4, "E": [25.0] * 4}, "achieved": {"fc": 30.0, "ft": 1.25, "E": 25.0},
            "target": {"fc_MPa": 29.15, "ft_MPa": 1.2375, "E_GPa": 25.0, "fc_over_ft": 29.15 / 1.2375},
            "validation_rate_factor_0.5": {"seeds": [1, 2], "per_seed": {"fc": [27.0, 26.0], "ft": [1.125, 1.125], "E": [25.0, 25.0]}}}
    r = C.rescaled_set(base, "validation_rate_factor_0.5")
    assert r["tensile_strength"] == pytest.approx(3.3e6, rel=1e-12) and r["young"] == pytest.approx(25e9, rel=1e-12)
    assert r["predicted"]["fc"] == pytest.approx(29.15, rel=1e-12) and r["predicted"]["ft"] == pytest.approx(1.2375, rel=1e-12)
    assert r["model"] == {"confinement_factor": 1.0, "compression": {"strain_rate": 0.5}, "brazilian": {"strain_rate": 0.25}}
    with pytest.raises(ValueError, match="has no validation 'validation_rate_factor_0.25'"):
        C.rescaled_set(base, "validation_rate_factor_0.25")
    with pytest.raises(ValueError, match="changes the platens"):
        C.rescaled_set(dict(base, validation_platen_friction_0=base["validation_rate_factor_0.5"]), "validation_platen_friction_0")
    (tmp_path / "C25.json").write_text(json.dumps(base))
    path = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "calibrate.py")
    out = subprocess.run(["/usr/bin/python3", path, "--grades", "C25", "--rescale", "validation_rate_factor_0.5", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    import re
    y, t = (float(re.search(rf"--{k} (\S+)", out.stdout)[1]) for k in ("young0", "tensile0"))
    assert y == pytest.approx(25e9, rel=1e-12) and t == pytest.approx(3.3e6, rel=1e-12)
    assert '"compression": {"strain_rate": 0.5}' in out.stdout and '"brazilian": {"strain_rate": 0.25}' in out.stdout


def test_a_grade_run_at_another_n_says_it_was_calibrated_at_its_own_and_what_its_checks_there_measured(tmp_path):
    """A calibrated grade at its own n has no size note; at another n (--n, a preset's n) the note names both n and the
    grade's checks at other n (its validation_n<N>, scripts/calibrate.py --validate SEEDS --n N), or says there are none;
    the provisional set and the stock laws get none. The figures are the file's, printed to one decimal."""
    import json

    cal = {"material": {"young": 27e9, "tensile_strength": 3.9e6, "cohesion": 3.9e6}, "model": {"end_cap": 2.0}, "resolution": {"n": 2000}}
    (tmp_path / "C25.json").write_text(json.dumps(cal))
    kw = dict(grade="C25", calibration=str(tmp_path))
    assert P.resolve(test="compression", **kw).size_note is None
    assert "C25 was calibrated at n 2000, not at this run's n 4000" in P.resolve(test="compression", n=4000, **kw).size_note
    assert "(not checked at another n)" in P.resolve(test="brazilian", n=4000, **kw).size_note
    v = {"seeds": [1, 2], "error_pct": {"fc": 9.84, "ft": -1.06, "E": 7.14}}
    (tmp_path / "C25.json").write_text(json.dumps(dict(cal, validation_n10000=v, **{"validation_n10000_rate_factor_0.5": v})))
    note = P.resolve(test="compression", preset="accurate", **kw).size_note
    assert "not at this run's n 4000" in note and "checked: at n 10000 (seeds 1,2) fc' +9.8 %, ft -1.1 %, E +7.1 % against the lab;" in note
    assert note.count("at n 10000") == 1  # the check at half the rate is not a size of its own
    assert P.resolve(test="compression", calibration="provisional").size_note is None
    assert P.resolve(test="compression", n=4000, law="cohfrict", **kw).size_note is None


def test_a_grade_run_at_an_n_it_was_calibrated_at_loads_that_calibration(tmp_path, monkeypatch):
    """<folder>/n<N>/<grade>.json (params.sized_calibration_dir; written by a calibration at --n N): a run of the grade
    at n N (--n, or a preset's n) loads it, at its own rates unscaled and without a size note; at other n the folder's
    own grade loads, with the note, which names the calibrations at the run's n at other dampings. --calibration FOLDER
    runs FOLDER's grade as asked."""
    import json
    import os

    monkeypatch.setattr(P, "calibration_dir", lambda: str(tmp_path))

    def grade(folder, young, n, model):
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "C25.json").write_text(json.dumps({"material": {"young": young, "tensile_strength": 3.8e6, "cohesion": 3.8e6},
                                                     "model": model, "resolution": {"n": n}}))

    affine = {"damping_frame": "affine", "damping": 0.2}
    grade(tmp_path, 26e9, 2000, {})
    grade(tmp_path / "n10000", 24e9, 10000, {"compression": {"strain_rate": 0.3}})
    grade(tmp_path / "n4000", 25e9, 4000, {})
    grade(tmp_path / "affine_damping0.2", 27e9, 2000, dict(affine))
    grade(tmp_path / "affine_damping0.2" / "n10000", 23e9, 10000, dict(affine, compression={"strain_rate": 0.6}))
    p = P.resolve(test="compression", n=10000)
    assert (p.young, p.strain_rate, p.size_note, p.calibration) == (24e9, 0.3, None, str(tmp_path / "n10000"))
    q = P.resolve(test="compression", n=10000, **affine)
    assert (q.young, q.strain_rate, q.size_note) == (23e9, 0.6, None) and (q.damping_frame, q.damping) == ("affine", 0.2)
    assert P.resolve(test="compression", preset="accurate").young == 25e9  # the accurate preset's n 4000
    other = P.resolve(test="compression", n=20000)
    assert other.young == 26e9 and "calibrated at n 2000, not at this run's n 20000" in other.size_note
    asked = P.resolve(test="compression", n=10000, calibration=str(tmp_path))
    assert asked.young == 26e9 and "not at this run's n 10000" in asked.size_note
    assert P.resolve(test="compression", n=10000, calibration="provisional").young == P.PROVISIONAL["C25"]["young"]
    # a run at n 10000 that does not load that n's calibration names the ones there are
    (tmp_path / "n10000" / "C25.json").unlink()
    bare = P.resolve(test="compression", n=10000)
    assert bare.young == 26e9 and bare.size_note.endswith("; a calibration of it at n 10000: --damping-frame affine --damping 0.2 "
                                                          f"({os.path.join(tmp_path.name, 'affine_damping0.2', 'n10000')})")


def test_transfer_set_moves_a_grade_as_the_reference_moved_between_its_calibrations(tmp_path):
    """By hand: the reference went from shape 1.0, Ec 30 GPa, T 5 MPa at n 2000 (fc' 30, ft 1.25, E 25) to shape 0.9,
    Ec 27 GPa, T 5.5 MPa at n 10000 on seeds 1-4 at 0.6/s and 0.2/s (fc' 29.4, ft 1.25, E 25.5). The grade at shape 0.95,
    Ec 20 GPa, T 4 MPa (fc' 20, ft 1.0, E 20) goes to shape 0.95 - 0.1 = 0.85, Ec 20 x 0.9 = 18 GPa, T 4 x 1.1 = 4.4 MPa,
    with the reference's model, n and seeds; expected fc' 20 x 0.98 = 19.6, ft 1.0, E 20 x 1.02 = 20.4.
    scripts/calibrate.py --transfer prints it and the command; a model that differs beyond the shape is refused."""
    import json
    import os
    import subprocess

    model = {"confinement_factor": 1.0, "damping": 0.2}
    ref0 = {"resolution": {"n": 2000, "seeds": list(range(1, 31))}, "material": {"young": 30e9, "tensile_strength": 5e6, "cohesion": 5e6},
            "model": model, "achieved": {"fc": 30.0, "ft": 1.25, "E": 25.0}}
    ref1 = {"resolution": {"n": 10000, "seeds": [1, 2, 3, 4]}, "material": {"young": 27e9, "tensile_strength": 5.5e6, "cohesion": 5.5e6},
            "model": dict(model, confinement_factor=0.9, compression={"strain_rate": 0.6}, brazilian={"strain_rate": 0.2}),
            "achieved": {"fc": 29.4, "ft": 1.25, "E": 25.5}}
    base = {"resolution": {"n": 2000, "seeds": list(range(1, 31))}, "material": {"young": 20e9, "tensile_strength": 4e6, "cohesion": 4e6},
            "model": dict(model, confinement_factor=0.95), "achieved": {"fc": 20.0, "ft": 1.0, "E": 20.0}}
    r = C.transfer_set(base, ref0, ref1, "confinement_factor")
    assert r["shape"] == pytest.approx(0.85, abs=1e-12) and r["young"] == pytest.approx(18e9, rel=1e-12)
    assert r["tensile_strength"] == pytest.approx(4.4e6, rel=1e-12) and r["n"] == 10000 and r["seeds"] == [1, 2, 3, 4]
    assert r["model"]["compression"] == {"strain_rate": 0.6} and r["model"]["brazilian"] == {"strain_rate": 0.2}
    assert r["predicted"]["fc"] == pytest.approx(19.6, rel=1e-12) and r["predicted"]["E"] == pytest.approx(20.4, rel=1e-12)
    with pytest.raises(ValueError, match="the grade's model but for confinement_factor"):
        C.transfer_set(dict(base, model=dict(base["model"], damping=0.4)), ref0, ref1, "confinement_factor")
    with pytest.raises(ValueError, match="at its n"):
        C.transfer_set(base, dict(ref0, resolution={"n": 4000, "seeds": [1]}), ref1, "confinement_factor")
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "C20.json").write_text(json.dumps(base))
    (tmp_path / "a" / "C25.json").write_text(json.dumps(ref0))
    (tmp_path / "b" / "C25.json").write_text(json.dumps(ref1))
    path = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "calibrate.py")
    run = lambda *args: subprocess.run(["/usr/bin/python3", path, "--grades", "C20", *args], capture_output=True, text=True, timeout=120)
    out = run("--shape", "confinement_factor", "--transfer", f"{tmp_path / 'a'},{tmp_path / 'b'}", "--reference", "C25")
    assert out.returncode == 0, out.stderr
    assert "C20: confinement_factor 0.8500, young 1.8e+10, T 4400000.0" in out.stdout and "fc' 19.60, ft 1.000, E 20.40" in out.stdout
    assert "--n 10000 --seeds 1,2,3,4 --young0 1.8e+10 --tensile0 4400000.0 --model '" in out.stdout
    assert '"compression": {"strain_rate": 0.6}' in out.stdout and '"confinement_factor": 0.85' in out.stdout
    out = run("--transfer", f"{tmp_path / 'a'},{tmp_path / 'b'}", "--reference", "C25")
    assert out.returncode != 0 and "--transfer takes two folders, FOLDER0,FOLDER1, and goes with --reference" in out.stderr
    out = run("--shape", "confinement_factor", "--transfer", f"{tmp_path / 'b'},{tmp_path / 'a'}", "--reference", "C25")
    assert out.returncode != 0 and "--transfer C20:" in out.stderr and "C20.json" in out.stderr  # no C20 in b
    out = run("--reference", "C25")
    assert out.returncode != 0 and "--reference goes with --transfer" in out.stderr


def test_a_calibration_of_some_grades_keeps_the_other_grades_rows_of_the_folders_table():
    """table_md with the previous table.md: C25's row stays under its own command, C20's old row is replaced by the
    new one, under the new command."""
    old = ("`calibrate.py --grades C25 --x`\n\n| grade | fc' target | ... |\n|---|---|\n| C25 | 29.08 | 28.81 | row25 |\n\n"
           "`calibrate.py --grades C20 --old`\n\n| grade | fc' target | ... |\n|---|---|\n| C20 | 22.08 | 30.00 | row20 |\n")
    new = {"grade": "C20", "target": {"fc_MPa": 22.08, "ft_MPa": 1.12, "E_GPa": 22.1}, "achieved": {"fc": 22.0, "ft": 1.12, "E": 22.1},
           "error_pct": {"fc": -0.4, "ft": 0.0, "E": 0.0}, "seed_spread_pct": {"fc": 5.0, "ft": 2.0, "E": 1.0}, "model": {},
           "runs": 8, "wall_s": 100.0}
    text = C.table_md([new], "calibrate.py --grades C20 --new", old)
    lines = text.splitlines()
    assert lines[0] == "`calibrate.py --grades C25 --x`" and "| C25 | 29.08 | 28.81 | row25 |" in lines
    assert "row20" not in text and "--old" not in text
    assert lines.index("`calibrate.py --grades C20 --new`") > lines.index("| C25 | 29.08 | 28.81 | row25 |")
    assert lines[-1].startswith("| C20 | 22.08 | 22.00 | -0.4 |")
    assert C.table_md([new], "cmd") == C.table_md([new], "cmd", "")  # no previous table: the run's own


def test_a_step_can_take_its_slope_from_another_grades_measurements(tmp_path):
    """scripts/calibrate.py --predict P0,P1 --base B --reference C25: C20's base in B stepped by the slope of C25's two
    measurements in P0 and P1. By hand, as in the step_set test above: fc' x 1.21 from shape 1.0 to 1.1 (ft, E flat), the
    base at 1.1 with fc'/ft 1.1 x the target's: the step goes to 1.05, T 3.6 MPa, Ec 24 GPa x 24/25 = 23.04 GPa. Without
    --reference the step looks for C20's own measurements."""
    import json
    import os
    import subprocess

    base = {"resolution": {"n": 10000, "seeds": [1, 2, 3, 4]}, "material": {"young": 24e9, "tensile_strength": 3e6, "cohesion": 3e6},
            "model": {"confinement_factor": 1.1, "damping": 0.2}, "achieved": {"fc": 26.4, "ft": 1.0, "E": 25.0},
            "target": {"fc_MPa": 28.8, "ft_MPa": 1.2, "E_GPa": 24.0, "fc_over_ft": 24.0}}
    mat = {"young": 30e9, "tensile_strength": 5e6}
    at = [{"resolution": {"seeds": [1, 2]}, "material": mat, "model": {"confinement_factor": x, "damping": 0.2},
           "per_seed": {"fc": fc, "ft": [1.0, 1.0], "E": [25.0, 25.0]}} for x, fc in ((1.0, [24, 26]), (1.1, [30.25, 30.25]))]
    for d, name, doc in (("b", "C20", base), ("p0", "C25", at[0]), ("p1", "C25", at[1])):
        (tmp_path / d).mkdir()
        (tmp_path / d / f"{name}.json").write_text(json.dumps(doc))
    path = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "calibrate.py")
    run = lambda *args: subprocess.run(["/usr/bin/python3", path, "--grades", "C20", "--shape", "confinement_factor", "--predict",
                                        f"{tmp_path / 'p0'},{tmp_path / 'p1'}", "--base", str(tmp_path / "b"), *args],
                                       capture_output=True, text=True, timeout=120)
    out = run("--reference", "C25")
    assert out.returncode == 0, out.stderr
    assert "C20: confinement_factor 1.0500, young 2.304e+10, T 3600000.0" in out.stdout and "fc' 28.80, ft 1.200, E 24.00" in out.stdout
    out = run()
    assert out.returncode != 0 and "--predict C20:" in out.stderr and "C20.json" in out.stderr


def test_runs_made_by_jobs_at_once_are_the_runs_one_at_a_time_makes(tmp_path):
    """calibrate.run_many with jobs 2 (scripts/calibrate.py --jobs 2) makes the runs not kept yet in two worker processes
    of one thread each, and returns them in the order asked. They are the runs a -j1 process makes one at a time
    (scripts/calibrate.py without --jobs), step for step; a kept run is not made again."""
    import json
    import os
    import subprocess
    import sys

    setup = C.Setup(n=300)
    fields = [setup.fields(t, 1, 30e9, 5e6) for t in ("brazilian", "compression")]
    made = C.run_many(fields, str(tmp_path / "jobs"), jobs=2)
    assert [r["ft_MPa"] is None for r in made] == [False, True] and [r["threads"] for r in made] == [1, 1]
    one_at_a_time = ("import json, sys; from yade_concrete import boot; boot.boot(); from yade_concrete import calibrate as C; "
                     "print(json.dumps(C.run_many(json.loads(sys.argv[1]), sys.argv[2])))")
    out = subprocess.run([sys.executable, "-c", one_at_a_time, json.dumps(fields), str(tmp_path / "serial")], check=True, capture_output=True,
                         text=True, env=dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=os.path.dirname(C.HERE)))
    serial = json.loads(out.stdout.strip().splitlines()[-1])
    timeless = lambda runs: [{k: v for k, v in r.items() if not k.startswith("wall")} for r in runs]
    assert timeless(made) == timeless(serial) and made[1]["steps"] > 1000
    assert C.run_many(fields[::-1], str(tmp_path / "jobs"), jobs=2) == made[::-1]  # read back, nothing run


def test_a_failed_run_among_jobs_is_named_and_the_others_are_kept(tmp_path):
    """Two bad runs among three made at once: each is named with its error, and the good one is kept (a rerun resumes)."""
    setup = C.Setup(n=300)
    good = setup.fields("brazilian", 1, 30e9, 5e6)
    bad = [dict(good, strain_rate=-1.0), dict(good, n=0)]
    with pytest.raises(RuntimeError, match=r"2 of 3 runs failed") as e:
        C.run_many([bad[0], good, bad[1]], str(tmp_path), jobs=2)
    assert "strain_rate (--strain-rate) must be a finite positive number, got -1.0" in str(e.value) and "n (--n) = 0" in str(e.value)
    assert C.kept_one(good, str(tmp_path))["ft_MPa"] > 0 and C.kept_one(bad[0], str(tmp_path)) is None
    with pytest.raises(P.ParamError, match="jobs 0"):
        C.run_many([good], str(tmp_path), jobs=0)


def test_workers_of_jobs_die_with_the_calibration(tmp_path):
    """A calibration killed while its --jobs workers run leaves none running (each dies with it: distributed.die_with_parent)
    and keeps no run of theirs."""
    import json
    import os
    import signal
    import subprocess
    import sys
    import time

    setup = C.Setup(n=300)
    fields = [setup.fields(t, 1, 31e9, 5e6) for t in ("brazilian", "compression")]
    parent = "import json, sys; from yade_concrete import calibrate as C; C.run_many(json.loads(sys.argv[1]), sys.argv[2], jobs=2)"
    p = subprocess.Popen([sys.executable, "-c", parent, json.dumps(fields), str(tmp_path)], env=dict(os.environ, PYTHONPATH=os.path.dirname(C.HERE)))
    workers = lambda: subprocess.run(["pgrep", "-f", f"run_one.* {tmp_path}$"], capture_output=True, text=True).stdout.split()
    for _ in range(100):  # until both workers run
        if len(workers()) == 2:
            break
        time.sleep(0.1)
    assert len(workers()) == 2
    p.send_signal(signal.SIGTERM)
    p.wait()
    for _ in range(50):
        if not workers():
            break
        time.sleep(0.1)
    assert workers() == [] and not any(C.kept_one(f, str(tmp_path)) for f in fields)
