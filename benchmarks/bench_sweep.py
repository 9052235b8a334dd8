"""Benchmark: a long viscosity sweep — wall time and peak memory.

Run on demand:

* ``python benchmarks/bench_sweep.py [--points N]``: a sweep of N points (default 10^4)
  returned in memory, in-process and on 2 processes;
* ``python benchmarks/bench_sweep.py --stream [--points N ...]``: the same sweep run *to an
  archive*, held in memory and saved at the end (``stream=False``) against written as it comes
  (``stream=True``, :mod:`solderpaste.io.stream`), at each N (default 10^4 and 10^5), with the
  time ratio.

Each configuration runs in a fresh interpreter so that its peak resident memory
(``resource.getrusage(...).ru_maxrss``) is its own; the bare import of solderpaste + xarray
is measured the same way as the baseline.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import textwrap

CHILD = textwrap.dedent("""
    import json, os, resource, sys, tempfile, time
    import numpy as np
    import solderpaste, xarray
    points, workers, mode = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    scene = {"study": "viscosity-curves",
             "models": {"viscosity": {"name": "modified-n",
                                      "n": {"start": 1.0, "stop": 2.0, "num": points}}},
             "parameters": {"phi": {"start": 0.0, "stop": 0.59, "num": 60}, "phi_m": 0.6}}
    from concurrent.futures import ProcessPoolExecutor
    from solderpaste.studies.runner import run_scene
    from solderpaste.studies.sweep import SerialExecutor
    import solderpaste.studies.scene as scene_module
    # 10^5 sweep points x 60 solid fractions is over the scene's 10^6 grid-point refusal.
    scene_module.MAX_SWEEP_POINTS = max(scene_module.MAX_SWEEP_POINTS, 100 * points)
    folder = tempfile.mkdtemp()
    archive = os.path.join(folder, "bench.nc")
    start = time.perf_counter()
    if points:
        pool = ProcessPoolExecutor(workers) if workers > 1 else SerialExecutor()
        with pool:
            if mode == "return":
                ds = run_scene(scene, executor=pool)
            else:
                ds = run_scene(scene, executor=pool, archive=archive, stream=mode == "stream")
        assert ds["relative_viscosity"].shape == (1, points, 60)
    wall = time.perf_counter() - start
    size = os.path.getsize(archive) if os.path.exists(archive) else 0
    print(json.dumps({"wall": wall, "archive_mib": size / 2**20,
                      "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
""")


def run(points: int, workers: int, mode: str = "return") -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, str(points), str(workers), mode],
                         capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"{points} points, {mode}: failed\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--points", type=int, nargs="+", default=None)
    parser.add_argument("--stream", action="store_true",
                        help="to an archive: in memory then saved, against streamed")
    parser.add_argument("--workers", type=int, default=1, help="with --stream: processes")
    args = parser.parse_args()
    base = run(0, 1)
    print(f"baseline (imports only): peak {base['peak_mib']:.0f} MiB")
    if not args.stream:
        points = (args.points or [10_000])[0]
        for workers in (1, 2):
            r = run(points, workers)
            print(f"{points} points, {workers} process(es): {r['wall']:.2f} s "
                  f"({r['wall'] / points * 1e6:.0f} us/point), peak {r['peak_mib']:.0f} MiB "
                  f"(+{r['peak_mib'] - base['peak_mib']:.0f} MiB over the imports)")
        return
    rows = {}
    for points in args.points or [10_000, 100_000]:
        for mode in ("memory", "stream"):
            r = rows[points, mode] = run(points, args.workers, mode)
            print(f"{points:>7} points to an archive, {mode:<6} ({args.workers} process(es)): "
                  f"{r['wall']:7.2f} s, peak {r['peak_mib']:5.0f} MiB "
                  f"(+{r['peak_mib'] - base['peak_mib']:4.0f} MiB over the imports), "
                  f"archive {r['archive_mib']:.1f} MiB", flush=True)
        m, s = rows[points, "memory"], rows[points, "stream"]
        print(f"{points:>7} points: streamed / in memory: time x{s['wall'] / m['wall']:.2f}, "
              f"extra memory {s['peak_mib'] - base['peak_mib']:.0f} vs "
              f"{m['peak_mib'] - base['peak_mib']:.0f} MiB", flush=True)
    print(json.dumps({"baseline_mib": base["peak_mib"],
                      "runs": {f"{p}/{mode}": r for (p, mode), r in rows.items()}}))


if __name__ == "__main__":
    main()
