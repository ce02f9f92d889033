"""Type stubs of railvti's native module (crates/python): the Rust half of
the package. Use the functions of ``railvti`` itself; these return the raw
pieces it shapes."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

__version__: str

#: One column: (name, kind, values, valid). kind is "float", "int", "bool"
#: (values an ndarray; valid None or a bool ndarray), "str" (a list of str or
#: None), "list2d" (a 2-D float64 ndarray), "list" (a list of 1-D arrays or
#: None) or "null" (values the row count).
Column = Tuple[str, str, Any, Optional[np.ndarray]]

#: A channel: {"schema": str, "messages": int, "rows": int, "columns": [Column]}.
RawChannel = Dict[str, Any]

def simulate(
    scenario: Union[None, str, os.PathLike, Mapping[str, Any]] = None,
    *,
    overrides: Optional[Mapping[str, Any]] = None,
    log: Optional[str] = None,
    force: bool = False,
    channels: Optional[Sequence[str]] = None,
) -> Dict[str, Any]:
    """Runs a scenario with the GIL released: {"summary_json": str (simulate
    --json's text), "channels": {topic: RawChannel}, "log": str | None}."""

def simulate_many(
    scenarios: Sequence[Union[None, str, os.PathLike, Mapping[str, Any]]],
    *,
    overrides: Optional[Mapping[str, Any]] = None,
    channels: Optional[Sequence[str]] = None,
) -> List[Dict[str, Any]]:
    """Runs the scenarios with the GIL released, those of one mesh stepped
    together: a list of what :func:`simulate` returns (no logs)."""

def scenario(
    scenario: Union[None, str, os.PathLike, Mapping[str, Any]] = None,
    *,
    overrides: Optional[Mapping[str, Any]] = None,
) -> str:
    """The resolved scenario as JSON text."""

def read_log(path: str) -> Dict[str, Any]:
    """A log's channels ({topic: RawChannel}), metadata, skipped channels,
    message count, size, damage (None or (truncated, reason, recovered)),
    summary_json and scenario_json (None where the log has none)."""

def stats(
    runs: List[Tuple[str, List[Any]]],
    peaks: List[Tuple[str, List[Any]]],
    line: Optional[List[Tuple[str, List[Any]]]] = None,
    *,
    thresholds: Sequence[Tuple[str, float]] = ...,
    bin_m: Optional[float] = None,
    outputs: Sequence[str] = ...,
) -> Dict[str, Any]:
    """The tables of ``railvti analyze stats`` from the given tables (each
    ``[(column, values)]``): {table name: [Column]}, "runs": int,
    "left_out": [(file, why)]."""

def calibrate(
    scenario: Union[None, str, os.PathLike, Mapping[str, Any]] = None,
    *,
    measured: str,
    fit: Sequence[str] = ...,
    fit_field: Optional[str] = None,
    section_m: Optional[float] = None,
    sensor_offset_m: float = 1.22,
    at_m: Optional[float] = None,
    max_iterations: int = 30,
    overrides: Optional[Mapping[str, Any]] = None,
) -> Tuple[str, str]:
    """Fits the unknowns to the measurement with the GIL released:
    (the JSON text of ``railvti calibrate --json``, the calibrated scenario
    as TOML text)."""

def channel_list() -> List[Tuple[str, str, str]]:
    """Every channel: (topic, schema name, what it holds)."""

def _panic(message: str) -> None:
    """Panics in Rust (for the test that a panic becomes a RuntimeError)."""
