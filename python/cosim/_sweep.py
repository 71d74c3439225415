"""``cosim.sweep()``: a parameter study, as ``cosim sweep`` runs it, into a DataFrame."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from typing import TYPE_CHECKING, Any, Callable, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

from . import _native
from ._data import worker_program
from ._settings import PathLike

if TYPE_CHECKING:
    import pandas

StudyArg = Union[PathLike, Mapping[str, Any]]
Shard = Union[str, Tuple[int, int]]


def sweep(
    study: StudyArg,
    *,
    jobs: Optional[int] = None,
    progress: bool = True,
    client: Any = None,
    shard: Optional[Shard] = None,
    isolated: bool = True,
) -> "pandas.DataFrame":
    """Runs every run of a study (docs/sweep.md) and returns one row per run: the same
    rows and columns as ``cosim sweep``'s CSV (``run``, each varied parameter, each metric,
    ``stopped_at`` with a stop condition, ``error``), the same values bit for bit (NaN where
    the CSV has an empty field, None where a run has no error).

    ``study``: a study file, or a dict in its format (``system`` relative to the current
    folder). ``jobs``: threads (default: one per core). ``progress``: a tqdm bar, in a
    terminal or a notebook. ``client``: a ``dask.distributed.Client``: the study runs as
    shards on its workers (each with ``jobs`` threads, default 1), merged in run order.
    ``shard``: only the ``i``-th of ``n`` consecutive parts, ``"i/n"`` or ``(i, n)``.
    ``isolated``: each thread runs its runs in a worker process (the packaged ``cosim``
    binary, as ``cosim sweep`` does), so an FMU that crashes, exits or hangs costs its run,
    a row with its ``error``, and never the interpreter; False runs them on threads of
    this process (``--no-isolation``). The rows are the same either way.

    >>> frame = cosim.sweep("examples/pd-gains.json")                    # doctest: +SKIP
    >>> frame.pivot(index="controller.k_tilt", columns="controller.k_tilt_rate",
    ...             values="wobble")                                     # doctest: +SKIP

    Raises :class:`cosim.Error` with the CLI's message for a study that does not check;
    a run that fails is a row with its ``error``. Ctrl-C (:class:`cosim.Interrupted`) keeps
    the rows of the runs completed before, in run order, on the exception's ``partial``.
    """
    if client is not None:
        from ._dask import sweep_on

        return sweep_on(client, absolute(study), jobs or 1, progress, shard, isolated)
    shard_text = None if shard is None else shard_argument(shard)
    with _bar(progress) as report, _worker(study, isolated) as worker:
        try:
            columns = _native.sweep(_source(study), shard_text, jobs, report, worker)
        except BaseException as error:
            partial = getattr(error, "partial", None)
            if isinstance(partial, list):
                error.partial = frame(partial)  # type: ignore[attr-defined]
            raise
    return frame(columns)


@contextlib.contextmanager
def _worker(study: StudyArg, isolated: bool) -> Iterator[Optional[Tuple[str, str]]]:
    """The worker processes' program and study file: the study's own file, or a dict
    written to a temporary one (its ``system`` made absolute); None without isolation."""
    if not isolated:
        yield None
    elif isinstance(study, Mapping):
        with tempfile.TemporaryDirectory(prefix="cosim-study-") as folder:
            path = os.path.join(folder, "study.json")
            with open(path, "w", encoding="utf-8") as out:
                json.dump(absolute(study), out)
            yield (worker_program(), path)
    else:
        yield (worker_program(), os.fspath(study))


def frame(columns: Sequence[Tuple[str, List[Any]]]) -> "pandas.DataFrame":
    """The native columns as a DataFrame, in the CSV's order."""
    import pandas

    data = {}
    for name, values in columns:
        dtype = "int64" if name == "run" else ("object" if name == "error" else "float64")
        data[name] = pandas.Series(values, dtype=dtype)
    return pandas.DataFrame(data)


def shard_argument(shard: Shard) -> str:
    """``(i, n)`` or ``"i/n"`` as ``--shard`` takes it."""
    if isinstance(shard, str):
        return shard
    index, count = shard
    return "%d/%d" % (index, count)


def absolute(study: StudyArg) -> StudyArg:
    """The study with its paths absolute, for workers in other folders."""
    if isinstance(study, Mapping):
        study = dict(study)
        if "system" in study:
            study["system"] = os.path.abspath(os.fspath(study["system"]))
        return study
    return os.path.abspath(os.fspath(study))


def _source(study: StudyArg) -> Union[str, Tuple[str, str]]:
    if isinstance(study, Mapping):
        return (json.dumps(study), os.getcwd())
    return os.fspath(study)


class _bar:
    """A tqdm bar fed by the native progress callback (done, total); nothing when off."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.bar: Any = None

    def __enter__(self) -> Optional[Callable[[int, int], None]]:
        return self.update if self.enabled else None

    def update(self, done: int, total: int) -> None:
        if self.bar is None:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, unit="run", desc="cosim.sweep")
        self.bar.update(done - self.bar.n)

    def __exit__(self, *exception: Any) -> None:
        if self.bar is not None:
            self.bar.close()
