"""How many threads a packing's planned sweeps use: one or two, chosen by measurement.

A planned sweep in two threads runs the two halves of the box at once, each thread waiting at
the seam for the other's particles (:mod:`solderpaste.packing._kernels`). Whether that pays
depends on the machine, not on the packing: on one 2-core machine whole relaxations of 3000
particles took 0.84 of the time of one thread; on another, a virtual machine whose host took
its second processor away whenever both were busy (its steal time rose from 0.1 s to 2.2 s in
a 5 s run), two threads took 1.0 to 2.3 times as long at 3000, and at 2x10^4 blocks of sweeps
in two threads took 1.3 times as long as blocks in one in one hour, and whole runs 0.75 in
the next. Both give the same packing to
the last bit, so the count is a free choice: :class:`ThreadChoice` makes it block by block
(a block is the sweeps of one sweep order, whose plan is made anew anyway) from the time the
sweeps with lists of the last blocks took in each count, trying the other count now and then.
"""

from __future__ import annotations

from collections import deque
from statistics import median

__all__ = ["ThreadChoice"]


class ThreadChoice:
    """The thread count of each block of sweeps: the one whose recent blocks were faster.

    The first :attr:`TRIAL_BLOCKS` blocks alternate (1, 2, 2, 1, ...); after them each block
    takes the count whose last :attr:`WINDOW` measured blocks have the lower median seconds
    per sweep, and every :attr:`EXPLORE_EVERY`-th block the other count, so that a change of
    the machine's conditions is seen. Only sweeps with lists are timed (the thread count acts
    on them alone): a block of the dense start measures nothing. It draws no random numbers:
    the choices depend on the timings only, and the packing does not depend on them at all.
    The grid makes one only where two threads are allowed (``CellGrid.threads`` in
    :mod:`solderpaste.packing._kernels`).
    """

    TRIAL_BLOCKS = 4
    WINDOW = 5
    EXPLORE_EVERY = 12

    def __init__(self) -> None:
        self._times: dict[int, deque] = {1: deque(maxlen=self.WINDOW),
                                         2: deque(maxlen=self.WINDOW)}
        self._blocks = 0
        self.threads = self._trial(0)
        self._sum = 0.0
        self._count = 0

    @staticmethod
    def _trial(block: int) -> int:
        return 1 if (block + block // 2) % 2 == 0 else 2

    def record(self, seconds: float) -> None:
        """Count one sweep with lists of the current block, of ``seconds`` [s] wall time."""
        self._sum += seconds
        self._count += 1

    def next_block(self) -> int:
        """Close the current block and return the thread count of the next one."""
        if self._count:
            self._times[self.threads].append(self._sum / self._count)
        self._sum, self._count = 0.0, 0
        self._blocks += 1
        b = self._blocks
        if b < self.TRIAL_BLOCKS or not (self._times[1] and self._times[2]):
            self.threads = self._trial(b)
        else:
            best = 1 if median(self._times[1]) <= median(self._times[2]) else 2
            self.threads = 3 - best if b % self.EXPLORE_EVERY == 0 else best
        return self.threads

    def summary(self) -> dict[int, float]:
        """The median seconds per sweep of each count's recent blocks (NaN if none)."""
        return {k: (median(v) if v else float("nan")) for k, v in self._times.items()}
