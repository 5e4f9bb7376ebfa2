"""lincov-mc for Python: load and validate a scenario, run LinCov, the Monte Carlo, their
comparison and the midcourse plan, and read the results as numpy arrays (docs/python.md).

    import lincov_mc
    s = lincov_mc.load("scenarios/translational.toml")
    lc = lincov_mc.lincov(s)
    lc.sigma("report_D_true", "arrival-", "rel.r")       # 1-sigma per LVLH axis [m]

The numbers are those the command line writes, to the bit: the module calls the same code.
Every run releases the GIL. Bad input raises InputError with the file, line and key.
"""

from ._core import (  # noqa: F401
    Comparison,
    InputError,
    LinCovResults,
    MonteCarloResults,
    Plan,
    Results,
    Scenario,
    __version__,
    compare,
    lincov,
    load,
    montecarlo,
    plan,
)


def validate(path, overrides=None):
    """Validates a scenario file completely and returns what `lincov-mc validate` prints."""
    return load(path, overrides).describe()


def open_store(folder_or_file, mode="r"):
    """The HDF5 sample store of a Monte Carlo run (its output folder, or store.h5 itself),
    opened with h5py. Its datasets and attributes: docs/outputs.md, "The sample store"."""
    import os

    import h5py

    path = os.fspath(folder_or_file)
    if os.path.isdir(path):
        path = os.path.join(path, "store.h5")
    return h5py.File(path, mode)


def store_description(store):
    """The store's `description` attribute (layouts, key-time and maneuver names) as a dict."""
    import json

    return json.loads(store.attrs["description"])


def _store(self):
    """The run's sample store opened with h5py (a run made with out=DIR)."""
    if self.folder is None:
        raise ValueError("this run has no output folder: run montecarlo(..., out=DIR)")
    return open_store(self.folder)


MonteCarloResults.store = _store
