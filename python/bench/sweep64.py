"""A 64-point sweep from Python (8 ratchets s/w x 8 confinements c, the default scenario
otherwise: N = 100, 8 cycles) on one thread and on all cores; prints both wall times and the
speed-up, and the CPU seconds per wall second of each (the cores the sweep kept busy; on a
machine shared with other work the speed-up is bounded by the cores left free). The points run
in the library's rayon pool with the GIL released.

    python python/bench/sweep64.py
"""

import os
import tempfile
import time
from pathlib import Path

import gelcrawl

ROOT = Path(__file__).resolve().parents[2]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "sweep64.sweep.toml"
        spec.write_text(
            f'base = "{ROOT / "scenarios" / "paper-c0.67-sw0.5.toml"}"\n'
            '[[axis]]\nkey = "friction.s_over_w"\nstart = 0.15\nstop = 0.5\ncount = 8\n'
            '[[axis]]\nkey = "geometry.confinement"\nstart = 0.2\nstop = 0.9\ncount = 8\n'
        )
        times, cpu, tables = {}, {}, {}
        for jobs in [1, None]:
            t0, c0 = time.perf_counter(), time.process_time()
            tables[jobs] = gelcrawl.sweep(spec, jobs=jobs)
            times[jobs] = time.perf_counter() - t0
            # CPU seconds of all the process's threads per wall second: the cores kept busy
            cpu[jobs] = (time.process_time() - c0) / times[jobs]
        assert len(tables[1]) == 64
        assert tables[1].equals(tables[None]), "the parallel sweep differs from the sequential one"
        cores = os.cpu_count()
        print(f"64-point sweep from Python: 1 thread {times[1]:.2f} s, all {cores} cores {times[None]:.2f} s, "
              f"speed-up {times[1] / times[None]:.2f}; cores busy {cpu[1]:.2f} and {cpu[None]:.2f} "
              f"(load average after: {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
