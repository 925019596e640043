"""--vtk writes VTKRecorder snapshots (spheres, velocity, interactions) that ParaView reads. In a child process:
a VTKRecorder created before yade.plot was reset crashed inside VTK's XML writer (found here; scene.py now
adds it last)."""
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
                            "--n", "300", "--vtk", "3000", "--no-plots",
                            "--calibration", "provisional", "--out", out], env=ENV, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
        spheres = sorted(glob.glob(os.path.join(out, "vtk", "snap-spheres.*.vtu")))
        intrs = glob.glob(os.path.join(out, "vtk", "snap-intrs.*.vtp"))
        assert len(spheres) >= 2 and len(intrs) >= 2
        root = ET.parse(spheres[0]).getroot()
        assert root.tag == "VTKFile"
        n = int(root.find(".//Piece").get("NumberOfPoints"))
        assert n == 300  # every sphere of the specimen (the platens are walls, not spheres)


def test_vtk_leaves_out_the_interactions_with_confinement(tmp_path):
    """With the confinement engine YADE's VTKRecorder crashed writing the interactions (scene.py, open bug): such
    scenes record spheres and velocities only; the paper's law keeps the interactions."""
    from yade import O

    from yade_concrete import scene

    for extra, want in (({"confinement_factor": 1.0, "confinement_signed": True}, ["spheres", "velocity"]),
                        ({}, ["spheres", "velocity", "intr"])):
        out = str(tmp_path / f"run{len(want)}")
        scene.build(test="brazilian", n=300, vtk=500, out=out, plots=False, progress=False, verbose=False, calibration="provisional", **extra)
        assert list(O.engines[-1].recorders) == want
        O.reset()
