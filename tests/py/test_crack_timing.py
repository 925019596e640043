"""measure.crack_timing (scripts/crack_timing.py): how a splitting peak arrives, on a series and break events made by hand."""
import math

import pytest

from conftest import load_script
from yade_concrete import measure

D, TRANSIT = 0.1, 2e-5  # disc diameter [m], wave transit [s]
CENTRE = (0.3, -0.2)  # the disc's centre (x, y): not at the origin, so that the measure must use it


def series():
    """Stress rising linearly 0.1 MPa per microsecond for 80 us (peak 8 MPa at t = 80 us), then falling; forces agree."""
    ts = [i * 1e-6 for i in range(0, 101, 5)]
    stress = [1e5 * t * 1e6 if t <= 80e-6 + 1e-12 else 8e6 - 2e5 * (t * 1e6 - 80) for t in ts]
    return dict(time=ts, stress=stress, force_1=stress, force_2=stress)


def events():
    """12 central breaks (0.01 m from the centre, inside D/4 = 0.025 m) at 12, 14, ..., 34 us; 5 breaks far from the
    centre (0.04 m away, off the loading plane) at 2-6 us; and 4 on the loading plane (x = centre), at y - centre y
    -0.045, -0.015 (the central ones' slab too), +0.035, +0.049 before the peak, and 1 after it."""
    t, x, y = [], [], []
    for k in range(12):
        t.append((12 + 2 * k) * 1e-6), x.append(CENTRE[0] + 0.01 * math.cos(k)), y.append(CENTRE[1] + 0.01 * math.sin(k))
    for k in range(5):
        t.append((2 + k) * 1e-6), x.append(CENTRE[0] + 0.04), y.append(CENTRE[1])
    for dy, tk in ((-0.045, 40e-6), (-0.015, 50e-6), (0.035, 60e-6), (0.049, 70e-6), (0.0, 90e-6)):
        t.append(tk), x.append(CENTRE[0]), y.append(CENTRE[1] + dy)
    return dict(time=t, x=x, y=y)


def test_central_crack_start_and_its_transits_to_the_peak_by_hand():
    r = measure.crack_timing(series(), events(), CENTRE, D, TRANSIT)
    assert math.isclose(r["t_peak"], 80e-6) and math.isclose(r["ft_MPa"], 8.0)
    # central: the 12 ring breaks, plus the plane's dy -0.015 (50 us) and dy 0 (90 us, after the peak): the 10th by time is 30 us
    assert math.isclose(r["t_centre"], 30e-6)
    assert math.isclose(r["stress_at_centre_MPa"], 3.0) and math.isclose(r["stress_at_centre_share"], 3.0 / 8.0)
    assert math.isclose(r["centre_to_peak_transits"], 50e-6 / TRANSIT)  # 2.5
    assert r["breaks_at_peak"] == 12 + 5 + 4
    assert math.isclose(r["central_share_at_peak"], 13 / 21)


def test_no_central_crack_before_the_peak_gives_none():
    ev = events()
    late = dict(time=[t + 60e-6 if t >= 12e-6 else t for t in ev["time"]], x=ev["x"], y=ev["y"])  # central breaks at 72-94 us
    r = measure.crack_timing(series(), late, CENTRE, D, TRANSIT)
    assert r["t_centre"] is None and r["centre_to_peak_transits"] is None


def test_a_series_without_a_peak_is_named():
    s = series()
    s["force_2"] = [2 * f + 1 for f in s["force_1"]]  # the platens never agree
    with pytest.raises(ValueError, match="no peak"):
        measure.crack_timing(s, events(), CENTRE, D, TRANSIT)


def test_rate_effect_in_transit_units_by_hand():
    """Two sizes, two rates each: the effect against each size's slowest, x = rate transit / (the slowest's peak strain),
    k = effect / (x - the slowest's x)."""
    m = load_script("crack_timing")
    rec = lambda n, rate, ft, eps, T: dict(damping_frame="affine", damping=0.2, n_particles=n, seed=1, strain_rate=rate, ft_MPa=ft,
                                         eps_peak=eps, transit_s=T)
    a, b = rec(1000, 0.5, 4.0, 1e-3, 2e-5), rec(1000, 4.0, 4.4, 1.2e-3, 2e-5)
    c, d = rec(8000, 0.5, 4.0, 1e-3, 4e-5), rec(8000, 4.0, 4.8, 1.1e-3, 4e-5)
    e = m.rate_effect([a, b, c, d])
    assert e[id(a)]["k"] is None and math.isclose(e[id(a)]["x"], 0.5 * 2e-5 / 1e-3)
    # k: the effect over x less the slowest's x (0.01 and 0.02)
    assert math.isclose(e[id(b)]["effect_pct"], 10.0) and math.isclose(e[id(b)]["x"], 0.08) and math.isclose(e[id(b)]["k"], 0.10 / 0.07)
    assert math.isclose(e[id(d)]["effect_pct"], 20.0) and math.isclose(e[id(d)]["x"], 0.16) and math.isclose(e[id(d)]["k"], 0.20 / 0.14)


def test_fit_table_reads_the_quasi_static_rate_of_a_size_by_hand():
    """ft = 4 + 0.1 rate (MPa) at four rates: the fit is that line, 2 % above its value at 0.25/s (4.025) at
    (4.025 x 1.02 - 4) / 0.1 = 1.055/s; the scenes' rule from a study's 0.625/s at n 20000 to n 50000:
    0.625 x 2.5^-0.630 = 0.351/s (3 digits); the slowest run 0.025 / 4 = +0.6 % above the fit's zero-rate ft; a size
    with three rates has no row."""
    m = load_script("crack_timing")
    rec = lambda n, rate: dict(damping_frame="affine", damping=0.2, n_particles=n, D_mm=192.0, H_mm=96.0, seed=1, strain_rate=rate, steps=1000,
                               ft_MPa=4.0 + 0.1 * rate, eps_peak=1e-3, transit_s=4e-5)
    recs = [rec(50000, r) for r in (0.25, 0.5, 1.0, 2.0)] + [rec(8000, r) for r in (0.25, 1.0, 4.0)]
    t = m.fit_table(recs, {"20000": {"fit_rate": 0.625}})
    rows = [line for line in t.splitlines()[2:]]
    assert len(rows) == 1 and rows[0].startswith("| 50000 |")
    rate, x = (float(v) for v in rows[0].split("|")[5].split(","))
    assert math.isclose(rate, 1.055, abs_tol=1e-3) and math.isclose(x, 1.055 * 4e-5 / 1e-3, abs_tol=1e-4)
    assert rows[0].split("|")[6].strip() == "+0.6"  # 0.025 / 4.0: the slowest run above the fit's zero-rate ft, %
    assert rows[0].split("|")[7].strip() == "0.351"


def test_quasi_static_rate_of_the_seeds_mean_by_hand():
    """Seeds 1 and 2 at 0.25-2/s, ft = 4.0 / 4.2 + 0.1 rate; seed 3 at three of those rates only; a whole cylinder
    (L = 2 D) at the same rates. The seeds' mean is 4.1 + 0.1 rate over seeds 1-2 (seed 3 lacks 2/s): 4.125 MPa at
    0.25/s, +0.61 / +1.82 / +4.24 % at 0.5 / 1 / 2 /s, so the grid's quasi-static rate is 1/s and the fit's
    (4.125 x 1.02 - 4.1) / 0.1 = 1.075/s, at x = 1.075 x 4.5e-5 / 1e-3 (the seeds' mean transit 4.5e-5 s). Each seed
    alone: (4.025 x 1.02 - 4) / 0.1 = 1.055 and (4.225 x 1.02 - 4.2) / 0.1 = 1.095/s; the table has both and the
    mean's row; the cylinder has none."""
    m = load_script("crack_timing")

    def rec(seed, rate, H=96.0):
        return dict(damping_frame="affine", damping=0.2, n_particles=50000, D_mm=192.0, H_mm=H, seed=seed, strain_rate=rate, steps=1000 / rate,
                    ft_MPa=(4.0 if seed != 2 else 4.2) + 0.1 * rate, eps_peak=1e-3, transit_s=4e-5 if seed == 1 else 5e-5)

    rates = (0.25, 0.5, 1.0, 2.0)
    recs = [rec(s, r) for s in (1, 2) for r in rates] + [rec(3, r) for r in rates[:3]] + [rec(1, r, H=384.0) for r in rates]
    q = m.quasi_static(recs)
    assert list(q) == [("affine", 0.2)] and list(q[("affine", 0.2)]) == [50000]
    v = q[("affine", 0.2)][50000]
    assert v["seeds"] == [1, 2] and v["rate"] == 1.0 and math.isclose(v["L_mm"], 96.0)
    assert math.isclose(v["rates"][0.25]["ft_MPa"], 4.125) and math.isclose(v["rates"][2.0]["diff_pct"], 100 * (4.3 / 4.125 - 1))
    assert math.isclose(v["fit_rate"], 1.075, abs_tol=1e-3) and math.isclose(v["x"], 1.075 * 4.5e-5 / 1e-3, abs_tol=1e-4)
    rows = m.fit_table(recs, {"20000": {"fit_rate": 0.625}}).splitlines()[2:]
    assert [r.split("|")[3].strip() for r in rows] == ["1", "2", "1,2 (mean ft)"]
    assert [round(float(r.split("|")[5].split(",")[0]), 3) for r in rows] == [1.055, 1.095, 1.075]


def test_quasi_static_mean_on_the_rates_every_seed_ran():
    """Seed 1 at 0.125-2/s, seeds 2 and 3 at the four faster of those, ft = 4.0 (seeds 1, 3) / 4.2 (seed 2) + 0.1 rate.
    The study's rule takes the seeds that ran 0.125/s, seed 1 alone: 4.0125 MPa there, +2.18 % at 1/s, so the grid's
    rate is 0.5/s and the fit's (4.0125 x 1.02 - 4) / 0.1 = 0.9275/s. On the rates every seed ran (common) the mean is
    over all three, 4.0667 + 0.1 rate, 4.0917 MPa at 0.25/s, +0.61 % at 0.5/s, +1.83 % at 1/s, +4.28 % at 2/s: the
    grid's rate is 1/s and the fit's (4.0917 x 1.02 - 4.0667) / 0.1 = 1.0683/s, at x = 1.0683 x 4.667e-5 / 1e-3 (the
    three seeds' mean transit at 0.25/s); its slowest run is 0.25 / 4.0667 = +0.61 % above the fit's f0, settled. The
    table has each seed, seed 1 on the common rates too (1.055/s) and the common mean, not a one-seed mean."""
    m = load_script("crack_timing")

    def rec(seed, rate):
        return dict(damping_frame="affine", damping=0.2, n_particles=50000, D_mm=192.0, H_mm=96.0, seed=seed, strain_rate=rate, steps=1000 / rate,
                    ft_MPa=(4.0 if seed != 2 else 4.2) + 0.1 * rate, eps_peak=1e-3, transit_s=4e-5 if seed == 1 else 5e-5)

    rates = (0.125, 0.25, 0.5, 1.0, 2.0)
    recs = [rec(1, r) for r in rates] + [rec(s, r) for s in (2, 3) for r in rates[1:]]
    v = m.quasi_static(recs)[("affine", 0.2)][50000]
    assert v["seeds"] == [1] and sorted(v["rates"]) == list(rates) and v["rate"] == 0.5 and not v["unsettled"]
    assert math.isclose(v["fit_rate"], 0.9275, abs_tol=1e-3)
    v = m.quasi_static(recs, common=True)[("affine", 0.2)][50000]
    assert v["seeds"] == [1, 2, 3] and sorted(v["rates"]) == [0.25, 0.5, 1.0, 2.0] and v["rate"] == 1.0 and not v["unsettled"]
    assert math.isclose(v["rates"][0.25]["ft_MPa"], 12.275 / 3) and math.isclose(v["rates"][2.0]["diff_pct"], 100 * (12.8 / 12.275 - 1))
    assert math.isclose(v["fit_rate"], (12.275 / 3 * 1.02 - 12.2 / 3) / 0.1, abs_tol=1e-3)
    assert math.isclose(v["x"], v["fit_rate"] * 14e-5 / 3 / 1e-3, rel_tol=1e-6)
    assert math.isclose(v["fit"]["slowest_pct"], 100 * 0.025 / (12.2 / 3), abs_tol=1e-3)
    rows = m.fit_table(recs, {"20000": {"fit_rate": 0.625}}).splitlines()[2:]
    assert [r.split("|")[3].strip() for r in rows] == ["1", "2", "3", "1", "1,2,3 (mean ft)"]
    assert [round(float(r.split("|")[5].split(",")[0]), 3) for r in rows] == [0.928, 1.095, 1.055, 1.055, 1.068]
