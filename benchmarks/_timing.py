"""The timing helper every benchmark uses: best wall time of a few repeats, measured in this process."""
import time


def best_of(fn, repeats=3):
    """Smallest wall time of ``repeats`` calls of ``fn`` (seconds)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)
