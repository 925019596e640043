"""The two lab tests on small specimens (issue 4). Answers are known independently of the code under test:
the peak/stop rule from the series itself, E from the affine (Voigt) micromechanical estimate computed here
from the packing and the paper's kn = E_c R, ft from 2P/(pi L D) by hand, file contents by parsing them.

Packings are cached in a temporary XDG_CACHE_HOME for the session (the first build of each costs ~5-15 s)."""
import csv
import json
import math
import os

import numpy as np
import pytest

N_SMALL = 400


pytestmark = pytest.mark.usefixtures("private_packing_cache")  # conftest.py: packings grown here, not in ~/.cache


@pytest.fixture(scope="module")
def compression_run(tmp_path_factory):
    import yade_concrete
    from yade import O

    out = str(tmp_path_factory.mktemp("runs") / "comp")
    t = yade_concrete.compression(grade="C25", n=N_SMALL, seed=3, out=out, progress=False, verbose=False, calibration="provisional")
    res = yade_concrete.run(t)
    data = dict(t=t, res=res, out=out, series={k: np.array(v, float) for k, v in t.series.items()},
                pk=t.pk, pairs=t.pairs.copy(), young=t.p.young, poisson=t.p.poisson, L0=t.L0, area=t.area)
    O.reset()
    return data


def test_peak_exists_and_stop_rule_fires_after_it(compression_run):
    s, res = compression_run["series"], compression_run["res"]
    stress = s["stress"]
    i = int(np.argmax(stress))
    assert 0 < i < len(stress) - 1, "the maximum is interior: a rise and a fall"
    assert stress[i] > 5 * stress[0]
    # stopped because the stress fell below half the peak, after the peak (not at the strain limit)
    assert "below" in res["stop_reason"]
    assert stress[-1] < 0.5 * res["fc_MPa"] * 1e6
    assert s["strain"][-1] > s["strain"][i]
    assert s["strain"][-1] < 0.01
    # bonds break, and mostly around and after the peak
    assert s["broken_total"][-1] > 0.2 * res["bonds_initial"]
    assert s["broken_total"][i // 3] < 0.01 * res["bonds_initial"]
    # fc' is the largest stress where both platens agree; it equals the series maximum up to the platen spike rule
    assert res["fc_MPa"] * 1e6 <= stress[i] * (1 + 1e-12)
    assert res["fc_MPa"] * 1e6 > 0.8 * stress[i]


def test_E_against_affine_micromechanical_estimate(compression_run):
    """Independent estimate: the affine (Voigt) modulus of the bond network, E_V = S (2+3a)/(3(4+a)),
    S = sum kn l^2 / V over the bonds of the gauge slab, kn = E_c 2R1R2/(R1+R2) (the paper's eq. 5), l from
    the packing (Chang & Misra 1990). The affine field is kinematically admissible, so for springs without
    prestress E_V bounds the uniaxial modulus from above, and the constrained (oedometric) Voigt modulus
    M_V = S (6+4a)/30 (= 1.10 E_V at a = 0.2) bounds any partly confined one: frictional platens confine the
    ends of a short specimen and raise the apparent modulus a few percent. Non-affine relaxation lowers it.
    Stated tolerance: 0.70 E_V <= E_chord(10-40 %, gauge strain) <= M_V. Measured: 0.96 E_V (n 3000, D/R 24),
    1.04 E_V (n 400, D/R 12)."""
    d = compression_run
    pk, pairs = d["pk"], d["pairs"]
    ids = d["t"].ids
    index = {int(b): k for k, b in enumerate(ids)}
    X = np.stack([pk["x"], pk["y"], pk["z"]], axis=1)
    r = np.asarray(pk["r"])
    k1 = np.array([index[int(a)] for a in pairs[:, 0]])
    k2 = np.array([index[int(b)] for b in pairs[:, 1]])
    l2 = np.sum((X[k1] - X[k2]) ** 2, axis=1)
    kn = d["young"] * 2 * r[k1] * r[k2] / (r[k1] + r[k2])
    zlo = float(np.min(X[:, 2] - r))
    mid = (0.5 * (X[k1, 2] + X[k2, 2]) - zlo) / d["L0"]
    sel = (mid > 0.25) & (mid < 0.75)
    V = d["area"] * 0.5 * d["L0"]
    a = d["poisson"]
    E_aff = np.sum(kn[sel] * l2[sel]) / V * (2 + 3 * a) / (3 * (4 + a))
    E = d["res"]["E_GPa"] * 1e9
    M_aff = np.sum(kn[sel] * l2[sel]) / V * (6 + 4 * a) / 30
    assert 0.70 * E_aff <= E <= M_aff, (E, E_aff, M_aff)
    # the platen strain includes the platen-contact compliance: softer than the gauge
    assert d["res"]["E_platen_GPa"] < d["res"]["E_GPa"]


def test_outputs_exist_and_parse(compression_run):
    out, res = compression_run["out"], compression_run["res"]
    for f in ("params.json", "series.csv", "summary.json", "stress_strain.png", "broken_bonds.png", "damage.png", "damage.csv", "events.csv"):
        assert os.path.getsize(os.path.join(out, f)) > 0, f
    with open(os.path.join(out, "params.json")) as f:
        pj = json.load(f)
    assert pj["law"] == "concrete" and pj["seed"] == 3 and pj["yade_version"] and pj["params"]["tensile_strength"] > 0
    with open(os.path.join(out, "summary.json")) as f:
        sj = json.load(f)
    for k in ("test", "law", "grade", "n_particles", "fc_MPa", "E_GPa", "eps_peak", "steps", "wall_s", "bonds_initial", "bonds_broken",
              "porosity", "coordination"):
        assert k in sj, k
    assert sj["n_particles"] == N_SMALL and 0.3 < sj["porosity"] < 0.5 and sj["coordination"] > 6
    with open(os.path.join(out, "series.csv")) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(compression_run["series"]["step"])
    for col in ("step", "time", "strain", "stress", "force_1", "force_2", "broken_tension", "broken_shear", "kinetic_energy"):
        assert col in rows[0]
    # the summary's peak is the series' stress at the peak row (both read back from the files)
    peak_csv = max(float(r["stress"]) for r in rows if abs(float(r["force_1"]) - float(r["force_2"])) <= 0.1 * max(abs(float(r["force_1"])), abs(float(r["force_2"]))))
    assert math.isclose(peak_csv / 1e6, sj["fc_MPa"], rel_tol=1e-9)
    # bonds broken by mode add up; damage in [0, 1]
    assert sj["bonds_broken"] == sj["bonds_broken_tension"] + sj["bonds_broken_shear"]
    with open(os.path.join(out, "damage.csv")) as f:
        dm = [float(r["damage"]) for r in csv.DictReader(f)]
    assert len(dm) == N_SMALL and min(dm) >= 0 and max(dm) <= 1 and np.mean(dm) > 0
    from PIL import Image

    for f in ("stress_strain.png", "damage.png"):
        with Image.open(os.path.join(out, f)) as im:
            assert im.size[0] > 100


def test_splitting_stress_is_2P_over_piLD():
    import yade_concrete
    from yade import O

    t = yade_concrete.brazilian(grade="C25", n=N_SMALL, seed=2, progress=False, verbose=False)
    # a known platen force: hold P = 1000 N on each platen (override the contact forces for one sample)
    from yade_concrete import measure

    assert math.isclose(measure.splitting_stress(1000.0, 0.02, 0.1), 2 * 1000.0 / (math.pi * 0.02 * 0.1), rel_tol=1e-15)
    assert math.isclose(measure.splitting_stress(1000.0, 0.02, 0.1), 318309.886183791, rel_tol=1e-12)  # by hand
    O.run(300, True)
    s = t.series
    P = 0.5 * (s["force_1"][-1] + s["force_2"][-1])
    L, D = t.H, t.D
    assert P > 0
    assert math.isclose(s["stress"][-1], 2 * P / (math.pi * L * D), rel_tol=1e-12)
    # the specimen is a slice L = 0.5 D lying on its side: loaded along y, axis z
    assert t.axis == 1 and math.isclose(L / D, 0.5, rel_tol=0.01)


def test_brazilian_run_to_failure():
    import yade_concrete

    t = yade_concrete.brazilian(grade="C25", n=N_SMALL, seed=2, progress=False, verbose=False)
    res = yade_concrete.run(t)
    assert "below" in res["stop_reason"], res["stop_reason"]
    assert res["ft_MPa"] > 0 and math.isclose(res["ft_MPa"] * 1e6, 2 * res["P_max_N"] / (math.pi * t.H * t.D), rel_tol=1e-9)


def test_same_seed_same_packing(tmp_path):
    from yade_concrete import params, specimen

    os.environ["XDG_CACHE_HOME"] = str(tmp_path / "a")
    p = params.resolve(n=300, seed=7)
    a = specimen.get_packing(p, verbose=False)
    os.environ["XDG_CACHE_HOME"] = str(tmp_path / "b")
    b = specimen.get_packing(p, verbose=False)
    assert not a["cached"] and not b["cached"]
    for k in ("x", "y", "z", "r"):
        assert np.array_equal(a[k], b[k]), k
    c = specimen.get_packing(p, verbose=False)  # from the cache now
    assert c["cached"] and np.array_equal(c["x"], a["x"])
    d = specimen.get_packing(params.resolve(n=300, seed=8), verbose=False)
    assert not np.array_equal(d["x"], a["x"])
    # dense: solid fraction of the exact cylinder, and no overlaps left
    assert a["porosity"] < 0.47
    X = np.stack([a["x"], a["y"], a["z"]], 1)
    dist = np.sqrt(((X[:, None, :] - X[None, :, :]) ** 2).sum(-1)) + np.eye(len(X)) * 1e9
    assert np.min(dist - (a["r"][:, None] + a["r"][None, :])) >= -1e-12
    # inside the cylinder, up to the 64-facet container (circumradius 1.0012 a) and the jamming overlap
    assert np.all(np.hypot(a["x"], a["y"]) + a["r"] <= a["D"] / 2 * 1.003)
    assert np.all(a["z"] - a["r"] >= -5e-3 * a["r"]) and np.all(a["z"] + a["r"] <= a["H"] + 5e-3 * a["r"])


@pytest.mark.parametrize("kw, word", [
    (dict(grade="C99"), "grade"),
    (dict(strain_rate=-0.5), "strain_rate"),
    (dict(n=20), "too few"),
    (dict(law="elastic"), "law"),
    (dict(damping=1.5), "damping"),
])
def test_bad_arguments_raise_and_write_nothing(tmp_path, kw, word):
    import yade_concrete
    from yade_concrete.params import ParamError

    out = tmp_path / "run"
    os.environ["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    with pytest.raises(ParamError, match=word):
        yade_concrete.compression(out=str(out), **kw)
    assert not out.exists()
    assert not (tmp_path / "cache").exists()


def test_cli_bad_argument_exits_clearly(tmp_path, capsys):
    from yade_concrete import cli

    out = tmp_path / "run"
    with pytest.raises(SystemExit) as e:
        cli.main("compression", ["--grade", "C99", "--out", str(out)])
    assert e.value.code == 2
    assert "grade" in capsys.readouterr().err
    assert not out.exists()


def test_mapping_to_stock_laws_gives_same_contact():
    """Touching pair of radius R: our kn = E_c R, Fn_min = T R^2; CpmMat: kn = E pi R^2 / (2R), Fn at onset =
    E epsCrackOnset pi R^2; CohFrictMat: kn = E R (springs 2ER in series), normalAdhesion = T R^2."""
    from yade_concrete import params

    p = params.resolve(grade="C25")
    R = 2e-3
    cpm = params.cpm_mat_kw(p)
    assert math.isclose(cpm["young"] * math.pi * R * R / (2 * R), p.young * R, rel_tol=1e-12)
    assert math.isclose(cpm["young"] * cpm["epsCrackOnset"] * math.pi * R * R, p.tensile_strength * R * R, rel_tol=1e-12)
    assert math.isclose(cpm["sigmaT"] * math.pi * R * R, p.cohesion * R * R, rel_tol=1e-12)
    cf = params.cohfrict_mat_kw(p)
    assert cf["normalCohesion"] == p.tensile_strength and cf["shearCohesion"] == p.cohesion and cf["fragile"] and not cf["momentRotationLaw"]
    assert params.concrete_mat_kw(p)["tensileStrength"] == p.tensile_strength
    assert params.cli_flag("tensile_strength") == "--tensile-strength"


@pytest.mark.parametrize("law", ["cohfrict", "cpm"])
def test_stock_laws_build_and_load(law):
    """Same packing, stock law: the scene holds only that law's functors, bonds are made stress-free, and the
    specimen takes load elastically at first."""
    import yade_concrete
    from yade import O

    # a constant rate: 1,000 steps of a fast start would reach 8x the strain, past the first damage
    t = yade_concrete.compression(grade="C25", n=N_SMALL, seed=3, law=law, progress=False, verbose=False, fast_start=1.0)
    names = {type(f).__name__ for e in O.engines if type(e).__name__ == "InteractionLoop" for f in e.geomDispatcher.functors + e.physDispatcher.functors + e.lawDispatcher.functors}
    if law == "cohfrict":
        assert "Ig2_Sphere_Sphere_ScGeom6D" in names and "Law2_ScGeom6D_CohFrictPhys_CohesionMoment" in names
    else:
        assert "Ig2_Sphere_Sphere_ScGeom" in names and "Law2_ScGeom_CpmPhys_Cpm" in names and "Ig2_Sphere_Sphere_ScGeom6D" not in names
    assert "Law2_ScGeom_ConcretePhys_Concrete" not in names
    assert t.coordination > 6
    O.run(1000, True)
    s = t.series
    assert s["broken_total"][-1] < 0.01 * len(t.pairs), "bonds survive the first steps (no prestress)"
    assert s["stress"][-1] > s["stress"][0] > -1e3


def test_summary_gives_the_wave_transit_and_the_loading_per_transit(compression_run):
    """transit_s = L0 / sqrt(E / (rho (1 - porosity))) of the loaded length, by hand; loading_per_transit = rate x
    transit / eps_peak (the platen strain per transit as a share of the peak strain)."""
    res, t = compression_run["res"], compression_run["t"]
    T = compression_run["L0"] / math.sqrt(compression_run["young"] / (t.p.density * (1.0 - float(compression_run["pk"]["porosity"]))))
    assert math.isclose(res["transit_s"], T, rel_tol=1e-12)
    assert math.isclose(res["loading_per_transit"], t.p.strain_rate * T / res["eps_peak"], rel_tol=1e-12)
    assert 1e-4 < res["loading_per_transit"] < 0.1  # the preset's rate: far below one peak strain per transit
