"""A long run checkpoints (O.save at a set interval) and --resume continues from the last checkpoint with results
equal to the uninterrupted run, bit for bit at -j1 (the launcher runs yade at -j1). A run is killed mid-way."""
import os
import signal
import subprocess
import tempfile
import time

from yade_concrete import boot

LAUNCHER = os.path.join(boot.build_dir(), "yade-concrete")
SCRIPT = os.path.join(boot.REPO, "scripts", "compression.py")
ARGS = ["--n", "300", "--checkpoint-every", "1500", "--no-plots", "--seed", "4"]
ENV = {k: v for k, v in os.environ.items() if k not in ("YADE_PREFIX", "PYTHONPATH")}


def run(*args, **kw):
    return subprocess.run([LAUNCHER, "-n", "-x", SCRIPT, *args], env=ENV, capture_output=True, text=True, timeout=600, **kw)


def rows(folder):
    with open(os.path.join(folder, "series.csv")) as f:
        return f.read().splitlines()


def test_killed_run_resumes_bit_for_bit():
    with tempfile.TemporaryDirectory() as tmp:
        a, b = os.path.join(tmp, "a"), os.path.join(tmp, "b")
        r = run(*ARGS, "--out", a)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
        full = rows(a)
        proc = subprocess.Popen([LAUNCHER, "-n", "-x", SCRIPT, *ARGS, "--out", b], env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        deadline = time.time() + 300
        while time.time() < deadline:  # kill after the first checkpoint and some samples past it
            if os.path.exists(os.path.join(b, "checkpoint.pkl")) and len(rows(b)) > 18:
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        cut = rows(b)
        assert len(cut) < len(full), "the run ended before it was killed: nothing was resumed"
        assert not os.path.exists(os.path.join(b, "summary.json"))
        r = run("--resume", b)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
        assert "resuming" in r.stdout
        assert rows(b) == full  # every sample, every digit
        import json

        sa, sb = (json.load(open(os.path.join(x, "summary.json"))) for x in (a, b))
        for k in ("wall_s",):
            sa.pop(k), sb.pop(k)
        assert sa == sb


def test_resume_without_checkpoint_is_a_clear_error():
    with tempfile.TemporaryDirectory() as tmp:
        r = run("--resume", tmp)
        assert r.returncode == 2
        assert "no checkpoint" in r.stderr and "--checkpoint-every" in r.stderr
        assert os.listdir(tmp) == []  # nothing written
