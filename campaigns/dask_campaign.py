"""Run a campaign on a Dask cluster: split it into chunks of runs, run each
chunk with the master binary on a worker, gather one table.

    .venv/bin/python campaigns/dask_campaign.py campaigns/adaptation_study.toml --out results/dask
    .venv/bin/python campaigns/dask_campaign.py CAMPAIGN --scheduler tcp://HOST:8786 --master /shared/gannet-master

Without --scheduler a LocalCluster of --workers processes (one thread each)
starts on this machine, on loopback. On a cluster, the master binary, the
campaign file, its mission and the FMUs must be at the same paths on every
worker (a shared file system); every path is made absolute before it is
sent. The table equals `gannet-master campaign` row for row, whatever the
chunking: each run's draw depends only on the campaign and its index.
"""

import argparse
import csv
import io
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
# cargo's target directory: CARGO_TARGET_DIR if set, else target/ here
DEFAULT_MASTER = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "gannet-master"


def total_runs(master, campaign):
    out = subprocess.run([str(master), "campaign", str(campaign), "--print-runs"],
                         capture_output=True, text=True, check=True).stdout
    return int(out.strip())


def run_chunk(master, campaign, first, count):
    """On a worker: one chunk with one thread; returns (header, rows)."""
    with tempfile.TemporaryDirectory(prefix="gannet-chunk-") as out:
        r = subprocess.run([master, "campaign", campaign, "--first", str(first), "--count", str(count),
                            "--workers", "1", "--no-plots", "--out", out], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"chunk {first}..{first + count}: gannet-master failed: {r.stderr[-2000:]}")
        with open(os.path.join(out, "runs.csv"), newline="") as f:
            table = list(csv.reader(f))
    return table[0], table[1:]


def chunks(total, size):
    return [(first, min(size, total - first)) for first in range(0, total, size)]


def run(campaign, out, scheduler=None, workers=2, chunk=None, master=DEFAULT_MASTER):
    """Run the campaign on Dask; write <out>/runs.csv; return (header, rows, seconds)."""
    from dask.distributed import Client, LocalCluster

    master, campaign = str(pathlib.Path(master).resolve()), str(pathlib.Path(campaign).resolve())
    if not os.path.exists(master):
        raise SystemExit(f"{master}: no master binary; build it with `cargo build --release -p master`")
    total = total_runs(master, campaign)
    size = chunk or max(1, total // (4 * workers))
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        start = time.perf_counter()
        futures = [client.submit(run_chunk, master, campaign, first, count, pure=False)
                   for first, count in chunks(total, size)]
        parts = client.gather(futures)
        seconds = time.perf_counter() - start
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    header = parts[0][0]
    if any(h != header for h, _ in parts):
        raise RuntimeError("chunks disagree on the table's columns")
    rows = sorted((row for _, rs in parts for row in rs), key=lambda r: int(r[0]))
    if [int(r[0]) for r in rows] != list(range(total)):
        raise RuntimeError("the gathered table does not have every run exactly once")
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
    return header, rows, seconds


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("campaign")
    p.add_argument("--out", default="results/dask")
    p.add_argument("--scheduler", help="address of an existing scheduler, e.g. tcp://HOST:8786")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    p.add_argument("--chunk", type=int, help="runs per task (default: total / (4 x workers))")
    p.add_argument("--master", default=str(DEFAULT_MASTER), help="the gannet-master binary, at the same path on every worker")
    a = p.parse_args(argv)
    header, rows, seconds = run(a.campaign, a.out, a.scheduler, a.workers, a.chunk, a.master)
    done = sum(r[header.index("completed")] == "true" for r in rows)
    print(f"{len(rows)} runs in {seconds:.2f} s ({len(rows) / seconds:.1f} runs/s), "
          f"completed {done} ({100 * done / len(rows):.1f} %)")
    print(f"wrote {pathlib.Path(a.out) / 'runs.csv'}")


if __name__ == "__main__":
    sys.exit(main())
