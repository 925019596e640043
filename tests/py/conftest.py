"""pytest runs YADE scenes in this one /usr/bin/python3 process, with the plugin loaded from the build folder
(YADE_CONCRETE_BUILD, default ./build); O.reset() between tests."""
import os
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "py"))
from yade_concrete import boot  # noqa: E402

boot.boot()


def load_script(name):
    """A script of scripts/ (name without .py) as a module, for tests of its functions (`from conftest import load_script`)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, os.path.join(REPO, "scripts", name + ".py"))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


@pytest.fixture(autouse=True)
def fresh_scene():
    from yade import O

    O.reset()
    yield
    O.reset()


@pytest.fixture(scope="module")
def private_packing_cache(tmp_path_factory):
    """A module's packings in a folder of its own (XDG_CACHE_HOME), so that tests grow them afresh."""
    old = os.environ.get("XDG_CACHE_HOME")
    os.environ["XDG_CACHE_HOME"] = str(tmp_path_factory.mktemp("cache"))
    yield
    if old is None:
        os.environ.pop("XDG_CACHE_HOME", None)
    else:
        os.environ["XDG_CACHE_HOME"] = old
