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
