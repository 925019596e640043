"""Density scaling is rate scaling in this model (issue 7's sweep lists "density scaling if you use it").

No force of the law depends on a velocity: the contact forces depend on positions (overlap, incremental shear) and
Cundall's damping, eq. (9), on |F| and the sign of v only. Multiplying every mass by s^2 and dividing the platens'
rate by s then leaves the trajectory in terms of strain unchanged: the P-wave time step grows by s (dt ~ sqrt(m/k)),
every velocity shrinks by s, so every step moves each body by the same distance. With s = 2 (density x 4) every one
of those factors is a power of two, exact in floating point, so the two runs agree bit for bit at -j1 (the launcher's
default; -j2 sums forces in a varying order): same steps, same peak, same modulus. Density scaling would save nothing
here over a faster rate, which is why the scenes do not offer it (bench/README.md, session 17)."""
import json
import os
import subprocess
import tempfile

import pytest

from yade_concrete import boot

LAUNCHER = os.path.join(boot.build_dir(), "yade-concrete")
ENV = {k: v for k, v in os.environ.items() if k not in ("YADE_PREFIX", "PYTHONPATH")}


@pytest.mark.parametrize("test,key", [("compression", "fc_MPa"), ("brazilian", "ft_MPa")])
def test_four_times_the_density_at_half_the_rate_is_the_same_run(test, key):
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for density, rate in ((2340, 1), (4 * 2340, 0.5)):
            d = os.path.join(tmp, f"rho{density}")
            r = subprocess.run([LAUNCHER, "-n", "-x", os.path.join(boot.REPO, "scripts", f"{test}.py"), "--calibration", "provisional",
                                "--n", "300", "--seed", "1", "--density", str(density), "--strain-rate", str(rate), "--no-plots", "--out", d],
                               env=ENV, capture_output=True, text=True, timeout=600)
            assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
            with open(os.path.join(d, "summary.json")) as f:
                out.append(json.load(f))
    a, b = out
    assert b["dt"] == 2 * a["dt"]
    assert b["steps"] == a["steps"] and b[key] == a[key]
    if test == "compression":
        assert b["E_GPa"] == a["E_GPa"]
