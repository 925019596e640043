"""Run a yade-batch parameter table on a Dask distributed cluster: one Dask task per table line.

A sweep (calibration, trade study, seeds) is a yade-batch table (yade.utils.readParamsFromTable). Locally it runs
with ``yade-batch``; across machines this module sends each line to a Dask worker, which runs it the way
yade-batch does (``/usr/bin/yade-batch``, ``runJob``): in a child process

    YADE_BATCH=<table>:<line> DISPLAY= <executable> --threads=<N> --nice=<nice> -x <script>  > <log> 2>&1

so that the script's ``readParamsFromTable`` reads the same line (line numbers are the text file's, as
``yade.utils.TableParamReader`` counts them), and the exit status is taken as 0 when the log holds
"Yade: normal exit." (as yade-batch does). Columns ``!THREADS`` / ``!OMP_NUM_THREADS`` / ``!EXEC`` / ``!SCRIPT``
are honoured like yade-batch.

Why Dask (Debian's python3-distributed) and not SLURM job arrays: it is a Debian package with no daemon to
configure (a scheduler and workers are two commands, and a test starts them on 127.0.0.1), and its scheduler
re-runs the tasks of a lost worker by itself (``distributed.scheduler.allowed-failures``, default 3). On a SLURM
cluster the same workers are started inside a SLURM allocation (``srun dask worker ...``), see docs/distributed.md.

What the runner adds for a re-run after a lost worker (no home-made scheduling: Dask decides where and when):
- the yade child dies with its worker (``PR_SET_PDEATHSIG``), so a lost attempt stops writing;
- a lost attempt's run folder (``params.json`` but no ``summary.json``) and log are moved aside to
  ``<name>.attempt-<k>`` so that the re-run starts clean (the scenes refuse a folder that holds a run);
- a line whose run folder already holds ``summary.json`` (written at the end of a run) is not run again (its result is
  returned with ``reused: True``): re-running a sweep completes it;
- every attempt appends a line (host, worker pid, yade pid, time) to ``<log>.attempts``.

Shared file system assumed (as yade-batch on one machine, and the project folder on a cluster): the table,
the script and the working folder are at the same paths on every worker. The table's text travels with the
task and is checked against the worker's copy (a stale copy is an error, not a silent mix).
"""
import ast
import ctypes
import hashlib
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
import uuid

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
LAUNCHER = os.path.join(REPO, "build", "yade-concrete")


# ---------------------------------------------------------------- the table, read by yade's own reader
_READER = r"""
import json, sys
sys.path.insert(1, sys.argv[1])
from yade.utils import TableParamReader
print("@@TABLE@@" + json.dumps({str(k): v for k, v in TableParamReader(sys.argv[2]).paramDict().items()}))
"""


def yade_py_dir():
    """YADE's py/ folder (the one yade-batch puts on its path), from the build's yade-concrete.env."""
    from . import boot

    try:
        return boot.read_env()["YADE_PY_DIR"]
    except (RuntimeError, KeyError):
        return "/usr/lib/x86_64-linux-gnu/yade-double/py"


def read_table(table):
    """{line: {column: value-as-text, 'description': ...}} by yade.utils.TableParamReader (the reader yade-batch
    and readParamsFromTable use), run in a child /usr/bin/python3 so that this process does not boot YADE."""
    if "yade" in sys.modules and hasattr(sys.modules["yade"], "utils"):
        from yade.utils import TableParamReader

        return dict(sorted(TableParamReader(table).paramDict().items()))
    r = subprocess.run(["/usr/bin/python3", "-c", _READER, yade_py_dir(), table], capture_output=True, text=True,
                       env=dict(os.environ, YADE_PREFIX=os.environ.get("YADE_PREFIX", "/usr")))
    m = re.search(r"@@TABLE@@(.*)", r.stdout)
    if r.returncode or not m:
        raise RuntimeError(f"reading table {table} with yade.utils.TableParamReader failed:\n{r.stderr[-2000:]}")
    return {int(k): v for k, v in sorted(json.loads(m.group(1)).items(), key=lambda kv: int(kv[0]))}


def log_name(fmt, script, line, description):
    """yade-batch's --log format: $ = script, % = line number, @ = description (cut at 230 characters likewise)."""
    f = fmt.replace("$", script).replace("%", str(line)).replace("@", description)
    if len(f) > 230:
        f = f[0:230] + "_" + str(line) + f[-4:]
    return f


def jobs_from_table(table, script=None, executable=LAUNCHER, log_format="$.@.log", threads=1, nice=10, cwd=None,
                    lines=None):
    """One job (a plain dict, sent to a worker) per table line, as yade-batch composes them."""
    table = os.path.abspath(table)
    cwd = os.path.abspath(cwd or os.getcwd())
    with open(table) as f:
        text = f.read()
    params = read_table(table)
    jobs = []
    for line, vv in params.items():
        if lines is not None and line not in lines:
            continue
        job_script, job_exec, n_threads, env = script, executable, threads, {}
        for col, val in vv.items():
            if not col.startswith("!"):
                continue
            if col in ("!OMP_NUM_THREADS", "!THREADS"):
                n_threads = int(val)
            elif col == "!EXEC":
                job_exec = val
            elif col == "!SCRIPT":
                job_script = val
            else:
                env[col[1:]] = val
        if not job_script:
            raise ValueError("with a table only, the table must have a !SCRIPT column (as for yade-batch)")
        out = None
        if "out" in vv:
            try:
                out = ast.literal_eval(vv["out"])
            except (ValueError, SyntaxError):
                out = None
        log = log_name(log_format, job_script, line, vv["description"])
        jobs.append(dict(table=table, table_sha1=hashlib.sha1(text.encode()).hexdigest(), table_text=text, line=line,
                         description=vv["description"], script=os.path.join(cwd, job_script), executable=job_exec,
                         threads=n_threads, nice=nice, env=env, cwd=cwd, log=os.path.join(cwd, log),
                         out=os.path.join(cwd, out) if isinstance(out, str) else None))
    return jobs


# ---------------------------------------------------------------- one line, on a worker
def die_with_parent():
    """Child side of fork: get SIGKILL when the thread that started us (the worker's task thread) dies; a session (and
    process group) of its own, so that its children can be stopped with it (os.killpg)."""
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    os.setsid()


def _move_aside(path):
    k = 1
    while os.path.exists(f"{path}.attempt-{k}"):
        k += 1
    os.rename(path, f"{path}.attempt-{k}")
    return f"{path}.attempt-{k}"


def _summary(out):
    p = out and os.path.join(out, "summary.json")
    if p and os.path.isfile(p):
        with open(p) as f:
            return json.load(f)
    return None


def _normal_exit(log):
    try:
        with open(log, errors="replace") as f:
            return any(l.startswith("Yade: normal exit.") for l in f)
    except OSError:
        return False


def run_line(job):
    """Run one table line as yade-batch's runJob does; returns a JSON-able dict (line, status, summary, ...)."""
    with open(job["table"]) as f:
        if hashlib.sha1(f.read().encode()).hexdigest() != job["table_sha1"]:
            raise RuntimeError(f"{socket.gethostname()}: {job['table']} differs from the client's table (no shared file system?)")
    out, log = job["out"], job["log"]
    os.makedirs(os.path.dirname(log) or ".", exist_ok=True)
    base = dict(line=job["line"], description=job["description"], log=log, out=out, host=socket.gethostname(),
                worker_pid=os.getpid())
    done = _summary(out)
    if done is not None:  # summary.json is written (atomically) at the end of a run only
        return dict(base, status=0, reused=True, summary=done, attempts=_attempts(log), moved_aside=[])
    moved = []
    if out and os.path.isdir(out):  # a lost attempt (or a failed run): keep it, start clean
        moved.append(_move_aside(out))
    if os.path.exists(log):
        moved.append(_move_aside(log))
    cmd = [job["executable"], f"--threads={job['threads']}"] + ([f"--nice={job['nice']}"] if job["nice"] is not None else []) + ["-x", job["script"]]
    env = dict(os.environ, YADE_BATCH=f"{job['table']}:{job['line']}", DISPLAY="", OMP_NUM_THREADS=str(job["threads"]), **job["env"])
    t0 = time.time()
    with open(log, "w") as lf:
        p = subprocess.Popen(cmd, stdout=lf, stderr=subprocess.STDOUT, cwd=job["cwd"], env=env, preexec_fn=die_with_parent)
        with open(log + ".attempts", "a") as af:
            af.write(json.dumps(dict(host=base["host"], worker_pid=os.getpid(), yade_pid=p.pid, started=t0)) + "\n")
        rc = p.wait()
    if rc != 0 and _normal_exit(log):
        rc = 0
    return dict(base, status=rc, reused=False, summary=_summary(out), duration_s=time.time() - t0, attempts=_attempts(log),
                yade_pid=p.pid, command=" ".join(cmd), moved_aside=moved)


def _attempts(log):
    try:
        with open(log + ".attempts") as f:
            return sum(1 for _ in f)
    except OSError:
        return 0


# ---------------------------------------------------------------- the sweep, from the client
def run_sweep(client, jobs, results_path=None, progress=True):
    """Submit every job to the Dask cluster behind `client`, gather as they finish; returns results by line.
    Lost workers are Dask's business: the scheduler re-runs their tasks (allowed-failures)."""
    from distributed import as_completed

    futs = {client.submit(run_line, j, key=f"yade-line-{j['line']}-{uuid.uuid4().hex[:12]}", pure=False): j for j in jobs}
    results = {}
    t0 = time.time()
    for fut in as_completed(list(futs)):
        j = futs[fut]
        try:
            r = fut.result()
        except Exception as e:  # KilledWorker after allowed-failures, or a stale table: reported, not hidden
            r = dict(line=j["line"], description=j["description"], status=None, error=f"{type(e).__name__}: {e}", log=j["log"], out=j["out"])
        results[j["line"]] = r
        if progress:
            s = r.get("summary") or {}
            key = next((k for k in ("fc_MPa", "ft_MPa") if k in s), None)
            print(f"[sweep] line {r['line']} ({r['description']}): status {r.get('status')}"
                  + (f", {key} = {s[key]:.4g}" if key else "") + (f", attempts {r.get('attempts')}" if r.get("attempts", 1) > 1 else "")
                  + (" (reused)" if r.get("reused") else "") + (f" {r['error']}" if r.get("error") else "")
                  + f" on {r.get('host', '?')} [{len(results)}/{len(jobs)}, {time.time() - t0:.0f} s]", flush=True)
        if results_path:
            _write_json(results_path, {str(k): v for k, v in sorted(results.items())})
    return dict(sorted(results.items()))


def _write_json(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1, sort_keys=True, default=str)
    os.replace(tmp, path)


def local_cluster(n_workers=2, threads_per_worker=1):
    """A LocalCluster of worker processes on 127.0.0.1 (for one machine; a cluster uses `dask scheduler` and
    `dask worker`)."""
    from distributed import LocalCluster

    return LocalCluster(n_workers=n_workers, threads_per_worker=threads_per_worker, processes=True, host="127.0.0.1",
                        dashboard_address=None)
