"""Faulty chunk tasks that the sweep's fault tests pass as ``sweep(..., task=)``.

They live in a module, not in the test file, so that Dask pickles them by
reference and its worker processes import them from here: LocalCluster's
workers start with this process's sys.path, which holds the checkout root.
"""
import os

from bikemodels.whipple.sweep import evaluate_chunk


class KillWorkerOnce:
    """``evaluate_chunk``, except that the first call of all kills its worker
    process (as a crash would); creating ``marker`` records that it fired."""

    def __init__(self, marker):
        self.marker = os.fspath(marker)

    def __call__(self, base_values, names, points, speeds):
        try:  # O_EXCL: one call wins, even with two workers starting at once
            os.close(os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:
            return evaluate_chunk(base_values, names, points, speeds)
        os._exit(1)


class FailChunkAt:
    """``evaluate_chunk``, except that the chunk whose first point has the
    first varied parameter at ``value`` raises on every try."""

    def __init__(self, value):
        self.value = float(value)

    def __call__(self, base_values, names, points, speeds):
        if len(points) and points[0, 0] == self.value:
            raise RuntimeError(f"injected failure at {names[0]} = {self.value:g}")
        return evaluate_chunk(base_values, names, points, speeds)
