"""Times the default run from Python (N = 100, 8 cycles), the same two cases as the criterion
group `python_overhead` of benches/simulate.rs: without samples and with the fields sampled
every output.sample_interval (numpy arrays out). Prints the median of REPEATS runs each.

    python python/bench/overhead.py [REPEATS]
"""

import statistics
import sys
import time

import gelcrawl


def median_time(f, repeats):
    f()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    s = gelcrawl.Scenario()
    for name, samples in [("default_unsampled", False), ("default_sampled", True)]:
        med, best = median_time(lambda: gelcrawl.run(s, samples=samples), repeats)
        print(f"python_overhead/{name}: median {med * 1e3:.1f} ms, best {best * 1e3:.1f} ms over {repeats} runs")


if __name__ == "__main__":
    main()
