"""--vtk writes VTKRecorder snapshots (spheres, velocity, interactions) that ParaView reads, one multiblock .vtm per
snapshot. In YADE's separate-file mode yade crashed now and then inside VTK's XML writer (sessions 4 and 8), or
took all memory (session 9): an uninitialised MPI rank in VTKRecorder's interaction branch (scene.py)."""
import glob
import os
import subprocess
import tempfile
import xml.etree.ElementTree as ET

from yade_concrete import boot

ENV = {k: v for k, v in os.environ.items() if k not in ("YADE_PREFIX", "PYTHONPATH")}


def test_vtk_snapshots_are_written_and_parse():
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        r = subprocess.run([os.path.join(boot.build_dir(), "yade-concrete"), "-n", "-x", os.path.join(boot.REPO, "scripts", "brazilian.py"),
                            "--n", "300", "--vtk", "1000", "--no-plots",  # ~2,500 steps (with the presets' fast start)
                            "--calibration", "provisional", "--out", out], env=ENV, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
        snaps = sorted(glob.glob(os.path.join(out, "vtk", "snap-*.vtm")), key=lambda f: int(f.rsplit("-", 1)[1][:-4]))
        assert len(snaps) >= 2
        blocks = [os.path.join(os.path.dirname(snaps[0]), d.get("file")) for d in ET.parse(snaps[0]).getroot().iter("DataSet")]
        assert [os.path.splitext(b)[1] for b in blocks] == [".vtu", ".vtp"]  # the spheres, then the interactions
        spheres, intrs = (ET.parse(b).getroot() for b in blocks)
        assert spheres.tag == intrs.tag == "VTKFile"
        assert {a.get("Name") for a in spheres.iter("DataArray")} >= {"radii", "linVelVec"}
        assert {a.get("Name") for a in intrs.iter("DataArray")} >= {"forceN", "absForceT"}
        n = int(spheres.find(".//Piece").get("NumberOfPoints"))
        assert n == 300  # every sphere of the specimen (the platens are walls, not spheres)


def test_vtk_records_the_interactions_with_confinement(tmp_path):
    """Session 4 left the interactions out of scenes with the confinement engine (YADE's VTKRecorder crashed in 4 of
    36 such runs). The crash was VTKRecorder's uninitialised rank, not the engine, and the multiblock mode does not
    read it: such scenes record everything again."""
    from yade import O

    from yade_concrete import scene

    for extra in ({"confinement_factor": 1.0, "confinement_signed": True}, {}):
        out = str(tmp_path / f"run{len(extra)}")
        scene.build(test="brazilian", n=300, vtk=500, out=out, plots=False, progress=False, verbose=False, calibration="provisional", **extra)
        vtk = O.engines[-1]
        assert list(vtk.recorders) == ["spheres", "velocity", "intr"] and vtk.multiblock
        O.reset()


def test_run_returns_only_after_the_last_step_is_complete():
    """The stop rule ends the loop at the end of its step: every engine after the sampler (here one that sleeps
    0.5 s in the finishing step, like a slow VTKRecorder) has run when scene.run returns, and the loop stopped
    right after that step. With O.pause() in the PyRunner, O.wait() returned within 40 ms, while the sleeper (or a
    VTKRecorder's write) was still running in the simulation thread."""
    from yade import O, wrapper as w

    from yade_concrete import scene

    t = scene.build(test="brazilian", n=300, plots=False, progress=False, verbose=False, calibration="provisional")
    tail = "import time, yade_concrete.scene as _s\nif _s._current.finished:\n    time.sleep(0.5); _s._current.tail_done = O.iter"
    O.engines = O.engines + [w.PyRunner(iterPeriod=1, command=tail)]
    try:
        s = scene.run(t)
        assert getattr(t, "tail_done", None) is not None, "scene.run returned while the finishing step was still running"
        assert O.iter == t.iter0 + s["steps"] + 1 == t.tail_done + 1  # stopped after the finishing step, not later
        assert not O.running
    finally:
        O.reset()
