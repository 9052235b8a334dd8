"""Speed, scaling and reproduction of the random packing (thesis 5.3, 5.4.1).

Run on demand (not a test)::

    python benchmarks/bench_packing.py speed        # 3 000, 2x10^4, 10^5 equal spheres to 1e-4;
                                                    # 10^5 again with rounds enough to converge
    python benchmarks/bench_packing.py scaling      # cost per sweep against N, 10^4 ... 10^6
    python benchmarks/bench_packing.py whole        # whole relaxations against N, to 10^6
    python benchmarks/bench_packing.py reference    # speed-up against the O(N^2) reading
    python benchmarks/bench_packing.py threads      # one thread, two, chosen: 3000 to 10^5
    python benchmarks/bench_packing.py wide         # log-normal, sigma(ln r) = 1
    python benchmarks/bench_packing.py reproduce    # the thesis' values, >= 10 seeds
    python benchmarks/bench_packing.py all

Options: ``--seeds S`` (reproduce, default 10), ``--max-n N`` (scaling, whole, default 10^6),
``--boundary walls|periodic|both`` (reproduce, default both).

Every timing is after a JIT warm-up (the kernels are compiled and cached on the first run)
and is wall-clock ``time.perf_counter``; peak memory is the process' maximum resident set.
The relaxation runs with its defaults: above 30 000 particles a walled box scales its
centres when it expands (``expansion = "auto"``; the thesis' re-centring leaves 10^5
particles unrelaxed). The targets (issue 3): 3 000 equal spheres to d-epsilon = 1e-4 in under 1 s, 10^5 in under
60 s, 10^6 in under 15 min within 2 GiB, cost per sweep ~ N^k with k <= 1.1 from 10^4 to
10^6, and a speed-up against the plain O(N^2) reading at N = 3 000.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import sys
import time

import numpy as np

from solderpaste.core.relaxation import generate_collective
from solderpaste.packing import statistics as st
from solderpaste.packing._kernels import CellGrid
from solderpaste.packing.reference import relax_reference
from solderpaste.packing.relocation import RelocationAlgorithm

ALGORITHM = RelocationAlgorithm()

#: The thesis' values (SPEC.md section 2; 5.4.1 A, B; Table 5.1; Figures 5.18, 5.19, 5.23).
THESIS = [
    ("equal", None, 0.0, 0.602, 6.04),
    ("normal", "normal", 0.15, 0.6093, None),
    ("normal", "normal", 0.22, 0.62, None),
    ("lognormal", "lognormal", 0.30, 0.63, None),
    ("lognormal", "lognormal", 0.477, 0.65, None),
]


def peak_memory_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def radii_for(kind: str | None, std: float, n: int, rng) -> np.ndarray:
    if kind is None or std == 0.0:
        return np.ones(n)
    import solderpaste

    return solderpaste.load("distribution", kind, mean=1.0, std=std).sample(n, rng)


def warm_up() -> None:
    rng = np.random.default_rng(0)
    # Every kernel, those of large packings (planned sweeps, the Z-order layout, the 'grow'
    # screen) included: forced on at 300 particles, with 'grow' from the first round.
    # Two threads too (where the machine has them), with either plan: the walk through
    # space, then each half of the box in the sweep order.
    limits = {name: getattr(CellGrid, name) for name in
              ("SCHEDULE_MIN_N", "MORTON_MIN_N", "GROW_SCREEN_MIN_N", "THREAD_MIN_N",
               "SWEEP_ORDER_MAX_N")}
    short = RelocationAlgorithm(first_pass_blocks=2, blocks_per_round=3, grow_first_round=1)
    try:
        for name in limits:
            setattr(CellGrid, name, 0)
        for boundary, sweep_order in (("walls", 0), ("periodic", 0), ("walls", 10 ** 9)):
            CellGrid.SWEEP_ORDER_MAX_N = sweep_order
            state = generate_collective(np.abs(rng.normal(1.0, 0.2, 300)) + 0.1, rng,
                                        boundary=boundary)
            final, _ = short.relax(state, rng, tolerance=1e-3, max_sweeps=800)
            st.contact_numbers(final)
    finally:
        for name, value in limits.items():
            setattr(CellGrid, name, value)
    for boundary in ("walls", "periodic"):
        state = generate_collective(np.abs(rng.normal(1.0, 0.2, 300)) + 0.1, rng,
                                    boundary=boundary)
        final, _ = ALGORITHM.relax(state, rng, tolerance=1e-3, max_sweeps=400)
        st.contact_numbers(final)


def relax_equal(n: int, seed: int, *, tolerance=1e-4, boundary="walls", algorithm=ALGORITHM):
    rng = np.random.default_rng(seed)
    state = generate_collective(np.ones(n), rng, boundary=boundary)
    start = time.perf_counter()
    final, history = algorithm.relax(state, rng, tolerance=tolerance)
    return time.perf_counter() - start, final, history


def outcome(n: int, elapsed: float, final, hist) -> str:
    """The figures every whole relaxation reports, after its wall time ``elapsed`` [s]."""
    return (f"{hist.sweeps} sweeps, {elapsed / hist.sweeps / n * 1e9:6.1f} ns per "
            f"particle-sweep, density {final.packing_density:.4f}, converged "
            f"{hist.converged}, final mean overlap {hist.final_mean_overlap:.2e}, peak memory "
            f"{peak_memory_mib():.0f} MiB")


#: The particle numbers of the scaling measurements (up to ``--max-n``).
SIZES = (10_000, 30_000, 100_000, 300_000, 1_000_000)


def speed(args) -> None:
    print("== speed: equal spheres, walled cube, initial density 0.8, to d-epsilon 1e-4 ==")
    for n, repeats, target in ((3000, 3, 1.0), (20000, 1, 5.0), (100000, 1, 60.0)):
        times = []
        for seed in range(repeats):
            elapsed, final, hist = relax_equal(n, seed)
            times.append(elapsed)
        from solderpaste.packing._kernels import sweep_threads, threads_setting

        parts = 2 if n >= CellGrid.THREAD_MIN_N and sweep_threads() >= 2 else 1
        one = "sweeps in the random order" if n < CellGrid.SCHEDULE_MIN_N \
            else "planned sweeps in 1 thread"
        two = "each half of the box in the random order" if n < CellGrid.SWEEP_ORDER_MAX_N \
            else "planned"
        if parts == 1:
            how = one
        elif threads_setting() is not None:
            how = f"sweeps in 2 threads, {two}"
        else:
            how = f"each block as measured faster: {one}, or 2 threads, {two}"
        print(f"N = {n:>7d}: {min(times):8.2f} s (best of {repeats}; target {target:g} s; "
              f"{how}), " + outcome(n, min(times), final, hist))
        sys.stdout.flush()
    # The thesis' 30 rounds end short of the tolerance from about 10^5 particles on (the
    # overlaps relax more slowly in a larger packing): the same packing with rounds enough.
    n = 100_000
    rounds = 60
    elapsed, final, hist = relax_equal(n, 0, algorithm=RelocationAlgorithm(max_rounds=rounds))
    print(f"N = {n:>7d}: {elapsed:8.2f} s with up to {rounds} rounds "
          f"({hist.counters.get('rounds')} run, {hist.counters.get('expansions')} "
          "expansions), " + outcome(n, elapsed, final, hist))


def sweep_cost(n: int, seed: int = 0, sweeps: int = 40) -> tuple[float, float, int]:
    """Seconds per sweep near the end of a relaxation's first rounds (lists in use), and in
    the first sweeps (dense, cells searched)."""
    rng = np.random.default_rng(seed)
    state = generate_collective(np.ones(n), rng)
    history = ALGORITHM.relax(state, rng, tolerance=1e-4,
                              max_sweeps=ALGORITHM.first_pass_blocks * 10 + 150)[1]
    t = np.diff(history.elapsed_time)
    return float(np.median(t[-sweeps:])), float(np.median(t[1:10])), history.sweeps


def scaling(args) -> None:
    print("== scaling: cost per sweep against N (equal spheres, walled cube) ==")
    ns = [n for n in SIZES if n <= args.max_n]
    late, early = [], []
    for n in ns:
        start = time.perf_counter()
        t_late, t_early, done = sweep_cost(n)
        late.append(t_late)
        early.append(t_early)
        print(f"N = {n:>8d}: {t_late * 1e3:9.2f} ms per sweep late ({t_late / n * 1e9:6.1f} "
              f"ns per particle), {t_early * 1e3:9.2f} ms early; {done} sweeps in "
              f"{time.perf_counter() - start:6.1f} s, peak memory {peak_memory_mib():.0f} MiB")
        sys.stdout.flush()
    if len(ns) > 1:
        k_late = np.polyfit(np.log(ns), np.log(late), 1)[0]
        k_early = np.polyfit(np.log(ns), np.log(early), 1)[0]
        print(f"cost per sweep ~ N^k: k = {k_late:.3f} (late sweeps), {k_early:.3f} (first "
              f"sweeps), over N = {ns[0]} ... {ns[-1]} (target k <= 1.1)")


def whole(args) -> None:
    print("== whole relaxations against N (equal spheres, walled cube, to 1e-4): wall time, "
          "cost per sweep over the whole run, peak memory ==")
    ns = [n for n in SIZES if n <= args.max_n]
    costs = []
    for n in ns:
        elapsed, final, hist = relax_equal(n, 0)
        costs.append(elapsed / hist.sweeps)
        target = " (target 15 min, 2 GiB)" if n == 1_000_000 else ""
        print(f"N = {n:>8d}: {elapsed:8.1f} s{target}, " + outcome(n, elapsed, final, hist))
        sys.stdout.flush()
    if len(ns) > 1:
        k = np.polyfit(np.log(ns), np.log(costs), 1)[0]
        print(f"whole-run cost per sweep ~ N^k: k = {k:.3f} over N = {ns[0]} ... {ns[-1]} "
              f"(target k <= 1.1)")


def threads(args) -> None:
    print("== threads: the sweeps in one thread, in two (SOLDERPASTE_THREADS = 1, 2) and in "
          "the count each block chooses (unset), wall time, alternating in one run ==")
    from solderpaste.packing._kernels import sweep_threads

    before = os.environ.get("SOLDERPASTE_THREADS")
    os.environ.pop("SOLDERPASTE_THREADS", None)
    if sweep_threads() < 2:
        print("this process may run on one processor only: nothing to compare")
        return
    ways = ("1", "2", "chosen")
    try:
        for n in (3000, 20_000, 100_000):
            if n > args.max_n:
                continue
            times, centres = {w: [] for w in ways}, {}
            for rep in range(4 if n <= 20_000 else 1):
                for way in ways if rep % 2 == 0 else ways[::-1]:
                    if way == "chosen":
                        os.environ.pop("SOLDERPASTE_THREADS", None)
                    else:
                        os.environ["SOLDERPASTE_THREADS"] = way
                    elapsed, final, hist = relax_equal(n, 0)
                    times[way].append(elapsed)
                    centres[way] = final.centres
            med = {w: float(np.median(t)) for w, t in times.items()}
            same = all(np.array_equal(centres["1"], centres[w]) for w in ways)
            print(f"N = {n:>7d}: median of {len(times['1'])}: one thread {med['1']:7.2f} s, "
                  f"two {med['2']:7.2f} s, chosen {med['chosen']:7.2f} s (against one "
                  f"{med['chosen'] / med['1']:.2f}, against two {med['chosen'] / med['2']:.2f});"
                  f" all runs {', '.join(f'{w}: ' + ' '.join(f'{t:.2f}' for t in times[w]) for w in ways)};"
                  f" identical packings: {same}")
            sys.stdout.flush()
    finally:
        if before is None:
            os.environ.pop("SOLDERPASTE_THREADS", None)
        else:
            os.environ["SOLDERPASTE_THREADS"] = before


def reference(args) -> None:
    print("== speed-up against the plain O(N^2) reading (same algorithm, same numbers) ==")
    n, sweeps = 3000, 30
    state = generate_collective(np.ones(n), np.random.default_rng(7))
    start = time.perf_counter()
    plain, h_plain = relax_reference(ALGORITHM, state, np.random.default_rng(8),
                                     max_sweeps=sweeps)
    t_plain = time.perf_counter() - start
    start = time.perf_counter()
    fast, h_fast = ALGORITHM.relax(state, np.random.default_rng(8), max_sweeps=sweeps)
    t_fast = time.perf_counter() - start
    same = np.array_equal(plain.centres, fast.centres)
    print(f"N = {n}, the first {sweeps} sweeps from the same state and numbers: plain "
          f"{t_plain:.1f} s, numba {t_fast:.3f} s: speed-up {t_plain / t_fast:,.0f}x "
          f"(identical packings: {same})")
    # Late sweeps, where the lists carry the work: numba's cost per sweep against the plain
    # reading's (measured on the relaxed packing, 3 sweeps of the plain reading).
    final, hist = ALGORITHM.relax(state, np.random.default_rng(9), tolerance=1e-4)
    late = float(np.median(np.diff(hist.elapsed_time)[-500:]))
    short = RelocationAlgorithm(first_pass_blocks=1, sweeps_per_block=3, max_rounds=1,
                                settle_rounds=0)
    start = time.perf_counter()
    relax_reference(short, final, np.random.default_rng(10), max_sweeps=3)
    t_plain_late = (time.perf_counter() - start) / 3
    print(f"N = {n}, a sweep of the relaxed packing: plain {t_plain_late:.2f} s, numba "
          f"{late * 1e3:.2f} ms: speed-up {t_plain_late / late:,.0f}x; the whole relaxation "
          f"({hist.sweeps} sweeps): numba {hist.wall_time:.2f} s, plain about "
          f"{t_plain_late * hist.sweeps / 3600:.1f} h")


def wide(args) -> None:
    print("== a wide powder: log-normal, sigma(ln r) = 1 (size ratio above 100) ==")
    import solderpaste

    for n in (3000,):
        dist = solderpaste.load("distribution", "lognormal", log_mean=math.log(15e-6),
                                log_std=1.0)
        rng = np.random.default_rng(11)
        radii = dist.sample(n, rng)
        for boundary in ("walls", "periodic"):
            try:
                state = generate_collective(radii, rng, boundary=boundary)
            except Exception as exc:  # a periodic box may be too small for the largest
                print(f"N = {n}, {boundary}: {exc}")
                continue
            start = time.perf_counter()
            final, hist = ALGORITHM.relax(state, rng, tolerance=1e-4)
            elapsed = time.perf_counter() - start
            grid = CellGrid(final.centres, final.radii, final.box, periodic=final.periodic)
            print(f"N = {n}, {boundary}: size ratio {radii.max() / radii.min():.0f}, "
                  f"{grid.n_levels} levels, {elapsed:.1f} s, {hist.sweeps} sweeps, density "
                  f"{final.packing_density:.4f}, converged {hist.converged}, final mean "
                  f"overlap {hist.final_mean_overlap:.2e}")


def reproduce(args) -> None:
    print(f"== the thesis' values: 3000 particles, initial density 0.8, d-epsilon 1e-4, "
          f"{args.seeds} seeds (mean +- standard deviation over seeds) ==")
    boundaries = ("walls", "periodic") if args.boundary == "both" else (args.boundary,)
    for boundary in boundaries:
        print(f"-- {boundary} --")
        for label, kind, std, rho_thesis, z_thesis in THESIS:
            rows = []
            refused = 0
            start = time.perf_counter()
            for seed in range(args.seeds):
                rng = np.random.default_rng(1000 + seed)
                radii = radii_for(kind, std, 3000, rng)
                try:
                    state = generate_collective(radii, rng, boundary=boundary)
                except ValueError:  # a periodic box narrower than 5 largest radii
                    refused += 1
                    continue
                final, hist = ALGORITHM.relax(state, rng, tolerance=1e-4)
                contacts, counted = st.contact_numbers(final)
                core = st.core_packing_density(final) if boundary == "walls" \
                    else final.packing_density
                rows.append((final.packing_density, st.powder_packing_density(radii, final),
                             core, contacts[counted].mean(), hist.converged))
            rows = np.array(rows, dtype=float)
            mean, sd = rows.mean(axis=0), rows.std(axis=0, ddof=1)
            z_text = f" (thesis {z_thesis})" if z_thesis else ""
            print(f"{label:9s} std {std:5.3f}: density {mean[0]:.4f} +- {sd[0]:.4f} (thesis "
                  f"{rho_thesis}), sampled radii {mean[1]:.4f} +- {sd[1]:.4f}, core "
                  f"{mean[2]:.4f} +- {sd[2]:.4f}, contacts {mean[3]:.3f} +- {sd[3]:.3f}"
                  f"{z_text}; converged {int(rows[:, 4].sum())}/{len(rows)}"
                  + (f" ({refused} seeds refused: box too small)" if refused else "")
                  + f"; {(time.perf_counter() - start) / max(len(rows), 1):.1f} s per packing")
            sys.stdout.flush()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("what", nargs="?", default="all",
                        choices=("speed", "scaling", "whole", "reference", "threads",
                                 "wide", "reproduce", "all"))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--max-n", type=int, default=1_000_000)
    parser.add_argument("--boundary", default="both", choices=("walls", "periodic", "both"))
    args = parser.parse_args(argv)
    start = time.perf_counter()
    warm_up()
    print(f"JIT warm-up {time.perf_counter() - start:.1f} s")
    for name in ("speed", "scaling", "whole", "reference", "threads", "wide", "reproduce"):
        if args.what in (name, "all"):
            globals()[name](args)
    print(f"total {time.perf_counter() - start:.0f} s, peak memory {peak_memory_mib():.0f} MiB")


if __name__ == "__main__":
    main()
