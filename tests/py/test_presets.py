"""Presets (issue 7): fast / balanced / accurate, balanced the default; what they set and what still wins."""
import pytest

from conftest import load_script
from yade_concrete import params as P


@pytest.mark.parametrize("test", P.TESTS)
def test_default_is_balanced(test):
    p = P.resolve(test=test, calibration="provisional")
    for k, v in P.PRESETS["balanced"][test].items():
        assert getattr(p, k) == v, k
    # a calibrated grade too, but at a constant rate (as it was calibrated) in the tests where a fast start moved its
    # strength (test_loading.py), and at the rate it was calibrated at where its model holds one (session 24: the
    # default grades at 0.5/s in both tests, at their calibrated n)
    q = P.resolve(test=test)
    held = P.for_test(P._calibration(q.grade)["model"], test)
    for k, v in P.PRESETS["balanced"][test].items():
        constant = k == "fast_start" and q.calibrated and test not in P.CALIBRATED_FAST_START_TESTS
        assert getattr(q, k) == (1.0 if constant else held.get(k, v)), k


@pytest.mark.parametrize("test", P.TESTS)
def test_presets_order_cost(test):
    # fast is cheaper than balanced, balanced cheaper than accurate: particles / (dt_safety * rate) ~ particle-steps
    def cost(name):
        f = P.PRESETS[name][test]
        return f["n"] / (f["dt_safety"] * f["strain_rate"])

    assert cost("fast") < cost("balanced") < cost("accurate")


def test_explicit_values_win_over_the_preset():
    p = P.resolve(test="compression", preset="accurate", n=700, damping=0.3)
    assert (p.n, p.damping) == (700, 0.3)
    assert p.dt_safety == P.PRESETS["accurate"]["compression"]["dt_safety"]


def test_lab_preset_is_the_150mm_cylinder():
    p = P.resolve(test="compression", preset="lab")
    assert p.diameter == 0.150 and p.n is None
    assert P.estimate_n(p) > 50000  # ~0.6 * (pi/4) 0.15^2 * 0.3 / (4/3 pi 0.002^3) ~ 95,000


def test_unknown_preset_is_named():
    with pytest.raises(P.ParamError, match="unknown preset 'quick'.*fast, balanced, accurate"):
        P.resolve(preset="quick")


def _bench_scaling():
    return load_script("bench_scaling")


def test_scaling_bench_rate_keeps_the_loading_a_fixed_multiple_of_the_transit_time():
    # r(N) D(N) constant with D ~ N^(1/3): 8x the spheres, half the rate; 2000 spheres run at rate0
    m = _bench_scaling()
    assert m.rate(2000, 1.0) == 1.0
    assert m.rate(16000, 1.0) == 0.5
    assert m.rate(250, 0.5) == 1.0


def test_scaling_bench_exponents_of_hand_made_power_laws():
    # wall = 1e-6 N^1.5 with steps = 100 N^(1/3): the slopes are 1.5, 1/3 and 1.5 - 1/3 = 7/6 exactly;
    # two repeats per size, the median taken (the second repeat 3x slower at n 4000: median = their mean)
    m = _bench_scaling()
    runs = []
    for n in (1000, 2000, 4000, 10000):
        steps = 100 * n ** (1 / 3)
        for slow in (1.0, 3.0 if n == 4000 else 1.0):
            runs.append({"n": n, "threads": 1, "n_particles": n, "steps": steps, "wall_s": 1e-6 * n ** 1.5 * slow, "fc_MPa": 30.0,
                         "strain_rate": m.rate(n, 1.0)})
    rows, exps = m.summarize(runs)
    assert [r["n"] for r in rows] == [1000, 2000, 4000, 10000]
    assert rows[2]["wall_s"] == pytest.approx(1e-6 * 4000 ** 1.5 * 2.0)
    xs = [1000, 2000, 4000, 10000]
    ys = [1e-6 * n ** 1.5 * (2.0 if n == 4000 else 1.0) for n in xs]
    assert exps[1]["steps"] == pytest.approx(1 / 3)
    assert exps[1]["wall_s"] == pytest.approx(m.slope(xs, ys))
    assert m.slope(xs, [1e-6 * n ** 1.5 for n in xs]) == pytest.approx(1.5)
    assert exps[1]["ms_per_step"] == pytest.approx(exps[1]["wall_s"] - 1 / 3)


def test_scaling_bench_keeps_the_body_orders_apart():
    # --body-orders packing,sweep: each order its own rows and exponents. packing: wall = 10 s x (N/1000)^1.5, sweep:
    # 64 s instead of 80 at 4,000 spheres -> exponents log(80 / 10) / log(4) = 1.5 and log(64 / 10) / log(4) = 1.339
    import math

    m = _bench_scaling()
    runs = [{"n": n, "threads": 1, "n_particles": n, "steps": 100, "wall_s": w, "fc_MPa": 30.0, "strain_rate": 1.0, "body_order": o}
            for o, walls in (("packing", (10.0, 80.0)), ("sweep", (10.0, 64.0))) for n, w in zip((1000, 4000), walls)]
    rows, exps = m.summarize(runs)
    assert [(r["body_order"], r["n"]) for r in rows] == [("packing", 1000), ("packing", 4000), ("sweep", 1000), ("sweep", 4000)]
    assert exps["1 packing"]["wall_s"] == pytest.approx(1.5)
    assert exps["1 sweep"]["wall_s"] == pytest.approx(math.log(6.4) / math.log(4))
    assert "| -j1 sweep | 4000 |" in m.table(rows, exps) and "-j1 sweep: wall ~ N^1.34" in m.table(rows, exps)


def test_scaling_bench_keeps_the_variants_apart():
    # --body-orders sweep --potential-pairs keep,drop: rows and exponents for "sweep keep" and "sweep drop". keep: wall
    # 10 s -> 80 s from 1,000 to 4,000 spheres (N^1.5); drop: 8 s -> 72 s, log(9) / log(4) = 1.585
    import math

    m = _bench_scaling()
    runs = [{"n": n, "threads": 2, "n_particles": n, "steps": 100, "wall_s": w, "fc_MPa": 30.0, "strain_rate": 1.0, "body_order": "sweep",
             "potential_pairs": q} for q, walls in (("keep", (10.0, 80.0)), ("drop", (8.0, 72.0))) for n, w in zip((1000, 4000), walls)]
    rows, exps = m.summarize(runs)
    assert [(m.variant(r), r["n"]) for r in rows] == [("sweep drop", 1000), ("sweep drop", 4000), ("sweep keep", 1000), ("sweep keep", 4000)]
    assert rows[0]["potential_pairs"] == "drop" and rows[0]["body_order"] == "sweep"
    assert exps["2 sweep keep"]["wall_s"] == pytest.approx(1.5)
    assert exps["2 sweep drop"]["wall_s"] == pytest.approx(math.log(9) / math.log(4))
    assert "-j2 sweep drop | 1000 |" in m.table(rows, exps)


def test_scaling_bench_variants_default_to_the_scenes_own_and_refuse_bad_ones():
    m = _bench_scaling()
    assert m.parse_variants(None, None) == [(None, None, None)]  # no option: the scenes' auto, one variant
    assert m.parse_variants("sweep", "keep,drop") == [("sweep", "keep", None), ("sweep", "drop", None)]
    assert m.parse_variants(None, "drop") == [(None, "drop", None)]
    assert m.parse_variants(None, None, "concrete,yade") == [(None, None, "concrete"), (None, None, "yade")]
    for orders, pairs, integrators in (("spatial", None, None), ("sweep,sweep", None, None), (None, "prune", None), (None, None, "verlet")):
        with pytest.raises(SystemExit, match="distinct ones of"):
            m.parse_variants(orders, pairs, integrators)


def test_scaling_bench_table_only_reads_a_kept_benchmark_for_the_sizes_asked(tmp_path):
    """--table-only: no runs; the exponents of the sizes in --n only. Two sizes whose wall times are 10 and 80 s at
    1,000 and 4,000 spheres in 100 and 200 steps: wall log(8) / log(4) = 1.5, steps log(2) / log(4) = 0.5, time per
    step 1.0 exactly; the third size, left out, would change them."""
    import json
    import subprocess
    import sys

    m = _bench_scaling()
    runs = [{"n": n, "threads": 1, "n_particles": n, "steps": k, "wall_s": w, "fc_MPa": 30.0, "strain_rate": 1.0}
            for n, k, w in ((1000, 100, 10.0), (4000, 200, 80.0), (8000, 300, 1000.0))]
    kept = tmp_path / "kept.json"
    kept.write_text(json.dumps({"runs": runs}))
    out = subprocess.run([sys.executable, m.__file__, "--table-only", str(kept), "--n", "1000,4000"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "-j1: wall ~ N^1.50 (steps N^0.50, time per step N^1.00)" in out.stdout and "| 8000 |" not in out.stdout
    bad = subprocess.run([sys.executable, m.__file__, "--table-only", str(kept), "--n", "1000"], capture_output=True, text=True)
    assert bad.returncode != 0 and "fewer than two sizes" in bad.stderr
    gone = subprocess.run([sys.executable, m.__file__, "--table-only", str(tmp_path / "none.json")], capture_output=True, text=True)
    assert gone.returncode != 0 and "not a kept benchmark's JSON (FileNotFoundError" in gone.stderr


def test_a_larger_specimen_gets_the_preset_rate_scaled_by_the_measured_exponent():
    # balanced: 1/s at n 2000; at n 10000 1/s was +6.4 % on fc' against 0.125/s (bench/tradeoff/quasi_static.md), the
    # rule gives 5^-0.598 = exp(-0.598 ln 5) = 0.3820 /s; accurate (0.25/s at n 4000) at n 10000:
    # 0.25 * 2.5^-0.598 = 0.1445 /s
    prov = dict(calibration="provisional")  # the preset's rate: a calibrated grade holds its own (below)
    assert P.QS_RATE_EXPONENT["compression"] == -0.598
    p = P.resolve(test="compression", n=10000, **prov)
    assert p.strain_rate == 0.382 and "scaled to n 10000" in p.strain_rate_source
    assert P.resolve(test="compression", preset="accurate", n=10000, **prov).strain_rate == 0.145
    # splitting: its own exponent (bench/tradeoff/quasi_static_brazilian.md), 5^-0.481 = 0.4611 /s
    assert P.QS_RATE_EXPONENT["brazilian"] == -0.481
    assert P.resolve(test="brazilian", n=10000, **prov).strain_rate == 0.461
    # the lab cylinder: 0.6 (pi/4) D^2 (2D) / (4/3 pi R^3) = 0.225 * 75^3 = 94,922 spheres; (94922 / 2000)^-0.598 = 0.0994
    assert P.resolve(test="compression", preset="lab", **prov).strain_rate == 0.0994


def test_a_calibrated_grade_scales_its_own_rate_and_the_lab_preset_keeps_it():
    """The default grades hold 0.5/s in both tests at n 2000 (session 24), and the same rule scales it: by hand 0.5 x
    5^-0.598 = 0.1910 and 0.5 x 5^-0.481 = 0.2306 /s at n 10000; the lab preset is a size, so it scales the grade's rate
    too: 0.5 x 47.461^-0.598 = 0.0497 /s for the 94,922-sphere cylinder, 0.5 x 11.865^-0.481 = 0.152 /s for its
    23,730-sphere splitting slice (0.225 x 75^3 / 4); a preset with a rate of its own (fast: 2/s) wins."""
    for grade in P.GRADES:
        cal = P._calibration(grade)
        assert all(P.for_test(cal["model"], t)["strain_rate"] == 0.5 for t in P.TESTS) and cal["n"] == 2000
        assert P.resolve(test="compression", grade=grade).strain_rate == 0.5
        p = P.resolve(test="compression", grade=grade, n=10000)
        assert p.strain_rate == 0.191 and f"{grade}'s calibrated 0.5/s at n 2000 scaled to n 10000" in p.strain_rate_source
        assert P.resolve(test="brazilian", grade=grade, n=10000).strain_rate == 0.231
        assert P.resolve(test="compression", grade=grade, preset="lab").strain_rate == 0.0497
        assert P.resolve(test="brazilian", grade=grade, preset="lab").strain_rate == 0.152
        assert P.resolve(test="compression", grade=grade, preset="fast").strain_rate == 2.0


def test_a_smaller_specimen_and_an_explicit_rate_keep_their_rate():
    prov = dict(calibration="provisional")
    assert P.resolve(test="compression", n=1000, **prov).strain_rate == 1.0  # never faster than measured at the preset's n
    assert P.resolve(test="compression", n=1000).strain_rate == 0.5  # the grade's own
    assert P.resolve(test="brazilian", preset="fast", n=500).strain_rate == 2.0
    p = P.resolve(test="compression", n=10000, strain_rate=0.7)
    assert p.strain_rate == 0.7 and p.strain_rate_source is None


def test_quasi_static_rate_exponent_is_the_log_log_slope():
    from yade_concrete import tradeoff as T

    # q halves from n 1000 to n 8000: slope ln(1/2) / ln 8 = -1/3; a size without q(n) is left out
    qs = {1000: {"rate": 1.0}, 8000: {"rate": 0.5}, 20000: {"rate": None}}
    assert T.qs_rate_exponent(qs) == pytest.approx(-1 / 3)
    assert T.qs_rate_exponent({1000: {"rate": 1.0}}) is None


@pytest.mark.parametrize("test", P.TESTS)
def test_the_rate_exponent_is_the_one_measured(test):
    # params.QS_RATE_EXPONENT holds the slope of the fit's rates of the kept study (scripts/tradeoff.py --quasi-static --tests <test>)
    import json
    import os

    from yade_concrete import tradeoff as T

    path = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "tradeoff", T.qs_name(test) + ".json")
    with open(path) as f:
        qs = {int(n): v for n, v in json.load(f).items()}
    assert P.QS_RATE_EXPONENT[test] == pytest.approx(T.qs_rate_exponent(qs, "fit_rate"), abs=5e-4)


def _qs_rec(n, rate, seed, fc):
    from yade_concrete import tradeoff as T

    return {"test": "compression", "fields": dict(T.BASE, n=n, strain_rate=rate), "seed": seed, "fc_MPa": fc, "steps": 1000 / rate, "wall_s": 1.0 / rate}


def test_quasi_static_rate_is_the_fastest_within_the_tolerance_of_the_slowest():
    # n 2000: means 30.0, 30.2, 30.9, 31.5 -> +0, +0.67, +3, +5 % against 0.25/s: q = 0.5 (1/s is 3 % off);
    # n 4000: +0, +1.5, -0.5, +2.5 %: 1/s is back within 2 % but 2/s is not: q = 1; seed 2 of n 2000 lacks the
    # 2/s run, so n 2000 averages seed 1 alone (paired means: the same packings at every rate)
    from yade_concrete import tradeoff as T

    r4 = (0.25, 0.5, 1.0, 2.0)
    recs = [_qs_rec(2000, r, 1, fc) for r, fc in zip(r4, (30.0, 30.2, 30.9, 31.5))]
    recs += [_qs_rec(2000, r, 2, 99.0) for r in r4[:3]]
    recs += [_qs_rec(4000, r, s, fc) for s in (1, 2) for r, fc in zip(r4, (20.0, 20.3, 19.9, 20.5))]
    recs += [_qs_rec(10000, 1.0, 1, 30.0)]  # no 0.25/s yet: n 10000 left out
    recs += [_qs_rec(1000, r, 1, 30.0) for r in (0.25, 1.0)]  # 0.5/s not run yet: no answer, though 1/s is within
    qs = T.quasi_static(recs)
    assert sorted(qs) == [1000, 2000, 4000]
    assert qs[1000]["rate"] is None
    assert qs[2000]["seeds"] == [1] and qs[2000]["rate"] == 0.5
    assert qs[2000]["rates"][1.0]["diff_pct"] == pytest.approx(3.0)
    assert qs[4000]["seeds"] == [1, 2] and qs[4000]["rate"] == 1.0
    assert qs[4000]["rates"][2.0]["diff_pct"] == pytest.approx(2.5)
    # 0.25 and 0.5/s differ by 1.5 % at n 4000 (more than half the 2 % tolerance), by 0.67 % at n 2000
    assert T.qs_unsettled(qs) == [4000]


def test_quasi_static_rate_of_a_size_with_a_slower_rate_is_against_that_rate():
    # n 20000 runs down to 0.125/s (tradeoff.QS_SLOWEST). Before that run: the table has the size, the answer waits
    # (it might fail the tolerance), and 0.5/s is +2 % against 0.25/s, so the peak has not stopped changing there.
    # With 0.125/s at 29.7 MPa: 0.25/s (30.0) is +1.01 %, 0.5/s (30.6) +3.03 %, so q = 0.25/s.
    from yade_concrete import tradeoff as T

    assert T.qs_rates(20000) == [0.125, 0.25, 0.5, 1.0, 2.0] and T.qs_rates(2000) == [0.25, 0.5, 1.0, 2.0]
    recs = [_qs_rec(20000, r, 1, fc) for r, fc in zip((0.25, 0.5, 1.0, 2.0), (30.0, 30.6, 31.5, 33.0))]
    qs = T.quasi_static(recs)
    assert qs[20000]["rate"] is None and qs[20000]["rates"][0.5]["diff_pct"] == pytest.approx(2.0)
    assert T.qs_unsettled(qs) == [20000]
    qs = T.quasi_static(recs + [_qs_rec(20000, 0.125, 1, 29.7)])
    assert qs[20000]["rate"] == 0.25
    assert qs[20000]["rates"][0.25]["diff_pct"] == pytest.approx(100 * (30.0 / 29.7 - 1))
    assert qs[20000]["rates"][0.5]["diff_pct"] == pytest.approx(100 * (30.6 / 29.7 - 1))
    assert T.qs_unsettled(qs) == [20000]  # 0.25/s is still +1.01 % against 0.125/s
    assert [p[1]["strain_rate"] for p in T.qs_points((1,), (20000,))][-1] == 0.125  # the slowest run last


def test_rate_fit_recovers_a_power_law_and_the_slowest_runs_offset():
    # strength = 30 + 2 r^0.75 at 0.125-2 /s: f0 30, p 0.75; the 0.125/s run is 2 x 0.125^0.75 = 0.2102 MPa above
    # f0, +0.701 %. A linear effect 30 + 1.5 r at 0.25-2 /s: p 1, the 0.25/s run +1.25 %. Three rates: no fit.
    from yade_concrete import tradeoff as T

    fit = T.qs_rate_fit({r: {"fc_MPa": 30 + 2 * r**0.75} for r in (0.125, 0.25, 0.5, 1.0, 2.0)}, "fc_MPa")
    assert fit["f0"] == pytest.approx(30, abs=1e-6) and fit["p"] == pytest.approx(0.75, abs=1e-6)
    assert fit["slowest_pct"] == pytest.approx(100 * 2 * 0.125**0.75 / 30, abs=1e-6)
    fit = T.qs_rate_fit({r: {"ft_MPa": 30 + 1.5 * r} for r in (0.25, 0.5, 1.0, 2.0)}, "ft_MPa")
    assert fit["p"] == pytest.approx(1.0, abs=1e-6) and fit["slowest_pct"] == pytest.approx(1.25, abs=1e-6)
    assert T.qs_rate_fit({r: {"fc_MPa": 30.0} for r in (0.25, 0.5, 1.0)}, "fc_MPa") is None


def test_fit_rate_is_where_the_fitted_strength_is_two_percent_above_the_slowest():
    # 30 + 2 r^0.75 from 0.125/s: f(0.125) = 30 + 2 x 0.125^0.75 = 30.42045; 2 % above it is 31.02886, reached at
    # r = (1.02886 / 2)^(1/0.75) = 0.41219 /s. A fit whose 2 % lies beyond the fastest rate run is capped there; no
    # rate effect (a <= 0): no rate.
    from yade_concrete import tradeoff as T

    row = {r: {"fc_MPa": 30 + 2 * r**0.75} for r in (0.125, 0.25, 0.5, 1.0, 2.0)}
    assert T.qs_fit_rate(row, T.qs_rate_fit(row, "fc_MPa")) == pytest.approx(0.41219, abs=5e-5)
    assert T.qs_fit_rate(row, {"f0": 30.0, "a": 0.01, "p": 1.0}) == 2.0
    assert T.qs_fit_rate(row, {"f0": 30.0, "a": -0.5, "p": 1.0}) is None
    assert T.qs_fit_rate(row, None) is None


def test_scaling_bench_measured_rates_missing_file_is_named(tmp_path):
    m = _bench_scaling()
    with pytest.raises(SystemExit, match="tradeoff.py --quasi-static"):
        m.measured_rates(str(tmp_path / "none.json"))
    p = tmp_path / "qs.json"
    p.write_text('{"2000": {"rate": 1.0}, "10000": {"rate": 0.5}}')
    assert m.measured_rates(str(p)) == {2000: 1.0, 10000: 0.5}
    # --rates fitted: the fit's rate, to 3 significant digits; a size without one is left out
    p.write_text('{"2000": {"rate": 1.0, "fit_rate": 1.11349}, "10000": {"rate": 0.5, "fit_rate": null}}')
    assert m.measured_rates(str(p), key="fit_rate") == {2000: 1.11}


def test_scaling_bench_reads_each_sizes_rate_from_the_first_study_that_has_it(tmp_path):
    """--studies A,B: the quasi-static study's sizes from A, a larger size that only B (scripts/crack_timing.py's
    quasi_static[...].json) has from B; a size in both keeps A's."""
    m = _bench_scaling()
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text('{"2000": {"rate": 2.0, "fit_rate": 2.744}, "20000": {"rate": 0.5, "fit_rate": 0.6249}}')
    b.write_text('{"20000": {"rate": 0.25, "fit_rate": 0.5}, "50000": {"rate": 0.25, "fit_rate": 0.42949}}')
    q, where = m.merged_rates([str(a), str(b)], key="fit_rate")
    assert q == {2000: 2.74, 20000: 0.625, 50000: 0.429}
    assert where == {2000: str(a), 20000: str(a), 50000: str(b)}
    with pytest.raises(SystemExit, match="none.json"):
        m.merged_rates([str(a), str(tmp_path / "none.json")])


def test_scaling_bench_extrapolates_a_rate_only_beyond_the_study_and_says_so():
    # --extrapolate: q = 1/s at n 2000, 0.5/s at n 16000; n 128000 = 8 x 16000 gets 0.5 x 8^e with alpha 0.2's affine
    # exponent e = -0.293: 0.5 x 0.5438 = 0.272/s; a size inside the study's range that it did not measure gets none
    m = _bench_scaling()
    q = {2000: 1.0, 16000: 0.5}
    got = m.study_rates(q, [2000, 4000, 128000], True, "affine", 0.2)
    assert got[2000][0] == 1.0 and got[4000] is None
    assert got[128000][0] == pytest.approx(0.272) and "n 16000's 0.5/s scaled" in got[128000][1]
    assert m.study_rates(q, [128000], False, "affine", 0.2)[128000] is None
    # `lab` is the 150 x 300 mm cylinder of R = 2 mm spheres: 5.30e-3 m^3 / 3.35e-8 m^3 = 158,000 sphere volumes, about
    # 95,000 spheres at a solid fraction of 0.6; run by its diameter, so that it is the lab preset's packing
    assert m.parse_sizes("2000,lab") == [2000, m.LAB_N] and 90000 < m.LAB_N < 100000
    assert m.size_args(m.LAB_N) == ["--diameter", "0.15"] and m.size_args(2000) == ["--n", "2000"]
    with pytest.raises(SystemExit, match="'labx' is neither a sphere count nor 'lab'"):
        m.parse_sizes("2000,labx")


def test_scaling_bench_times_the_splitting_test_at_its_own_studys_rates():
    """--test brazilian: scripts/brazilian.py, the splitting study's file and exponent, ft in the table. `lab` is then the
    lab cylinder's slice of length D/2, a quarter of the cylinder: about 94,900 / 4 = 23,700 spheres. Extrapolated from
    q = 0.5/s at n 16000 to n 128000 = 8 x 16000, alpha 0.2's splitting exponent gives 0.5 x 8^-0.630 = 0.1349 -> 0.135/s
    (compression's would give 0.5 x 8^-0.293 = 0.272/s)."""
    import os

    m = _bench_scaling()
    assert m.parse_sizes("lab", "brazilian") == [m.LAB_NS["brazilian"]] and abs(4 * m.LAB_NS["brazilian"] - m.LAB_N) < 0.02 * m.LAB_N
    assert m.size_args(m.LAB_NS["brazilian"], "brazilian") == ["--diameter", "0.15"] and m.size_args(m.LAB_N, "brazilian") == ["--n", str(m.LAB_N)]
    assert os.path.basename(m.rates_path("affine", 0.2, "brazilian")) == "quasi_static_brazilian_affine_damping0.2.json"
    got = m.study_rates({2000: 1.0, 16000: 0.5}, [128000], True, "affine", 0.2, "brazilian")[128000]
    assert got[0] == 0.135 and "(n/16000)^-0.63" in got[1]
    runs = [{"n": n, "threads": 1, "n_particles": n, "steps": 100, "wall_s": w, "ft_MPa": 3.8, "strain_rate": 1.0, "test": "brazilian"}
            for n, w in ((1000, 10.0), (4000, 80.0))]
    text = m.table(*m.summarize(runs))
    assert "| ft MPa |" in text and "| 3.80 |" in text and "fc'" not in text and "-j1: wall ~ N^1.50" in text


def test_scaling_bench_keeps_its_runs_after_every_run(tmp_path):
    # a stopped benchmark keeps what it measured: the file written after two of four runs holds them, marked
    # incomplete, with the exponent of their own sizes (wall 1 s at n 1000, 16 s at n 8000: 8^(4/3) = 16)
    import argparse
    import json

    m = _bench_scaling()
    out = tmp_path / "scaling.json"
    a = argparse.Namespace(out=str(out), rates="measured", repeats=1)
    runs = [{"n": n, "threads": 1, "n_particles": n, "steps": 10, "wall_s": w, "fc_MPa": 30.0, "strain_rate": 0.5} for n, w in ((1000, 1.0), (8000, 16.0))]
    m.save(a, runs, complete=False)
    d = json.loads(out.read_text())
    assert d["complete"] is False and len(d["runs"]) == 2
    assert d["exponents"]["1"]["wall_s"] == pytest.approx(4 / 3)
    assert not (tmp_path / "scaling.json.tmp").exists()


def test_default_bench_compares_the_default_command_against_other_options():
    # bench_default's row: the medians of each command's wall times (3, 5, 4 s -> 4 s; 2, 2, 3 s -> 2 s) and their ratio
    # against / default = 0.5; an empty --against is refused before any run
    import os
    import subprocess

    path = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "bench_default.py")
    m = load_script("bench_default")
    runs = [dict(test="compression", threads=1, against=ag, steps=s, wall_s=w, strength=29.0, fast_start=1.0)
            for ag, s, ws in ((False, 6000, (3.0, 5.0, 4.0)), (True, 2600, (2.0, 2.0, 3.0))) for w in ws]
    (row,) = m.summarize(runs)
    assert row["default"]["wall_s"] == 4.0 and row["against"]["wall_s"] == 2.0 and row["ratio"] == 0.5
    assert (row["default"]["steps"], row["against"]["steps"]) == (6000, 2600)
    r = subprocess.run(["/usr/bin/python3", path, "--tests", "brazilian", "--against", ""], capture_output=True, text=True)
    assert r.returncode != 0 and "--against is empty" in r.stderr
    # no test starts fast by default since session 24: without --tests there is nothing to compare against a constant rate
    r = subprocess.run(["/usr/bin/python3", path], capture_output=True, text=True)
    assert r.returncode != 0 and "give --tests" in r.stderr
