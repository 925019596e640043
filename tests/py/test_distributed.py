"""Sweeps through Dask distributed (issue 9): a yade-batch table run by a real scheduler and two workers on
127.0.0.1 gives the same run folders as yade-batch on this machine, and a worker killed mid-run loses no line.

The scheduler and workers are the `dask scheduler` / `dask worker` programs of Debian's python3-distributed, started
as child processes; the local reference is /usr/bin/yade-batch itself. Each job runs at --threads=1 (bit-reproducible).
"""
import json
import os
import shutil
import signal
import subprocess
import time

import pytest

distributed = pytest.importorskip("distributed", reason="python3-distributed is not installed (apt-get install python3-distributed)")

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAUNCHER = os.path.join(REPO, "build", "yade-concrete")
SCRIPT = os.path.join(REPO, "scripts", "compression.py")
SWEEP = os.path.join(REPO, "scripts", "sweep.py")
DASK = shutil.which("dask") or "/usr/bin/dask"

# 3 lines (a comment and the header come first: the data are text lines 3-5)
TABLE = """# a tiny sweep: 300 spheres, 3 seeds
n   seed  strain_rate  out    no_plots
300 1     0.5          'c1'   True
300 2     0.5          'c2'   True
300 3     0.5          'c3'   True
"""
LINES = {3: "c1", 4: "c2", 5: "c3"}  # text-file line numbers, as yade-batch counts them
NOT_COMPARED = {"wall_s"}  # wall-clock time of the run


def _summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return {k: v for k, v in json.load(f).items() if k not in NOT_COMPARED}


def _same_run(a, b):
    """The two run folders hold the same run: summary (except wall time), series, events and damage equal."""
    assert _summary(a) == _summary(b)
    for name in ("series.csv", "events.csv", "damage.csv"):
        with open(os.path.join(a, name)) as fa, open(os.path.join(b, name)) as fb:
            assert fa.read() == fb.read(), name


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    """The table, and its local run by yade-batch (the reference)."""
    d = tmp_path_factory.mktemp("sweep")
    table = d / "seeds.table"
    table.write_text(TABLE)
    local = d / "local"
    local.mkdir()
    r = subprocess.run(["/usr/bin/yade-batch", "-j", "2", "--disable-pynotify", "--executable", LAUNCHER, "--log", "@.log",
                        str(table), SCRIPT], cwd=local, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    for out in LINES.values():
        assert os.path.isfile(local / out / "summary.json"), f"yade-batch wrote no {out}/summary.json:\n{r.stdout[-3000:]}"
    return d


class Cluster:
    """`dask scheduler` and two `dask worker` processes (no nanny: a killed worker stays dead) on 127.0.0.1."""

    def __init__(self, d, n_workers=2):
        self.file = str(d / "scheduler.json")
        self.procs = []
        self.sched = self._start([DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                  "--scheduler-file", self.file], d / "scheduler.log")
        t0 = time.time()
        while not os.path.isfile(self.file):
            assert time.time() - t0 < 30, "dask scheduler did not start"
            time.sleep(0.2)
        self.workers = [self._start([DASK, "worker", "--scheduler-file", self.file, "--nthreads", "1", "--no-nanny",
                                     "--host", "127.0.0.1", "--no-dashboard", "--name", f"w{k}"], d / f"worker{k}.log")
                        for k in range(n_workers)]
        self.client = distributed.Client(scheduler_file=self.file, timeout=30)
        self.client.wait_for_workers(n_workers, timeout=60)

    def _start(self, cmd, log):
        p = subprocess.Popen(cmd, stdout=open(log, "w"), stderr=subprocess.STDOUT, env=dict(os.environ, PYTHONPATH=os.path.join(REPO, "py")))
        self.procs.append(p)
        return p

    def close(self):
        self.client.close()
        for p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path)
    yield c
    c.close()


def test_sweep_cli_equals_yade_batch(sweep_dir, cluster, tmp_path):
    """scripts/sweep.py --scheduler: every line's run folder equals yade-batch's, bit for bit (-j1 runs)."""
    work = tmp_path / "dist"
    work.mkdir()
    addr = cluster.client.scheduler.address
    r = subprocess.run(["/usr/bin/python3", SWEEP, str(sweep_dir / "seeds.table"), SCRIPT, "--scheduler", addr, "--log", "@.log",
                        "--results", str(work / "results.json")], cwd=work, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    res = json.loads((work / "results.json").read_text())
    assert sorted(int(k) for k in res) == sorted(LINES)
    for line, out in LINES.items():
        assert res[str(line)]["status"] == 0
        _same_run(sweep_dir / "local" / out, work / out)
        assert res[str(line)]["summary"]["fc_MPa"] == _summary(sweep_dir / "local" / out)["fc_MPa"]
        # the job's log is yade's, as under yade-batch: the table line was read by readParamsFromTable
        assert f"Running script {SCRIPT}" in (work / f"{res[str(line)]['description']}.log").read_text()
    # both workers took part
    assert len({res[str(l)]["worker_pid"] for l in LINES}) == 2


def test_killed_worker_line_is_rerun(sweep_dir, cluster, tmp_path):
    """SIGKILL one worker while its yade job runs: the yade child dies with it, the scheduler re-runs the task on the
    other worker, every line has its result, and the re-run equals yade-batch's run."""
    from yade_concrete import distributed as D

    work = tmp_path / "dist"
    work.mkdir()
    jobs = D.jobs_from_table(str(sweep_dir / "seeds.table"), SCRIPT, log_format="@.log", cwd=str(work))
    assert [j["line"] for j in jobs] == sorted(LINES)
    holder = {}

    def killer():
        # wait until line 5 has run for a while (its series.csv is being written), then kill its worker
        job = next(j for j in jobs if j["line"] == 5)
        t0 = time.time()
        while time.time() - t0 < 60:
            try:
                att = [json.loads(l) for l in open(job["log"] + ".attempts")]
                series = os.path.getsize(os.path.join(job["out"], "series.csv"))
            except (OSError, ValueError):
                time.sleep(0.1)
                continue
            if series > 5000:  # ~2000 of its ~13,000 steps done
                holder["victim"] = att[0]
                os.kill(att[0]["worker_pid"], signal.SIGKILL)
                return
            time.sleep(0.1)

    import threading

    th = threading.Thread(target=killer)
    th.start()
    res = D.run_sweep(cluster.client, jobs, results_path=str(work / "results.json"), progress=False)
    th.join()
    v = holder.get("victim")
    assert v, "line 5 never started (or ended before it could be killed)"
    # the killed worker and its yade child are gone
    time.sleep(1)
    for pid in (v["worker_pid"], v["yade_pid"]):
        assert not os.path.exists(f"/proc/{pid}") or open(f"/proc/{pid}/stat").read().split()[2] == "Z", f"pid {pid} still alive"
    assert sorted(res) == sorted(LINES)
    for line, out in LINES.items():
        r = res[line]
        assert r["status"] == 0, r
        _same_run(sweep_dir / "local" / out, work / out)
    r4 = res[5]
    assert r4["attempts"] == 2 and r4["worker_pid"] != v["worker_pid"]
    assert r4["moved_aside"] and os.path.isdir(str(work / "c3") + ".attempt-1")  # the lost attempt's partial folder, kept
    assert not os.path.isfile(work / "c3.attempt-1" / "summary.json")


def test_rerun_of_a_finished_sweep_reuses_its_lines(sweep_dir, cluster, tmp_path):
    """Run a 1-line sweep twice in the same folder: the second time the finished line is returned, not run again."""
    from yade_concrete import distributed as D

    work = tmp_path / "dist"
    work.mkdir()
    jobs = D.jobs_from_table(str(sweep_dir / "seeds.table"), SCRIPT, log_format="@.log", cwd=str(work), lines={3})
    first = D.run_sweep(cluster.client, jobs, progress=False)[3]
    second = D.run_sweep(cluster.client, jobs, progress=False)[3]
    assert first["status"] == 0 and not first["reused"]
    assert second["reused"] and second["summary"] == first["summary"] and second["attempts"] == 1
    _same_run(sweep_dir / "local" / "c1", work / "c1")
