"""railvti from Python: run scenarios, read railvti's MCAP logs and fit a
scenario to a measurement (:func:`calibrate`), at the Rust core's speed,
with NumPy arrays (and polars frames) out.

>>> import railvti
>>> r = railvti.simulate(overrides={"vehicle.end_m": 26.5})
>>> r.summary["status"]
'complete'
>>> r.wheels["force_n"].shape == (len(r.wheels.t_s), 4)
True

Everything runs in Rust with the GIL released, so runs in several Python
threads use several cores. Invalid input raises ``ValueError`` with the
message ``railvti`` prints (naming the field, the value and what is
expected); a file that cannot be read raises ``OSError``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _railvti
from ._tables import LOG_TIME_COLUMN, Channel, Elements, frame

__all__ = [
    "Channel",
    "Elements",
    "Log",
    "Result",
    "DEFAULT_CHANNELS",
    "LOG_TIME_COLUMN",
    "calibrate",
    "channels",
    "read_log",
    "scenario",
    "simulate",
    "stats",
]

__version__: str = _railvti.__version__

#: What a scenario can be: None (the built-in paper baseline), a path to a
#: scenario TOML file, TOML text, or a dict in the scenario file's shape.
ScenarioLike = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]

#: The contact channel: every wheel at every step (``output.contact_every_n_steps``).
CONTACT = "/contact/wheel_rail"
#: The probes channel (``output.probes_every_n_steps``).
PROBES = "/track/probes"
#: The vehicle channel (``output.vehicle_every_n_steps``).
VEHICLE = "/vehicle/state"
#: The envelopes along the line, written at the end of the run.
ENVELOPE = "/line/envelope"


#: The channels :func:`simulate` keeps by default: the wheels, probes and
#: vehicle at every step, the solver's record, the axial force and the flats'
#: impacts.
DEFAULT_CHANNELS = (
    CONTACT,
    VEHICLE,
    PROBES,
    "/solver/step",
    "/rail/axial_force",
    "/vehicle/flat_impacts",
)


def channels() -> List[tuple]:
    """Every channel a log can hold: ``(topic, schema name, what it holds)``."""
    return list(_railvti.channel_list())


def scenario(scenario: ScenarioLike = None, *, overrides: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The resolved scenario as a dict, every default filled in (what
    ``railvti scenario show`` prints as TOML).

    ``scenario``: None for the built-in paper baseline, a path to a TOML
    file, a TOML string (text with a ``=``, a line break or a leading
    ``[``), or a dict in the scenario file's shape. ``overrides``: a dict
    of the dotted keys ``--set`` takes, e.g.
    ``{"track.support.modulus_mpa": 10, "irregularity.0.depth_mm": 2}``.

    Raises ``ValueError`` naming the field, value and expected range, as
    the command line does; ``OSError`` if the file cannot be read.
    """
    return json.loads(_railvti.scenario(_scenario_arg(scenario), overrides=_dict_arg(overrides)))


def simulate(
    scenario: Union[ScenarioLike, Sequence[ScenarioLike]] = None,
    *,
    overrides: Optional[Mapping[str, Any]] = None,
    log: Union[None, str, "os.PathLike[str]"] = None,
    force: bool = False,
    envelope: bool = False,
    channels: Optional[Sequence[str]] = None,
) -> Union["Result", List["Result"]]:
    """Runs a scenario in Rust (the GIL released) and returns its
    :class:`Result`; given a list of scenarios, runs them all and returns
    the list of their results, the runs of one mesh stepped together in
    batches (each result the same, to the bit, as the scenario's run alone;
    ``overrides`` apply to every one; no ``log``).

    ``scenario`` and ``overrides``: as for :func:`scenario`.
    ``log="run.mcap"`` also writes the run's MCAP log, the same file
    ``railvti simulate -o run.mcap`` writes (``force=True`` replaces an
    existing file). ``envelope=True`` keeps the envelopes along the line
    (:attr:`Result.envelope`). ``channels`` lists the topics to keep
    (default: :data:`DEFAULT_CHANNELS`, every channel but the 3D scene and
    the rail's deflection along the track, ``/rail/deflection``, which
    ``channels=[..., "/rail/deflection"]`` adds; see :func:`channels`).

    A run that diverges returns its result (``summary["status"]`` is
    ``"diverged"``), as its log keeps it. Raises ``ValueError`` for an
    invalid scenario (the command line's message), ``OSError`` for a file
    that cannot be read or written, ``RuntimeError`` if the run fails; a
    run whose log stopped after it began keeps ``run.mcap.partial``, and the
    message names it (``railvti recover`` rescues it).
    """
    topics = list(DEFAULT_CHANNELS if channels is None else channels)
    if envelope and ENVELOPE not in topics:
        topics.append(ENVELOPE)
    if isinstance(scenario, (list, tuple)):
        if log is not None:
            raise ValueError(
                "log= writes one run's log: for a list of scenarios, write their logs with `railvti sweep`"
            )
        raws = _railvti.simulate_many(
            [_scenario_arg(s) for s in scenario],
            overrides=_dict_arg(overrides),
            channels=topics,
        )
        return [Result(raw) for raw in raws]
    raw = _railvti.simulate(
        _scenario_arg(scenario),
        overrides=_dict_arg(overrides),
        log=None if log is None else os.fspath(log),
        force=force,
        channels=topics,
    )
    return Result(raw)


def read_log(path: Union[str, "os.PathLike[str]"]) -> "Log":
    """Reads a railvti MCAP log (also a cut or damaged one: what is sound is
    read, and :attr:`Log.damage` says what was wrong).

    Raises ``FileNotFoundError``/``OSError`` if the file cannot be read,
    ``ValueError`` if it is not an MCAP file or holds a message that is not
    JSON.
    """
    return Log(_railvti.read_log(os.fspath(path)))


#: The tables :func:`stats` returns, in order.
STATS_TABLES = ("stats", "exceedance", "convergence", "sensitivity", "line_quantiles", "risk")


def stats(
    runs: Any,
    peaks: Any,
    line: Any = None,
    *,
    thresholds: Optional[Mapping[str, float]] = None,
    bin_m: Optional[float] = None,
    outputs: Optional[Sequence[str]] = None,
) -> Dict[str, Any]:
    """The runs as distributions: the tables of ``railvti analyze stats``,
    computed by the same code, as ``polars.DataFrame`` by name (``stats``,
    ``exceedance``, ``convergence``, ``sensitivity``, ``line_quantiles``,
    ``risk``; see docs/analyze.md for their columns and definitions).

    ``runs`` and ``peaks``: the ``runs`` and ``peaks`` tables of ``railvti
    analyze --out DIR`` (or any tables of that shape: one row per run, the
    scenario keys in ``runs``, the results in ``peaks``, paired by their
    ``file`` columns, else by position), as polars frames or dicts of
    columns. ``line``: the ``line`` table of ``railvti analyze line --out``
    of the same logs (the same paths), for the risk map and the
    ``line.*`` outputs. ``thresholds``: ``{column: value}``, as the
    ``--threshold column=value`` of the command line; ``bin_m`` and
    ``outputs`` are its ``--bin-m`` and ``--output``.

    Raises ``ValueError`` with the command line's message for bad input
    (fewer than 2 finished runs, a threshold on a column no table has).
    """
    raw = _railvti.stats(
        _columns(runs, "runs"),
        _columns(peaks, "peaks"),
        None if line is None else _columns(line, "line"),
        thresholds=[(str(k), float(v)) for k, v in (thresholds or {}).items()],
        bin_m=None if bin_m is None else float(bin_m),
        outputs=list(outputs or []),
    )
    return {name: frame(raw[name]) for name in STATS_TABLES}


def calibrate(
    scenario: ScenarioLike = None,
    *,
    measured: Union[str, "os.PathLike[str]"],
    fit: Union[str, Sequence[str]] = (),
    fit_field: Optional[str] = None,
    section_m: Optional[float] = None,
    sensor_offset_m: float = 1.22,
    at_m: Optional[float] = None,
    max_iterations: int = 30,
    overrides: Optional[Mapping[str, Any]] = None,
) -> Dict[str, Any]:
    """The track model that explains a measurement: ``railvti calibrate``,
    run in Rust with the GIL released.

    ``scenario`` and ``overrides``: the starting scenario, as for
    :func:`scenario`. ``measured``: a CSV file whose header says what it
    holds (``chainage_m,relative_deflection_mm``,
    ``chainage_m,rail_deflection_mm``,
    ``frequency_hz,receptance_m_per_n[,phase_deg]`` or
    ``t_s,axle_box_acceleration_m_s2``). ``fit``: the unknowns, each a
    numeric scenario key with optional bounds, ``"KEY"`` or
    ``"KEY=LO..HI"`` (``--fit``; a string is one key); ``fit_field="KEY[=LO..HI]"`` with
    ``section_m``: a modulus field by chainage, one unknown per section
    (``--fit-field``, ``--section-m``). ``sensor_offset_m``: a relative
    deflection's sensor ahead of the leading wheel; ``at_m``: a
    receptance's chainage (default: the track's middle);
    ``max_iterations``: ``--max-iterations``.

    Returns the dict ``railvti calibrate --json`` prints:
    ``parameters[KEY]`` with ``value``, ``initial``, ``std_error``,
    ``ci95`` (``[lo, hi]``), ``identified``, ``at_bound``, ``lower``,
    ``upper``; ``keys``, ``correlation``, ``rms_residual``,
    ``residual_unit``, ``iterations``, ``runs``, ``converged``, ``stop``
    ...; and ``calibrated_toml``, the scenario with the fitted values (TOML
    text).

    Raises ``ValueError`` for bad input with the command line's message
    (naming the file, the key or the bounds), ``OSError`` if the scenario
    file cannot be read, ``RuntimeError`` if a run of the model fails.
    """
    if isinstance(fit, str):
        fit = [fit]
    result_json, calibrated_toml = _railvti.calibrate(
        _scenario_arg(scenario),
        measured=os.fspath(measured),
        fit=[str(f) for f in fit],
        fit_field=fit_field,
        section_m=None if section_m is None else float(section_m),
        sensor_offset_m=float(sensor_offset_m),
        at_m=None if at_m is None else float(at_m),
        max_iterations=max_iterations,
        overrides=_dict_arg(overrides),
    )
    result: Dict[str, Any] = json.loads(result_json)
    result["calibrated_toml"] = calibrated_toml
    return result


def _columns(table: Any, what: str) -> List[tuple]:
    """A polars frame or a dict of columns as ``[(name, [values])]``."""
    if hasattr(table, "to_dict") and hasattr(table, "columns") and not isinstance(table, Mapping):
        table = table.to_dict(as_series=False)
    if not isinstance(table, Mapping):
        raise TypeError(f"{what}: expected a polars DataFrame or a dict of columns, got {type(table).__name__}")
    return [(str(k), list(v)) for k, v in table.items()]


def _scenario_arg(scenario: ScenarioLike) -> Any:
    if scenario is None or isinstance(scenario, (str, os.PathLike)):
        return scenario
    if isinstance(scenario, Mapping):
        return dict(scenario)
    raise TypeError(
        f"scenario: expected None, a path, a TOML string or a dict, got {type(scenario).__name__}"
    )


def _dict_arg(d: Optional[Mapping[str, Any]]) -> Optional[Dict[str, Any]]:
    if d is None:
        return None
    if not isinstance(d, Mapping):
        raise TypeError(f"overrides: expected a dict of dotted keys, got {type(d).__name__}")
    return dict(d)


class _Channels:
    """What :class:`Log` and :class:`Result` share: the channels."""

    channels: Dict[str, Channel]

    def __init__(self, raw_channels: Dict[str, Any]):
        #: The channels by topic.
        self.channels = {t: Channel(t, c) for t, c in raw_channels.items()}

    def frames(self) -> Dict[str, Any]:
        """Every channel as a ``polars.DataFrame`` by topic, with the column
        names of ``railvti analyze export`` (needs the ``polars`` package)."""
        return {t: c.to_polars() for t, c in self.channels.items()}

    def _channel(self, topic: str) -> Channel:
        try:
            return self.channels[topic]
        except KeyError:
            raise KeyError(
                f"no channel {topic!r} kept; the channels are {', '.join(self.channels) or 'none'}"
            ) from None

    @property
    def wheels(self) -> Elements:
        """The wheels of ``/contact/wheel_rail``: ``wheels["force_n"]`` (N),
        ``["penetration_m"]``, ``["rail_w_m"]`` (the rail's deflection under
        the wheel, m, positive down), ``["x_m"]``, ``["irregularity_m"]``,
        ``["wheel_z_m"]``, ``["in_contact"]``: messages by wheels, at the
        times ``wheels.t_s``."""
        return Elements(self._channel(CONTACT), "wheels", ["wheels.wheel"])

    @property
    def probes(self) -> Elements:
        """The probes of ``/track/probes``: ``probes["displacement_m"]``,
        ``["velocity_m_per_s"]``, ``["acceleration_m_per_s2"]`` and the
        support's force there: messages by probes."""
        return Elements(self._channel(PROBES), "probes", ["probes.name"])

    @property
    def bodies(self) -> Elements:
        """The vehicle's bodies of ``/vehicle/state`` (carbody, bogies,
        wheelsets, named ``car1.carbody``): ``bodies["bounce_m"]``,
        ``["pitch_rad"]`` (NaN-masked for a body without pitch) and their
        rates: messages by bodies."""
        return Elements(self._channel(VEHICLE), "cars.bodies", ["cars.bodies.name"])


class Result(_Channels):
    """A run's result: :attr:`summary`, the channels kept (see
    :class:`Channel`), and views of them: :attr:`wheels`, :attr:`probes`,
    :attr:`bodies`, :attr:`envelope`."""

    def __init__(self, raw: Dict[str, Any]):
        super().__init__(raw["channels"])
        #: The run's summary: exactly the keys and values of
        #: ``railvti simulate --json`` (``wall_s`` and ``dof_steps_per_s``
        #: are this run's timings).
        self.summary: Dict[str, Any] = json.loads(raw["summary_json"])
        #: The log written (``log=``), else None.
        self.log: Optional[Path] = None if raw["log"] is None else Path(raw["log"])

    @property
    def t_s(self) -> np.ndarray:
        """The simulated time of every contact message (s): step 0 (the
        static equilibrium) and every ``output.contact_every_n_steps``-th
        step."""
        return self.wheels.t_s

    @property
    def envelope(self) -> Optional[Dict[str, np.ndarray]]:
        """With ``simulate(envelope=True)``: the envelopes along the line, a
        dict of 1-D arrays per chainage bin (``x_m``, ``max_rail_w_m``,
        ``min_rail_w_m``, ``max_contact_force_n`` ...) and, on discrete
        support, ``sleepers.*`` per sleeper; else None."""
        c = self.channels.get(ENVELOPE)
        return None if c is None else envelope_arrays(c)

    def __repr__(self) -> str:
        return f"Result({self.summary.get('name')!r}, {self.summary.get('status')}, channels {list(self.channels)})"


def envelope_arrays(c: Channel) -> Dict[str, np.ndarray]:
    """The ``/line/envelope`` channel as 1-D arrays: ``bins.*`` fields
    without their prefix, ``sleepers.*`` with it."""
    out: Dict[str, np.ndarray] = {}
    for prefix, strip in (("bins", True), ("sleepers", False)):
        index = f"{prefix}.index"
        if index not in c:
            continue
        rows = ~np.ma.getmaskarray(c[index])
        for name in c.names:
            if name.startswith(prefix + ".") and name != index:
                key = name[len(prefix) + 1 :] if strip else name
                values = c[name][rows]
                # a column of this array has a value on every one of its rows
                out[key] = np.ma.getdata(values) if not np.ma.getmaskarray(values).any() else values
    return out


class Log(_Channels):
    """A log read by :func:`read_log`: the channels (see :class:`Channel`,
    and :meth:`frames` for polars), the metadata records, and the run's
    summary and scenario as dicts."""

    def __init__(self, raw: Dict[str, Any]):
        super().__init__(raw["channels"])
        #: The file.
        self.path: Path = Path(raw["path"])
        #: Its size (bytes).
        self.bytes: int = raw["bytes"]
        #: Messages in the file, all channels.
        self.message_count: int = raw["messages"]
        #: Every metadata record (``railvti.scenario``, ``railvti.run``,
        #: ``railvti.summary``, ``railvti.peaks`` ...): name -> key -> text.
        self.metadata: Dict[str, Dict[str, str]] = raw["metadata"]
        #: Channels not decoded (not JSON) with their message counts.
        self.skipped: Dict[str, int] = raw["skipped"]
        #: None for a sound file, else ``{"truncated", "reason",
        #: "recovered_messages"}`` (the channels hold what was read).
        self.damage: Optional[Dict[str, Any]] = (
            None
            if raw["damage"] is None
            else dict(zip(("truncated", "reason", "recovered_messages"), raw["damage"]))
        )
        #: The run's summary (the keys and values of ``simulate --json``),
        #: or None for a log without one (a killed run's ``.partial``).
        self.summary: Optional[Dict[str, Any]] = (
            None if raw["summary_json"] is None else json.loads(raw["summary_json"])
        )
        #: The resolved scenario as a dict (like :func:`scenario`), or None.
        self.scenario: Optional[Dict[str, Any]] = (
            None if raw["scenario_json"] is None else json.loads(raw["scenario_json"])
        )

    @property
    def run(self) -> Dict[str, str]:
        """The ``railvti.run`` metadata record (program, solver, rates ...)."""
        return self.metadata.get("railvti.run", {})

    def __repr__(self) -> str:
        return f"Log({str(self.path)!r}, {self.message_count} messages, channels {list(self.channels)})"
