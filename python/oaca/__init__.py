"""OACA, the Overshoot Avoiding Control Algorithm, for rigid robots.

The layers of the Rust library, with its names:

- ``Oaca`` and ``StatefulOaca``: the per-axis law in error space;
- ``Robot``: rigid-body dynamics and kinematics of the article's two-link arm or a URDF
  robot, one state or a batch;
- ``Controller``: the cycle API, one control period at a time, for a loop you run (an
  external simulator, a robot);
- ``run`` and ``sweep``: a config run as ``oaca run`` runs it, and a sweep as
  ``oaca sweep run`` runs it.

Bad input raises ``ValueError`` or ``TypeError`` with the command line's messages.
"""

from __future__ import annotations

import json
import os
import tempfile
import warnings
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from ._oaca import LAWS, Controller, Oaca, Robot, StatefulOaca, __version__
from ._oaca import _run, _sweep

__all__ = [
    "LAWS",
    "Controller",
    "Oaca",
    "Robot",
    "StatefulOaca",
    "run",
    "sweep",
    "__version__",
    "law_names",
]

PathLike = Union[str, "os.PathLike[str]"]


def run(
    config: Union[PathLike, Dict[str, Any]], out: Optional[PathLike] = None
) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """Runs one experiment, as ``oaca run CONFIG`` does.

    ``config`` is the path of a TOML config, or a dict with the TOML's keys (relative
    paths in a dict are taken from the working directory). With ``out``, the run's files
    (``run.csv``, ``summary.json``, the tracking figure) are written there as the command
    line writes them.

    Returns ``(series, summary)``. ``series`` maps ``t`` to the sample times, shape
    ``(N,)``; ``q``, ``dq``, ``q_ref``, ``tau`` (applied) and ``tau_cmd`` (commanded) to
    ``(N, dof)`` arrays; ``x`` and ``x_ref`` to the tool point, ``(N, task_dim)``;
    ``laws`` to ``(N, axes)`` uint8 codes into ``oaca.LAWS``; ``joint_names`` to the joints;
    and for a shaped reference ``q_target`` and ``x_target`` to the raw targets the metrics
    are measured against. ``summary`` is ``summary.json``'s dict.

    A run that diverged or left the model's range stops early: its series end there,
    ``summary["stopped"]`` says why, and a ``RuntimeWarning`` is issued.
    """
    series, summary = _run(config, None if out is None else os.fspath(out))
    summary = json.loads(summary)
    if summary.get("stopped"):
        warnings.warn(f"the run stopped early: {summary['stopped']}", RuntimeWarning, stacklevel=2)
    return series, summary


def sweep(
    path: PathLike,
    shard: Optional[Tuple[int, int]] = None,
    jobs: Optional[int] = None,
    out: Optional[PathLike] = None,
    restart: bool = False,
):
    """Runs a sweep file, as ``oaca sweep run`` does, and returns its results as a
    ``pyarrow.Table`` (with pandas installed, ``.to_pandas()`` gives a DataFrame), one row
    per run in ``run`` order.

    ``shard=(k, n)`` (1-based) runs the runs with ``run % n == k - 1`` only. ``jobs`` is the
    number of worker threads (default: one per core). ``out`` keeps the results directory
    (``results.parquet``, ``results.csv``): a sweep interrupted there resumes where it
    stopped, unless ``restart``. Without ``out`` the sweep runs in a temporary directory
    that is removed. The GIL is released while the sweep runs, and Ctrl-C stops it at its
    next run with ``KeyboardInterrupt`` (with ``out``, a later call resumes from the chunks
    finished by then).
    """
    import pyarrow.parquet as pq

    if shard is not None:
        if not (isinstance(shard, tuple) and len(shard) == 2):
            raise TypeError(f"shard must be a tuple (k, n), got {shard!r}")
    if out is not None:
        directory = _sweep(os.fspath(path), os.fspath(out), shard, jobs, restart)
        return pq.read_table(os.path.join(directory, "results.parquet"))
    with tempfile.TemporaryDirectory(prefix="oaca-sweep-") as tmp:
        directory = _sweep(os.fspath(path), os.path.join(tmp, "sweep"), shard, jobs, True)
        # Read whole into memory, so the table outlives the directory.
        return pq.read_table(os.path.join(directory, "results.parquet"), memory_map=False)


def law_names(codes: np.ndarray) -> np.ndarray:
    """The names of the law codes ``update_many`` and ``run`` give, as a string array."""
    return np.asarray(LAWS)[np.asarray(codes)]

