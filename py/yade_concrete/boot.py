"""Start YADE inside a plain /usr/bin/python3 process with the plugin loaded from a build folder.

yade (its py/ folder and its libDir) is found from the build's yade-concrete.env, written by CMake. The
plugin is loaded through YADE_PREFIX, an overlay of YADE's libraries plus the plugin, which yade.config.libDir
follows. Must run before the first ``import yade`` of the process.
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def build_dir():
    return os.environ.get("YADE_CONCRETE_BUILD", os.path.join(REPO, "build"))


def read_env(build=None):
    path = os.path.join(build or build_dir(), "yade-concrete.env")
    if not os.path.isfile(path):
        raise RuntimeError(f"{path} missing: configure and build first (cmake -S {REPO} -B build && cmake --build build)")
    with open(path) as f:
        return dict(line.rstrip("\n").split("=", 1) for line in f if "=" in line)


def child_code(statement, build=None):
    """Source for a `/usr/bin/python3 -c` child process: puts this package on the path and boots the plugin of `build`
    (default: build_dir()) before `statement`."""
    return "import sys; sys.path.insert(0, %r); from yade_concrete import boot; boot.boot(%r); " % (os.path.dirname(HERE), build or build_dir()) + statement


def boot(build=None):
    """Import yade with the plugin of `build` loaded; returns the yade module."""
    if "yade" in sys.modules:
        import yade.config

        if "ConcreteMat" not in dir(__import__("yade.wrapper").wrapper):
            raise RuntimeError(f"yade was imported before yade_concrete.boot(), without the plugin (libDir {yade.config.libDir})")
        return sys.modules["yade"]
    env = read_env(build)
    os.environ["YADE_PREFIX"] = env["YADE_PREFIX"]
    for p in (env["YADE_PY_DIR"], env["YADE_CONCRETE_PY"]):
        if p not in sys.path:
            sys.path.insert(0, p)
    import yade  # noqa: F401  (boots YADE: loads every lib*.so under libDir, the plugin among them)

    return yade
