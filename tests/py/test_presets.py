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
