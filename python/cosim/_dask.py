"""A study as shards on a Dask cluster: each task runs ``cosim.sweep(study, shard=(i, n))``
on a worker (which needs this package installed and the study's files at the same paths:
one machine, a LocalCluster, or a shared file system), and the rows are merged in run
order. A task that fails is retried twice; a shard that still fails raises
:class:`cosim.Error` naming it, with every other shard's rows on ``partial``."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, List, Optional, Tuple

from . import _native

if TYPE_CHECKING:
    import pandas

RETRIES = 2


def run_shard(study: Any, index: int, count: int, jobs: int, isolated: bool) -> "pandas.DataFrame":
    """One task: the rows of shard ``index`` of ``count``."""
    from ._sweep import sweep

    return sweep(study, jobs=jobs, progress=False, shard=(index, count), isolated=isolated)


def sweep_on(client: Any, study: Any, jobs: int, progress: bool, shard: Optional[Any],
             isolated: bool) -> "pandas.DataFrame":
    import pandas
    from dask.distributed import as_completed

    if shard is not None:
        raise _native.Error("sweep: shard and client do not go together (the client makes the shards)")
    workers = max(1, len(client.scheduler_info()["workers"]))
    count = 4 * workers
    futures: Dict[Any, int] = {
        client.submit(run_shard, study, index, count, jobs, isolated, retries=RETRIES, pure=False,
                      key="cosim-shard-%d-of-%d" % (index, count)): index
        for index in range(1, count + 1)
    }
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=count, unit="shard", desc="cosim.sweep on Dask")
    frames: List["pandas.DataFrame"] = []
    failures: List[Tuple[int, str]] = []
    for future in as_completed(futures):  # type: ignore[no-untyped-call]
        try:
            frames.append(future.result())
        except Exception as error:  # a task's failure after its retries: keep the others
            failures.append((futures[future], str(error)))
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    merged = pandas.concat(frames).sort_values("run", kind="stable").reset_index(drop=True) if frames else None
    if failures:
        shown = "; ".join("shard %d/%d: %s" % (index, count, message) for index, message in sorted(failures))
        failure = _native.Error("%d of %d shards failed after %d retries: %s" % (len(failures), count, RETRIES, shown))
        failure.partial = merged
        raise failure
    assert merged is not None
    return merged
