"""Times the default run from Python (N = 100, 8 cycles), the same two cases as the criterion
group `python_overhead` of benches/simulate.rs: without samples and with the fields sampled
every output.sample_interval (numpy arrays out).

Two measures, because a shared machine's load moves wall times by tens of per cent between
processes: (1) the median wall time of `gelcrawl.run` over REPEATS runs, to set beside
criterion's; (2) within each run, the Python call's wall time against the library's own
`solver.wall_time_s` of that same run (the time integration, measured inside the library), so
both see the same load: everything else (the scenario's physics and problem set-up, the JSON
summary, the numpy arrays, the Python layer) is the overhead, an upper bound on what Python adds.

    python python/bench/overhead.py [REPEATS]
"""

import statistics
import sys
import time

import gelcrawl


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    s = gelcrawl.Scenario()
    for name, samples in [("default_unsampled", False), ("default_sampled", True)]:
        gelcrawl.run(s, samples=samples)  # warm-up
        walls, ratios = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = gelcrawl.run(s, samples=samples)
            wall = time.perf_counter() - t0
            walls.append(wall)
            ratios.append(wall / r.solver["wall_time_s"] - 1)
        print(
            f"python_overhead/{name}: median {statistics.median(walls) * 1e3:.1f} ms over {repeats} runs; "
            f"Python call over the library's integration time: median +{statistics.median(ratios) * 100:.2f} %, "
            f"min +{min(ratios) * 100:.2f} %"
        )


if __name__ == "__main__":
    main()
