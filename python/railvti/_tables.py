"""A log's channels as NumPy arrays (and polars frames).

The columns are the log crate's (``railvti_log::tables``), the one definition
``railvti analyze export`` also uses: nested fields are dotted names
(``timestamp.sec``), an array of objects gives one row per element with the
element's fields prefixed by the array's name (``wheels.force_n``) and its
position in ``<array>.index``, and every row starts with ``log_time_ns``.
"""

from __future__ import annotations

from typing import Any, Dict, Iterator, List, Optional, Sequence

import numpy as np

#: The column every row of every channel starts with: the message's log time (ns).
LOG_TIME_COLUMN = "log_time_ns"


def _column(kind: str, values: Any, valid: Optional[np.ndarray]) -> np.ndarray:
    """One column as the user gets it (see :class:`Channel`)."""
    if kind in ("float", "int", "bool"):
        if valid is None:
            return values
        return np.ma.masked_array(values, mask=~valid)
    if kind == "str":
        out = np.empty(len(values), dtype=object)
        out[:] = values
        return out
    if kind == "list2d":
        return values
    if kind == "list":
        out = np.empty(len(values), dtype=object)
        out[:] = values
        return out
    if kind == "null":
        return np.ma.masked_all(values, dtype=float)
    raise ValueError(f"unknown column kind {kind!r}")


def _polars_series(name: str, kind: str, values: Any, valid: Optional[np.ndarray]):
    """One column as the polars series ``railvti analyze`` makes of it."""
    import polars as pl

    if kind in ("float", "int", "bool"):
        dtype = {"float": pl.Float64, "int": pl.Int64, "bool": pl.Boolean}[kind]
        if valid is None:
            return pl.Series(name, values, dtype=dtype)
        items = [v if ok else None for v, ok in zip(values.tolist(), valid.tolist())]
        return pl.Series(name, items, dtype=dtype)
    if kind == "str":
        return pl.Series(name, values, dtype=pl.String)
    if kind == "list2d":
        return pl.Series(name, values.tolist(), dtype=pl.List(pl.Float64))
    if kind == "list":
        items = [None if v is None else v.tolist() for v in values]
        return pl.Series(name, items, dtype=pl.List(pl.Float64))
    if kind == "null":
        return pl.Series(name, [None] * values, dtype=pl.Null)
    raise ValueError(f"unknown column kind {kind!r}")


def frame(columns: List[tuple]):
    """A table's columns ``[(name, kind, values, valid)]`` as the
    ``polars.DataFrame`` ``railvti analyze`` makes of them (needs polars)."""
    try:
        import polars as pl
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("railvti.stats needs the polars package: pip install polars") from e
    return pl.DataFrame([_polars_series(*c) for c in columns])


class Channel:
    """One channel of a log: its table, column by column.

    ``channel["wheels.force_n"]`` is a NumPy array with one value per row:
    ``float64``, ``int64`` or ``bool`` for numbers (a ``numpy.ma`` masked
    array where some rows have no value, as when a message holds two arrays),
    an ``object`` array of ``str`` (or None) for text, and for lists of
    numbers (the rail's deflection ``w_m`` along ``x_m``) a 2-D ``float64``
    array, rows by list items, when every row holds a list of the same
    length (else an ``object`` array of 1-D arrays).
    """

    def __init__(self, topic: str, raw: Dict[str, Any]):
        #: The channel's topic (``/contact/wheel_rail``).
        self.topic: str = topic
        #: Its JSON schema's name (``railvti.ContactState``).
        self.schema: str = raw["schema"]
        #: Messages on the channel.
        self.messages: int = raw["messages"]
        #: Rows of the table.
        self.rows: int = raw["rows"]
        self._raw: List[tuple] = raw["columns"]
        self._by_name = {c[0]: c[1:] for c in self._raw}
        self._arrays: Dict[str, np.ndarray] = {}

    @property
    def names(self) -> List[str]:
        """The column names, in the order they first appear."""
        return [c[0] for c in self._raw]

    @property
    def columns(self) -> Dict[str, np.ndarray]:
        """Every column by name, in the order they first appear."""
        return {name: self[name] for name in self.names}

    def __getitem__(self, name: str) -> np.ndarray:
        array = self._arrays.get(name)
        if array is None:
            try:
                kind, values, valid = self._by_name[name]
            except KeyError:
                raise KeyError(
                    f"{self.topic}: no column {name!r}; the columns are {', '.join(self.names)}"
                ) from None
            array = self._arrays[name] = _column(kind, values, valid)
        return array

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return self.rows

    def __repr__(self) -> str:
        return f"Channel({self.topic!r}, {self.messages} messages, {self.rows} rows, {len(self._raw)} columns)"

    def to_polars(self):
        """The table as a ``polars.DataFrame``, with the columns and types of
        ``railvti analyze export`` (needs the ``polars`` package)."""
        try:
            import polars as pl
        except ImportError as e:  # pragma: no cover - depends on the machine
            raise ImportError(
                "Channel.to_polars needs the polars package: pip install polars"
            ) from e
        return pl.DataFrame([_polars_series(*c) for c in self._raw])

    def per_message(self, name: str) -> np.ndarray:
        """Column ``name`` of an array of objects (``wheels.force_n``) as a
        2-D array: messages by elements (every message must hold the same
        number of elements, as the wheels, probes and bodies of a run do)."""
        column = self[name]
        k = self._elements_per_message()
        if k == 0:
            return np.asarray(column).reshape(0, 0)
        return column.reshape(-1, k)

    def _elements_per_message(self) -> int:
        if self.rows == 0:
            return 0
        t = np.asarray(self[LOG_TIME_COLUMN])
        k = int(np.count_nonzero(t == t[0]))
        if self.rows % k != 0 or not np.all(t.reshape(-1, k) == t.reshape(-1, k)[:, :1]):
            raise ValueError(
                f"{self.topic}: the messages hold different numbers of rows; "
                "per_message needs the same number in every message"
            )
        return k


class Elements:
    """The elements of an array of objects in one channel (the wheels of
    ``/contact/wheel_rail``, the probes of ``/track/probes``, the bodies of
    ``/vehicle/state``), message by message.

    ``names`` are the elements' names, ``t_s`` the messages' times (s), and
    ``elements["force_n"]`` (the field's name in the log, without the
    array's prefix) a 2-D array: messages by elements.
    """

    def __init__(self, channel: Channel, prefix: str, name_fields: Sequence[str]):
        self.channel = channel
        self.prefix = prefix
        k = channel._elements_per_message()
        names = [channel[f] for f in name_fields]
        #: The elements' names, in the log's order (``car1.wheel1`` ...).
        self.names: List[str] = [".".join(str(n[i]) for n in names) for i in range(k)]
        #: The messages' simulated times (s).
        self.t_s: np.ndarray = np.asarray(channel["t_s"])[::k] if k else np.empty(0)
        #: The fields, without the array's prefix.
        self.fields: List[str] = [
            c[len(prefix) + 1 :]
            for c in channel.names
            if c.startswith(prefix + ".")
            and "." not in c[len(prefix) + 1 :]
            and c[len(prefix) + 1 :] != "index"
        ]

    def __getitem__(self, field: str) -> np.ndarray:
        return self.channel.per_message(f"{self.prefix}.{field}")

    def __repr__(self) -> str:
        return f"Elements({self.channel.topic!r}: {self.names}, fields {self.fields})"
