"""A Monte Carlo study run as shards on a dask.distributed cluster, then merged.

Each Dask task runs one shard (`hopsim.montecarlo(..., shard=(k, n))`, sample i's draws depend on
(seed, i) only) into a temporary folder on its worker and returns that folder's files; the client
writes them under OUT/shards/k and merges them into OUT/merged (`hopsim.merge`). The merged
samples.csv and statistics.json are byte for byte those of the study run in one process, which
`--check` verifies (it also runs the study in one process, into OUT/single).

Without `--scheduler` the example starts a LocalCluster of `--workers` processes on this
machine; with `--scheduler tcp://HOST:8786` it uses that cluster, whose workers must have hopsim
installed and the study file (and the scene it names) at the same path.

    python examples/python/dask_montecarlo.py STUDY.ron --workers 2 --out out/dask_mc --check
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from dask.distributed import Client, LocalCluster

import hopsim


def run_shard(study: str, k: int, n: int, samples: int | None, seed: int | None) -> dict[str, bytes]:
    """Shard k of n of the study, run on a worker: the files it wrote, by name."""
    with tempfile.TemporaryDirectory(prefix=f"hopsim-shard{k}-") as folder:
        hopsim.montecarlo(study, samples=samples, seed=seed, shard=(k, n), out=folder, jobs=1)
        return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir()) if p.is_file()}


def run_on_cluster(client: Client, study: str, shards: int, out: Path, samples: int | None = None,
                   seed: int | None = None) -> hopsim.MonteCarloResult:
    """Runs `shards` shards of `study` as Dask tasks and merges them into OUT/merged."""
    futures = [client.submit(run_shard, study, k, shards, samples, seed, pure=False)
               for k in range(1, shards + 1)]
    dirs = []
    for k, files in enumerate(client.gather(futures), start=1):
        folder = out / "shards" / str(k)
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in files.items():
            (folder / name).write_bytes(data)
        dirs.append(folder)
    return hopsim.merge(out / "merged", dirs)


def differing_files(a: Path, b: Path) -> list[str]:
    """The names of the contract's outputs that differ between two study folders."""
    return [name for name in ("samples.csv", "statistics.json")
            if (a / name).read_bytes() != (b / name).read_bytes()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", help="the Monte Carlo study file (RON)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    parser.add_argument("--shards", type=int, help="shards (default: one per worker)")
    parser.add_argument("--samples", type=int, help="override the study's sample count")
    parser.add_argument("--seed", type=int, help="override the study's seed")
    parser.add_argument("--out", type=Path, default=Path("out/dask_montecarlo"), help="output folder")
    parser.add_argument("--check", action="store_true",
                        help="also run the study in one process and compare the bytes")
    args = parser.parse_args(argv)
    study = str(Path(args.study).resolve())

    if args.scheduler:
        client = Client(args.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
    try:
        shards = args.shards or len(client.scheduler_info()["workers"]) or 1
        merged = run_on_cluster(client, study, shards, args.out, args.samples, args.seed)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    stats = merged.statistics
    print(f"merged {shards} shards into {args.out / 'merged'}: {stats['samples']} samples, "
          f"{stats['failed']} failed")
    if args.check:
        hopsim.montecarlo(study, samples=args.samples, seed=args.seed, out=args.out / "single")
        bad = differing_files(args.out / "merged", args.out / "single")
        if bad:
            print(f"merged and single-process outputs differ: {', '.join(bad)}", file=sys.stderr)
            return 1
        print("merged = single-process run, byte for byte")
    return 0


if __name__ == "__main__":
    sys.exit(main())
