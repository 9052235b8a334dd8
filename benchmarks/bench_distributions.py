"""Cost of the size distributions' volume-weighted views against their number-weighted cdf.

Run on demand (not a test)::

    python benchmarks/bench_distributions.py [--size N] [--repeat R]

For the truncated normal (whose volume-weighted cdf needs partial moments, by a recurrence
where it does not cancel and a Gauss-Legendre integral below the peak of ``s^k f(s)`` where it
would), times ``cdf`` of the number-weighted distribution and of its volume-weighted view on
``N`` (default 10**5) radii, alternating, best of ``R`` runs, and prints the ratio. Measured
when the integral was cut to the pieces each radius needs: 7-10.5 (it had been 18.5-23).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import solderpaste

#: (label, parameters of the normal distribution, upper end of the radii)
CASES = [
    ("N(1, 0.2^2)", {"mean": 1.0, "std": 0.2}, 2.2),
    ("N(1, 1^2)", {"mean": 1.0, "std": 1.0}, 7.0),
    ("N(15 um, 2 um^2)", {"mean": 15e-6, "std": 2e-6}, 30e-6),
]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args(argv)
    for label, params, top in CASES:
        model = solderpaste.load("distribution", "normal", **params)
        view = model.volume_weighted()
        r = np.linspace(0.0, top, args.size)
        model.cdf(r), view.cdf(r)  # untimed: first use
        number, volume = [], []
        for _ in range(args.repeat):
            start = time.perf_counter()
            model.cdf(r)
            number.append(time.perf_counter() - start)
            start = time.perf_counter()
            view.cdf(r)
            volume.append(time.perf_counter() - start)
        print(f"{label:>18}: number cdf {min(number) * 1e3:7.2f} ms, volume-weighted cdf "
              f"{min(volume) * 1e3:7.2f} ms, ratio {min(volume) / min(number):5.1f} "
              f"({args.size} radii, best of {args.repeat})")


if __name__ == "__main__":
    main()
