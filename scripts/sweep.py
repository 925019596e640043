"""Run a yade-batch parameter table on a Dask distributed cluster (one task per line, each run as yade-batch runs it).

  /usr/bin/python3 scripts/sweep.py TABLE scripts/compression.py --scheduler tcp://HOST:8786   # workers: dask worker tcp://HOST:8786 --nthreads 1
  /usr/bin/python3 scripts/sweep.py TABLE scripts/compression.py --local 2                     # a LocalCluster of 2 workers on 127.0.0.1

Options follow yade-batch's (--executable, --log, --job-threads, --lines, --nice); see docs/distributed.md.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "py"))
from yade_concrete import distributed as D  # noqa: E402


def lines_arg(s):
    out = []
    for part in s.split(","):
        if "-" in part:
            a, b = (int(x) for x in part.split("-"))
            out += list(range(a, b + 1))
        else:
            out.append(int(part))
    return set(out)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="sweep.py", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("table")
    ap.add_argument("script", nargs="?", default=None, help="simulation script (or a !SCRIPT column in the table)")
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--scheduler", help="address of a running dask scheduler, e.g. tcp://10.0.0.1:8786")
    g.add_argument("--local", type=int, metavar="N", help="start a LocalCluster of N single-thread workers on 127.0.0.1")
    ap.add_argument("--executable", default=D.LAUNCHER, help=f"program to run (default {D.LAUNCHER})")
    ap.add_argument("--log", dest="log_format", default="$.@.log", help="log file format, $ script, %% line, @ description (as yade-batch)")
    ap.add_argument("--job-threads", type=int, default=1, help="--threads of each job (default 1: bit-reproducible)")
    ap.add_argument("-l", "--lines", type=lines_arg, default=None, help="lines of TABLE, e.g. 2,3-5")
    ap.add_argument("--nice", type=int, default=10)
    ap.add_argument("--results", default=None, help="JSON file of all results (default <table>.results.json)")
    a = ap.parse_args(argv)
    jobs = D.jobs_from_table(a.table, a.script, executable=a.executable, log_format=a.log_format, threads=a.job_threads,
                             nice=a.nice, lines=a.lines)
    results_path = a.results or os.path.abspath(a.table) + ".results.json"
    from distributed import Client

    cluster = D.local_cluster(a.local) if a.local else None
    with Client(cluster if cluster else a.scheduler) as client:
        print(f"[sweep] {len(jobs)} lines of {a.table} on {client.scheduler.address} "
              f"({len(client.scheduler_info()['workers'])} workers); results in {results_path}", flush=True)
        res = D.run_sweep(client, jobs, results_path=results_path)
    if cluster:
        cluster.close()
    bad = [l for l, r in res.items() if r.get("status") != 0]
    print(f"[sweep] {len(res) - len(bad)} of {len(res)} lines done" + (f"; FAILED lines {bad}" if bad else ""), flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
