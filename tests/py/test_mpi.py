"""The scenes through YADE's MPI (yade.mpy, issue 9): `--mpi N` runs 1 master + N workers on loopback.

Independent answers: the serial builder's bond set (the parallel bonding must make exactly those bonds, across
borders too), the serial run of the same specimen (same curve in the elastic range up to round-off; fc' and E
within the scatter that a mere reordering of force sums gives, measured on -j2 against -j1), and the break events
(each bond once, although a bond across a border breaks on both workers).
"""
import csv
import json
import os
import signal
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAUNCHER = os.path.join(REPO, "build", "yade-concrete")

pytest.importorskip("mpi4py", reason="python3-mpi4py is not installed")
if not os.path.exists("/usr/bin/mpirun") and not os.path.exists("/usr/bin/orterun"):
    pytest.skip("openmpi-bin is not installed", allow_module_level=True)


def _run(tmp, test, out, extra, threads="-j1", timeout=240):
    from yade_concrete.mpi import OMPI_LOOPBACK

    env = dict(os.environ, **OMPI_LOOPBACK, OMPI_MCA_mpi_yield_when_idle="1")
    if "--mpi" not in extra:  # --mpi runs at a constant rate (without the preset's fast start): the serial reference too
        extra = extra + ["--fast-start", "1"]
    cmd = [LAUNCHER, threads, "-n", "-x", os.path.join(REPO, "scripts", f"{test}.py"), "--n", "300", "--seed", "1", "--out", out,
           "--no-plots", "--calibration", "provisional"] + extra  # the paper's law: a calibrated grade's confinement is not for MPI
    p = subprocess.Popen(cmd, cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, start_new_session=True)
    try:
        log, _ = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the MPI workers are in the same session
        log, _ = p.communicate()
        raise AssertionError(f"{' '.join(cmd)} timed out:\n{log[-3000:]}")
    assert p.returncode == 0, log[-3000:]
    with open(os.path.join(tmp, out, "summary.json")) as f:
        return json.load(f), log


def _series(folder):
    with open(os.path.join(folder, "series.csv")) as f:
        return list(csv.DictReader(f))


def test_compression_two_workers(tmp_path):
    """2 workers, the whole test: the parallel bonds are the serial builder's; each break counted once; fc' and E
    as the serial run's within the reordering scatter."""
    tmp = str(tmp_path)
    ser, _ = _run(tmp, "compression", "serial", ["--strain-rate", "2.0"])  # 4x the default rate: ~3,500 steps
    res, log = _run(tmp, "compression", "mpi2", ["--strain-rate", "2.0", "--mpi", "2"])
    m = res["mpi"]
    assert "a constant rate, without the balanced preset's fast start" in log and "fast_start" not in res
    assert m["workers"] == 2 and sum(m["spheres_per_worker"]) == 300
    assert m["bonds_serial"] == ser["bonds_initial"] == m["bonds_mpi"] and m["bonds_missing"] == 0 and m["bonds_extra"] == 0
    assert m["bonds_across_borders"] > 50  # the cut through the specimen crosses bonds; they exist on both workers
    # break events: each bond once (duplicates from the two sides of a border removed), the same step and mode on both sides
    with open(os.path.join(tmp, "mpi2", "events.csv")) as f:
        ev = list(csv.DictReader(f))
    pairs = [(int(e["id1"]), int(e["id2"])) for e in ev]
    assert len(pairs) == len(set(pairs)) == res["bonds_broken"] == res["bonds_broken_tension"] + res["bonds_broken_shear"]
    assert m["break_events_on_two_workers"] > 0 and m["break_events_two_workers_disagree"] == 0
    # damage.csv from the final positions and intact bonds gathered from the workers
    with open(os.path.join(tmp, "mpi2", "damage.csv")) as f:
        dmg = list(csv.DictReader(f))
    assert len(dmg) == 300 and sum(int(d["bonds_initial"]) for d in dmg) == 2 * res["bonds_initial"]
    # against the serial run: E (elastic, before breaks) closely; fc' within the reordering scatter (docs/distributed.md:
    # -j2 against -j1 moved ft by 4.5 % at this size)
    assert abs(res["E_GPa"] - ser["E_GPa"]) / ser["E_GPa"] < 0.01
    assert abs(res["fc_MPa"] - ser["fc_MPa"]) / ser["fc_MPa"] < 0.06
    assert "stress fell below" in res["stop_reason"]


@pytest.mark.parametrize("test,workers", [("compression", 1), ("brazilian", 2)])
def test_elastic_range_equals_serial(tmp_path, test, workers):
    """Before any bond breaks the curve is the serial one up to round-off (1e-4 relative: a one-step shift of the
    loading or a platen force counted twice would be 1e-2 or more), sampled at the same steps."""
    tmp = str(tmp_path)
    _run(tmp, test, "serial", ["--max-steps", "2000"])
    res, _ = _run(tmp, test, "mpi", ["--max-steps", "2000", "--mpi", str(workers)])
    a, b = _series(os.path.join(tmp, "mpi")), _series(os.path.join(tmp, "serial"))
    assert [r["step"] for r in a] == [r["step"] for r in b] and len(a) == 20
    for ra, rb in zip(a, b):
        assert int(ra["broken_total"]) == int(rb["broken_total"]) == 0
        for k in ("stress", "force_1", "force_2", "strain"):
            x, y = float(ra[k]), float(rb[k])
            assert abs(x - y) <= 1e-4 * abs(y), (ra["step"], k, x, y)
    # the gauge strain (particle bands) carries the specimen's vibration: relative to its largest value
    g = max(abs(float(r["strain_gauge"])) for r in b)
    for ra, rb in zip(a, b):
        assert abs(float(ra["strain_gauge"]) - float(rb["strain_gauge"])) <= 1e-3 * g, ra["step"]
    assert res["mpi"]["bonds_missing"] == 0 and res["mpi"]["bonds_extra"] == 0


KEPT_BOUNDS = """
import sys
from yade_concrete import scene
# rate 0.5/s (the loading this was measured at): 7000 steps reach ~1000 breaks before the collapse; deep in the
# collapse (1/s, the balanced default, same steps) new contacts appear in another order and round-off differs
t = scene.compression(n=300, seed=1, out=sys.argv[1], plots=False, strain_rate=0.5)
if sys.argv[2] == "keep":
    t.bo1.aabbEnlargeFactor = t.p.bond_range  # what --mpi does (docs/distributed.md, item 3)
scene.run(t, max_steps=int(sys.argv[3]))
"""


def test_bounds_kept_at_bond_range_change_nothing_serially(tmp_path):
    """--mpi keeps Bo1_Sphere_Aabb.aabbEnlargeFactor at the bond range after bonding (so that bonded copies stay);
    in a serial run that adds only virtual interactions: the run is the same bit for bit (-j1), breaks included."""
    script = tmp_path / "kept.py"
    script.write_text(KEPT_BOUNDS)
    for mode in ("default", "keep"):
        r = subprocess.run([LAUNCHER, "-j1", "-n", "-x", str(script), str(tmp_path / mode), mode, "7000"], cwd=tmp_path,
                           capture_output=True, text=True, timeout=240)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    a, b = _series(str(tmp_path / "default")), _series(str(tmp_path / "keep"))
    assert a == b and len(a) == 70 and int(a[-1]["broken_total"]) > 0
