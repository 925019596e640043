"""Capped ends (params.end_cap, issue 10): the bonds between two spheres whose centres lie within end_cap x R of a
platen face get limits CAP_STRENGTH times T, C x min(r)^2 and never break; every other bond keeps T, C x min(r)^2.
Answers known independently: the capped pairs recounted from the packing's coordinates and the bonded pairs,
the limits from the law's rule (README), no capped bond broken after a compression test to failure, bad options
refused."""
import numpy as np
import pytest

from yade_concrete import params as P

N = 200  # params.MIN_PARTICLES: the smallest specimen

pytestmark = pytest.mark.usefixtures("private_packing_cache")  # conftest.py: packings grown here, not in ~/.cache


@pytest.mark.parametrize("kw, word", [(dict(end_cap=-1.0), "end_cap"), (dict(end_cap=float("nan")), "end_cap"),
                                      (dict(end_cap=2.0, law="cohfrict"), "end_cap"), (dict(end_cap=2.0, test="brazilian"), "end_cap")])
def test_bad_end_cap_raises(kw, word):
    with pytest.raises(P.ParamError, match=word):
        P.resolve(**dict(dict(test="compression", n=N), **kw))


def test_end_cap_bonds_are_the_end_layers_and_never_break():
    from yade import O
    import yade.wrapper as w

    from yade_concrete import scene

    p = P.resolve(test="compression", n=N, seed=1, plots=False, progress=False, end_cap=2.0, calibration=P.PROVISIONAL_NAME)
    t = scene.LabTest(p, out=None, verbose=False)
    # the cap recounted from the packing: a centre within 2 R of the platen face (face = the lowest / highest sphere surface)
    z, r = np.asarray(t.pk["z"], float), np.asarray(t.pk["r"], float)
    lo, hi = np.min(z - r), np.max(z + r)
    in_cap = {int(b) for b, zz in zip(t.ids, z) if zz - lo < 2 * p.radius or hi - zz < 2 * p.radius}
    assert 0 < len(in_cap) < N / 2
    capped = [(a, b) for a, b in t.pairs.tolist() if a in in_cap and b in in_cap]
    assert t.capped == len(capped) > 0
    T, C = p.tensile_strength, p.cohesion
    seen = 0
    for I in O.interactions:
        if not I.isReal or not isinstance(I.phys, w.ConcretePhys) or not I.phys.bonded:
            continue
        rmin = min(O.bodies[I.id1].shape.radius, O.bodies[I.id2].shape.radius)
        k = scene.CAP_STRENGTH if (I.id1 in in_cap and I.id2 in in_cap) else 1.0
        assert I.phys.tensileLimit == pytest.approx(k * T * rmin * rmin, rel=1e-12)
        assert I.phys.cohesionLimit == pytest.approx(k * C * rmin * rmin, rel=1e-12)
        seen += 1
    assert seen == len(t.pairs)
    res = scene.run(t, max_steps=60000)
    assert res["stop_reason"].startswith("stress fell")  # failed, with a drop
    assert res["bonds_broken"] > 0 and res["bonds_capped"] == len(capped)
    left = set(map(tuple, t.bonded_pairs().tolist()))
    assert all(c in left for c in capped)  # no capped bond broke


def test_end_cap_off_by_default_and_on_in_the_grades():
    # the option is off unless asked for; the calibrated grades ask for it (their model holds end_cap), the paper's law not
    import json
    import os

    from yade_concrete import calibrate as C

    assert P.Params().end_cap == 0.0
    assert P.resolve(test="compression", n=N, calibration=P.PROVISIONAL_NAME).end_cap == 0.0
    for g in P.GRADES:
        with open(os.path.join(C.CAL_DIR, f"{g}.json")) as f:
            cap = json.load(f)["model"].get("end_cap", 0.0)
        assert P.resolve(test="compression", grade=g, n=N).end_cap == cap


@pytest.mark.parametrize("argv, word", [(["--end-cap", "-2"], "end_cap"), (["--end-cap", "2", "--mpi", "2"], "mpi")])
def test_cli_refuses_bad_end_cap_and_writes_nothing(tmp_path, capsys, argv, word):
    from yade_concrete import cli

    out = tmp_path / "run"
    with pytest.raises(SystemExit) as e:
        cli.main("compression", argv + ["--n", str(N), "--out", str(out)])
    assert e.value.code == 2
    assert word in capsys.readouterr().err
    assert not out.exists()


def test_brazilian_of_a_capped_grade_leaves_the_cap_out(tmp_path):
    # a calibration whose model holds end_cap: the compression test gets it, the splitting test does not (params.for_test)
    import json

    (tmp_path / "C25.json").write_text(json.dumps({"material": {"young": 27e9, "tensile_strength": 3.9e6, "cohesion": 3.9e6},
                                                   "model": {"confinement_factor": 0.97, "confinement_signed": True, "end_cap": 2.0}}))
    c = P.resolve(test="compression", n=N, calibration=str(tmp_path))
    b = P.resolve(test="brazilian", n=N, calibration=str(tmp_path))
    assert c.end_cap == 2.0 and b.end_cap == 0.0
    assert c.confinement_factor == b.confinement_factor == 0.97
    # an explicit option wins over the grade's model, also at its default: --end-cap 0 is the uncapped cylinder
    u = P.resolve(test="compression", n=N, calibration=str(tmp_path), end_cap=0.0)
    assert u.end_cap == 0.0 and u.confinement_factor == 0.97
    from yade_concrete import cli

    a = vars(cli.parser("compression").parse_args(["--calibration", str(tmp_path), "--end-cap", "0", "--n", str(N)]))
    for k in ("max_steps", "no_plots", "resume", "mpi"):
        a.pop(k)
    assert P.resolve(test="compression", **a).end_cap == 0.0


def test_study_takes_the_base_candidates_splitting_run():
    # ratio.test_candidate: a capped candidate's splitting run is its base's; aggregate() pairs them by N and platen
    from yade_concrete import ratio

    assert ratio.test_candidate("conf1.0-signed-weibull1-cap2", "brazilian") == "conf1.0-signed-weibull1"
    assert ratio.test_candidate("plain-cap2", "brazilian") == "plain"
    assert ratio.test_candidate("plain-cap2", "compression") == "plain-cap2"
    assert ratio.test_candidate("weibull1", "brazilian") == "weibull1"
    runs = [dict(candidate="plain-cap2", test="compression", n_req=800, platen_friction=30.0, seed=1),
            dict(candidate="plain", test="brazilian", n_req=800, platen_friction=30.0, seed=1),
            dict(candidate="plain", test="compression", n_req=800, platen_friction=30.0, seed=1)]
    rows = ratio.aggregate(runs)
    assert rows[("plain-cap2", 800, 30.0)]["brazilian"] == [runs[1]]
    assert rows[("plain-cap2", 800, 30.0)]["compression"] == [runs[0]]
