"""Does a call release the GIL? Watch another Python thread run while it does."""
import threading
import time

import numpy as np


def longest_stall(call):
    """Run ``call`` in a worker thread while this thread spins; return
    (duration of the call, longest stretch of it in which this thread did
    not get to run) [s]. A call holding the GIL stalls this thread for all
    of its duration; one releasing it, for the switch interval (5 ms) and
    whatever Python set-up surrounds its C loop."""
    span = {}

    def work():
        span["start"] = time.perf_counter()
        call()
        span["end"] = time.perf_counter()

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    inside = [t for t in ticks if span["start"] <= t <= span["end"]]
    edges = [span["start"]] + inside + [span["end"]]
    return span["end"] - span["start"], float(max(np.diff(edges)))


def holds_the_gil():
    """A control that holds the GIL for about 0.2-0.5 s (one C-level call)."""
    return sum(range(10_000_000))
