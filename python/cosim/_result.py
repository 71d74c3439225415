"""A run's rows as NumPy arrays, pandas, the CLI's CSV and the animated view."""

from __future__ import annotations

import functools
import html
import os
from typing import TYPE_CHECKING, Any, Callable, Dict, Iterator, List, Mapping, Optional, TypeVar

from . import _native

if TYPE_CHECKING:
    import numpy
    import pandas

F = TypeVar("F", bound=Callable[..., Any])


class Result(Mapping[str, "numpy.ndarray"]):
    """The rows of a run: ``result["plant.theta"]`` is a read-only NumPy array, as is
    ``result["time"]`` (``result.time``); the keys are ``time`` then every recorded
    ``instance.variable`` in the CLI's column order.

    >>> result = cosim.run(stop_time=1)
    >>> result.to_pandas().plot(x="time", y="plant.theta")      # doctest: +SKIP
    >>> result.to_csv("results.csv")      # the bytes of `cosim run -o results.csv`
    >>> result.view("results.html")       # the animated robot; in a notebook, `result` alone
    """

    def __init__(self, native: _native.Run) -> None:
        self._native = native
        self._names: List[str] = ["time"] + native.names()
        self._arrays: Dict[str, "numpy.ndarray"] = {}

    def __getitem__(self, name: str) -> "numpy.ndarray":
        if name not in self._arrays:
            import numpy

            if name == "time":
                data = self._native.time()
            else:
                try:
                    index = self._names.index(name) - 1
                except ValueError:
                    raise KeyError("no column %r (columns: %s)" % (name, ", ".join(self._names))) from None
                data = self._native.series(index)
            self._arrays[name] = numpy.frombuffer(data, dtype=numpy.float64)
        return self._arrays[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    def __repr__(self) -> str:
        rows = self.rows
        span = "" if rows == 0 else ", t = %g to %g s" % (self.time[0], self.time[-1])
        return "<cosim.Result: %d rows of %d variables%s>" % (rows, len(self._names) - 1, span)

    @property
    def time(self) -> "numpy.ndarray":
        return self["time"]

    @property
    def rows(self) -> int:
        return self._native.rows()

    @property
    def units(self) -> Dict[str, Optional[str]]:
        """Each recorded variable's unit (None where it has none)."""
        return dict(zip(self._names[1:], self._native.units()))

    def to_pandas(self) -> "pandas.DataFrame":
        """A DataFrame with a ``time`` column and one column per variable."""
        import pandas

        return pandas.DataFrame({name: self[name] for name in self._names})

    def to_numpy(self) -> "numpy.ndarray":
        """A structured array with one field per column, as ``fmpy.simulate_fmu`` returns."""
        import numpy

        array = numpy.empty(self.rows, dtype=[(name, numpy.float64) for name in self._names])
        for name in self._names:
            array[name] = self[name]
        return array

    def to_csv(self, path: "str | os.PathLike[str]") -> None:
        """Writes the CSV that ``cosim run`` writes, byte for byte."""
        self._native.write_csv(os.fspath(path))

    def csv(self) -> str:
        """The CSV text that ``cosim run`` writes."""
        return self._native.csv().decode()

    def html(self, name: str = "cosim.run") -> str:
        """The animated view's page (docs/view.md), one self-contained HTML file."""
        return self._native.view(name)

    def view(self, path: "str | os.PathLike[str]") -> str:
        """Writes the animated view's page to ``path`` (as ``cosim run --view`` would
        beside the CSV of the same name); the path."""
        path = os.fspath(path)
        page = self.html(os.path.splitext(path)[0] + ".csv")
        with open(path, "w", encoding="utf-8") as out:
            out.write(page)
        return path

    def _repr_html_(self) -> str:
        """The view inline in a notebook, in a frame of its own (its script and style stay
        apart from the notebook's)."""
        page = html.escape(self.html(), quote=True)
        return '<iframe srcdoc="%s" style="width: 100%%; height: 760px; border: 0"></iframe>' % page


def with_results(function: F) -> F:
    """Makes the ``partial`` of an exception raised by ``function`` a :class:`Result`."""

    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return function(*args, **kwargs)
        except BaseException as error:
            partial = getattr(error, "partial", None)
            if isinstance(partial, _native.Run):
                # A failure before the first row computed nothing.
                error.partial = Result(partial) if partial.rows() else None  # type: ignore[attr-defined]
            raise

    return wrapper  # type: ignore[return-value]
