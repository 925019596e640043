"""Loading the plugin leaves YADE's own suites green: `--test` and `--check` through the launcher."""
import os
import subprocess
import tempfile

import pytest

from yade_concrete import boot

CLEAN_ENV = {k: v for k, v in os.environ.items() if k not in ("YADE_PREFIX", "PYTHONPATH")}


@pytest.mark.parametrize("suite,ok", [("--test", "ALL TESTS PASSED"), ("--check", "ALL CHECKS PASSED")])
def test_yade_suite_with_plugin_loaded(suite, ok):
    with tempfile.TemporaryDirectory() as tmp:  # --check writes files in the working folder
        r = subprocess.run([os.path.join(boot.build_dir(), "yade-concrete"), suite], env=CLEAN_ENV, cwd=tmp,
                           capture_output=True, text=True, timeout=900)
    out = r.stdout + r.stderr
    assert r.returncode == 0 and ok in out, out[-3000:]
