"""Foundation: ABI defines derived from yade.config, the ABI round-trip check (and that it catches a wrong
define), the header script's refusals, loading through the launcher and through `cmake --install`."""
import os
import shutil
import subprocess
import sys
import tempfile

import pytest

from yade_concrete import abi, boot

REPO = boot.REPO
sys.path.insert(0, os.path.join(REPO, "cmake"))
import yade_config  # noqa: E402

# DEVELOPERS.md: the set tested for Debian 2023.02a
TESTED = (
    "-DYADE_BOOST_LOG -DBOOST_LOG_DYN_LINK -DMAX_LOG_LEVEL=5 -DYADE_COMPLEX_MP -DYADE_REAL_BIT=64 -DYADE_REAL_DEC=15 "
    "-DEIGEN_DONT_VECTORIZE -DEIGEN_DONT_ALIGN -DEIGEN_DISABLE_UNALIGNED_ARRAY_ASSERT -DYADE_ODEINT -DYADE_VTK "
    "-DYADE_OPENMP -DYADE_GTS -DYADE_OPENGL -DYADE_QT5 -DQT_NO_KEYWORDS -DYADE_CGAL -DCGAL_DISABLE_ROUNDING_MATH_CHECK "
    "-DFLOW_ENGINE -DLINSOLV -DYADE_MPI -DTWOPHASEFLOW -DYADE_LS_DEM -DYADE_FEM -DYADE_GL2PS -DLBM_ENGINE -DTHERMAL "
    "-DPARTIALSAT -DYADE_POTENTIAL_PARTICLES"
).replace("-D", "").split()

ENV = boot.read_env()
CLEAN_ENV = {k: v for k, v in os.environ.items() if k not in ("YADE_PREFIX", "PYTHONPATH")}


def test_defines_for_debian_2023_02a_are_the_tested_set():
    d = yade_config.describe()
    assert d["version"] == "2023.02a"
    assert d["defines"] == TESTED
    assert d["flags"] == ["-frounding-math"]


def test_define_rules_follow_features():
    base = dict(bits=64, decimals=15, mpmath=True)
    no_mpi = yade_config.defines_from(["LOGGER", "OPENMP"], **base)
    assert "YADE_MPI" not in no_mpi and "YADE_OPENMP" in no_mpi
    vec = yade_config.defines_from(["VECTORIZE"], **base)
    assert "EIGEN_DONT_ALIGN" not in vec
    lng = yade_config.defines_from([], bits=80, decimals=18, mpmath=False)
    assert "YADE_REAL_BIT=80" in lng and "YADE_DISABLE_REAL_MULTI_HP" in lng


def test_abi_check_passes_for_the_build():
    lay = abi.check()
    assert lay["sizeof_Real"] == 8


def test_abi_check_catches_a_dropped_define():
    """The probe is AbiCheck.cpp compiled without YADE_MPI (CMake target yade_concrete_abiprobe)."""
    prefix = ENV.get("YADE_ABIPROBE_PREFIX")
    if not prefix or not os.path.isdir(prefix):
        pytest.skip("ABI probe not built (YADE_CONCRETE_ABI_PROBE=OFF)")
    code = (
        "import sys; sys.path[:0]=[%r,%r]\n"
        "import yade\n"
        "from yade_concrete import abi\n"
        "try:\n abi.check()\n print('NO MISMATCH')\n"
        "except abi.AbiMismatch as e:\n print('MISMATCH:', e)\n" % (ENV["YADE_PY_DIR"], ENV["YADE_CONCRETE_PY"])
    )
    r = subprocess.run([sys.executable, "-c", code], env=dict(CLEAN_ENV, YADE_PREFIX=prefix), capture_output=True, text=True, timeout=120)
    assert "MISMATCH:" in r.stdout, r.stdout + r.stderr
    assert ENV["YADE_ABIPROBE_DROP"] in r.stdout  # the message names the define


def run_headers(env, *args):
    return subprocess.run(["bash", os.path.join(REPO, "cmake", "yade_headers.sh"), *args], env=env, capture_output=True, text=True, timeout=120)


def test_header_script_refuses_a_wrong_commit_and_names_it():
    with tempfile.TemporaryDirectory() as tmp:
        repo = os.path.join(tmp, "fake")
        g = lambda *a: subprocess.run(["git", "-C", repo, *a], check=True, capture_output=True)  # noqa: E731
        os.makedirs(os.path.join(repo, "core"))
        open(os.path.join(repo, "core", "Scene.hpp"), "w").close()
        subprocess.run(["git", "init", "-q", repo], check=True)
        g("add", "-A")
        g("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "fake")
        g("tag", "2023.02a")
        env = dict(CLEAN_ENV, YADE_CONCRETE_CACHE=os.path.join(tmp, "cache"), YADE_GIT=os.path.join(repo, ".git"))
        r = run_headers(env)
        assert r.returncode != 0
        assert "refused" in r.stderr and "d081c80d051b7a4aa60e2ffaa18353e1a9a9fa60" in r.stderr
        assert not os.path.exists(os.path.join(tmp, "cache", "yade-2023.02a"))  # nothing half-made


def test_header_script_without_sources_names_the_variables():
    with tempfile.TemporaryDirectory() as tmp:
        env = {k: v for k, v in CLEAN_ENV.items() if k not in ("YADE_GIT", "YADE_SOURCE_DIR")}
        env["YADE_CONCRETE_CACHE"] = tmp
        env["GIT_ALLOW_PROTOCOL"] = "file"  # no network access from a test, whatever the machine has
        r = run_headers(env)
        assert r.returncode != 0
        assert "YADE_GIT" in r.stderr and "YADE_SOURCE_DIR" in r.stderr


def test_launcher_loads_the_plugin():
    with tempfile.TemporaryDirectory() as tmp:
        script = os.path.join(tmp, "s.py")
        with open(script, "w") as f:
            f.write("import yade.wrapper as w\nprint('HAS', hasattr(w, 'Law2_ScGeom_ConcretePhys_Concrete'))\n")
        r = subprocess.run([os.path.join(boot.build_dir(), "yade-concrete"), "-n", "-x", script], env=CLEAN_ENV,
                           capture_output=True, text=True, timeout=120, cwd=tmp)
        assert "HAS True" in r.stdout, r.stdout + r.stderr


@pytest.mark.skipif(os.geteuid() != 0, reason="installs into YADE's system folder: root only")
def test_cmake_install_makes_plain_yade_see_the_classes():
    import yade.config  # libDir follows YADE_PREFIX (the overlay): YADE's own folder is where its libyade.so is

    lib = os.path.join(os.path.dirname(os.path.realpath(os.path.join(yade.config.libDir, "libyade.so"))), "libyade_concrete.so")
    if os.path.exists(lib):
        pytest.skip(f"{lib} already installed by the user: not touching it")
    try:
        subprocess.run(["cmake", "--install", boot.build_dir()], check=True, capture_output=True, timeout=120)
        assert os.path.isfile(lib)
        with tempfile.TemporaryDirectory() as tmp:
            script = os.path.join(tmp, "s.py")
            with open(script, "w") as f:
                f.write("import yade.wrapper as w\nprint('HAS', hasattr(w, 'ConcreteMat'))\n")
            r = subprocess.run([ENV["YADE_EXECUTABLE"], "-n", "-x", script], env=CLEAN_ENV, capture_output=True, text=True, timeout=120, cwd=tmp)
        assert "HAS True" in r.stdout, r.stdout + r.stderr
    finally:
        if os.path.exists(lib):
            os.remove(lib)


def test_plugin_missing_gives_a_clear_error():
    code = "import sys; sys.path[:0]=[%r,%r]\nimport yade\nfrom yade_concrete import abi\nabi.check()\n" % (ENV["YADE_PY_DIR"], ENV["YADE_CONCRETE_PY"])
    r = subprocess.run([sys.executable, "-c", code], env=CLEAN_ENV, capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    assert "plugin is not loaded" in r.stderr and "build/yade-concrete" in r.stderr
