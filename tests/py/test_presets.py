"""Presets (issue 7): fast / balanced / accurate, balanced the default; what they set and what still wins."""
import pytest

from yade_concrete import params as P


@pytest.mark.parametrize("test", P.TESTS)
def test_default_is_balanced(test):
    p = P.resolve(test=test)
    for k, v in P.PRESETS["balanced"][test].items():
        assert getattr(p, k) == v, k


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
    import importlib.util
    import os

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "scripts", "bench_scaling.py")
    spec = importlib.util.spec_from_file_location("bench_scaling", path)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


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


def test_a_larger_specimen_gets_the_preset_rate_scaled_by_the_measured_exponent():
    # balanced: 1/s at n 2000; at n 10000 1/s was +5.3 % on fc' (bench/tradeoff/quasi_static.md), the rule gives
    # 5^-0.452 = exp(-0.452 ln 5) = 0.4831 /s; accurate (0.25/s at n 4000) at n 10000: 0.25 * 2.5^-0.452 = 0.1652 /s
    assert P.QS_RATE_EXPONENT["compression"] == -0.452
    p = P.resolve(test="compression", n=10000)
    assert p.strain_rate == 0.483 and "scaled to n 10000" in p.strain_rate_source
    assert P.resolve(test="compression", preset="accurate", n=10000).strain_rate == 0.165
    # splitting: its own exponent (bench/tradeoff/quasi_static_brazilian.md), 5^-0.358 = 0.5620 /s
    assert P.QS_RATE_EXPONENT["brazilian"] == -0.358
    assert P.resolve(test="brazilian", n=10000).strain_rate == 0.562
    # the lab cylinder: 0.6 (pi/4) D^2 (2D) / (4/3 pi R^3) = 0.225 * 75^3 = 94,922 spheres; (94922 / 2000)^-0.452 = 0.1747
    assert P.resolve(test="compression", preset="lab").strain_rate == 0.175


def test_a_smaller_specimen_and_an_explicit_rate_keep_their_rate():
    assert P.resolve(test="compression", n=1000).strain_rate == 1.0  # never faster than measured at the preset's n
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
    # params.QS_RATE_EXPONENT holds the fit of the kept study (scripts/tradeoff.py --quasi-static --tests <test>)
    import json
    import os

    from yade_concrete import tradeoff as T

    path = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "tradeoff", T.qs_name(test) + ".json")
    with open(path) as f:
        qs = {int(n): v for n, v in json.load(f).items()}
    assert P.QS_RATE_EXPONENT[test] == pytest.approx(T.qs_rate_exponent(qs), abs=5e-4)


def _qs_rec(n, rate, seed, fc):
    from yade_concrete import tradeoff as T

    return {"test": "compression", "fields": dict(T.BASE, n=n, strain_rate=rate), "seed": seed, "fc_MPa": fc, "steps": 1000 / rate, "wall_s": 1.0 / rate}


def test_quasi_static_rate_is_the_fastest_within_the_tolerance_of_the_slowest():
    # n 2000: means 30.0, 30.3, 30.9, 31.5 -> +0, +1, +3, +5 % against 0.25/s: q = 0.5 (1/s is 3 % off);
    # n 4000: +0, +1.5, -0.5, +2.5 %: 1/s is back within 2 % but 2/s is not: q = 1; seed 2 of n 2000 lacks the
    # 2/s run, so n 2000 averages seed 1 alone (paired means: the same packings at every rate)
    from yade_concrete import tradeoff as T

    recs = [_qs_rec(2000, r, 1, fc) for r, fc in zip(T.QS_RATES, (30.0, 30.3, 30.9, 31.5))]
    recs += [_qs_rec(2000, r, 2, 99.0) for r in T.QS_RATES[:3]]
    recs += [_qs_rec(4000, r, s, fc) for s in (1, 2) for r, fc in zip(T.QS_RATES, (20.0, 20.3, 19.9, 20.5))]
    recs += [_qs_rec(10000, 1.0, 1, 30.0)]  # no slowest rate yet: n 10000 left out
    recs += [_qs_rec(1000, r, 1, 30.0) for r in (0.25, 1.0)]  # 0.5/s not run yet: no answer, though 1/s is within
    qs = T.quasi_static(recs)
    assert sorted(qs) == [1000, 2000, 4000]
    assert qs[1000]["rate"] is None
    assert qs[2000]["seeds"] == [1] and qs[2000]["rate"] == 0.5
    assert qs[2000]["rates"][1.0]["diff_pct"] == pytest.approx(3.0)
    assert qs[4000]["seeds"] == [1, 2] and qs[4000]["rate"] == 1.0
    assert qs[4000]["rates"][2.0]["diff_pct"] == pytest.approx(2.5)


def test_scaling_bench_measured_rates_missing_file_is_named(tmp_path):
    m = _bench_scaling()
    with pytest.raises(SystemExit, match="tradeoff.py --quasi-static"):
        m.measured_rates(str(tmp_path / "none.json"))
    p = tmp_path / "qs.json"
    p.write_text('{"2000": {"rate": 1.0}, "10000": {"rate": 0.5}}')
    assert m.measured_rates(str(p)) == {2000: 1.0, 10000: 0.5}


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
