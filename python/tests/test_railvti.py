"""The Python package against the command line: the same summaries to the
bit, the same log, the same tables as ``railvti analyze export``, the same
error messages; arrays of the documented shapes and units; the GIL released.

Needs ``RAILVTI_BIN``, the ``railvti`` binary these results are compared
with (``tests/python.rs`` sets it; the test fails without it), and polars.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import polars as pl
import pytest

import railvti

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "samples" / "paper-baseline.mcap"
TIMINGS = {"wall_s", "dof_steps_per_s"}

#: A 2 mm V-dip under a short passage of the paper's heavy car.
DIP_TOML = """
name = "dip-2mm"

[vehicle]
start_m = 25.5
end_m = 28.5

[[irregularity]]
kind = "v_dip"
x_m = 27.0
depth_mm = 2.0
length_m = 1.0
"""


def railvti_bin() -> str:
    path = os.environ.get("RAILVTI_BIN")
    assert path, "RAILVTI_BIN must name the railvti binary the package is compared with"
    assert Path(path).is_file(), f"RAILVTI_BIN={path}: no such file"
    return path


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(
        [railvti_bin(), *args], capture_output=True, text=True, check=check
    )


def cli_summary(*args: str) -> dict:
    return json.loads(cli("simulate", "--json", "--quiet", *args).stdout)


def same_to_the_bit(py: dict, cli: dict) -> None:
    assert list(py) == list(cli), "the same keys in the same order"
    for k, v in cli.items():
        if k in TIMINGS:
            assert isinstance(py[k], float) and py[k] > 0, k
        elif isinstance(v, float):
            assert isinstance(py[k], float) and py[k].hex() == v.hex(), (k, py[k], v)
        else:
            assert py[k] == v and type(py[k]) is type(v), (k, py[k], v)


@pytest.fixture(scope="module")
def dip_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("scenarios") / "dip-2mm.toml"
    p.write_text(DIP_TOML)
    return p


@pytest.fixture(scope="module")
def baseline() -> railvti.Result:
    return railvti.simulate(envelope=True)


def test_the_baseline_summary_is_the_command_lines_to_the_bit(baseline):
    same_to_the_bit(baseline.summary, cli_summary())


def test_a_2mm_dip_summary_is_the_command_lines_to_the_bit(dip_file):
    want = cli_summary(str(dip_file))
    assert want["max_contact_force_kn"] > 1.1 * want["static_wheel_load_kn"], "the dip excites"
    for given in (dip_file, str(dip_file), DIP_TOML):
        same_to_the_bit(railvti.simulate(given).summary, want)
    # the same case as a dict, and as the baseline with --set overrides
    as_dict = {
        "name": "dip-2mm",
        "vehicle": {"start_m": 25.5, "end_m": 28.5},
        "irregularity": [{"kind": "v_dip", "x_m": 27.0, "depth_mm": 2.0, "length_m": 1.0}],
    }
    same_to_the_bit(railvti.simulate(as_dict).summary, want)
    flat = DIP_TOML.replace("depth_mm = 2.0", "depth_mm = 0.0")
    got = railvti.simulate(flat, overrides={"irregularity.0.depth_mm": 2}).summary
    same_to_the_bit(got, cli_summary(str(dip_file)))


def test_arrays_have_the_documented_shapes_and_units(baseline):
    s = baseline.summary
    steps = s["steps"]
    scenario = railvti.scenario()
    dt = scenario["solver"]["dt_s"]
    w = baseline.wheels
    assert w.names == ["car1.wheel1", "car1.wheel2", "car1.wheel3", "car1.wheel4"]
    n = steps + 1  # step 0 (static) and every step
    assert baseline.t_s.shape == (n,) and baseline.t_s[0] == 0.0
    np.testing.assert_allclose(np.diff(baseline.t_s), dt, rtol=1e-9)
    for field in ("force_n", "penetration_m", "rail_w_m", "x_m", "wheel_z_m"):
        assert w[field].shape == (n, 4) and w[field].dtype == np.float64, field
    assert w["in_contact"].dtype == np.bool_ and w["in_contact"].all()
    # N: the largest force is the summary's (in kN) to the bit
    assert w["force_n"].max() / 1e3 == s["max_contact_force_kn"]
    assert np.isclose(w["force_n"][0], s["static_wheel_load_kn"] * 1e3, rtol=1e-12).all()
    # m: a wheel's penetration is about 1e-4 m under 98 kN (Hertz, 1e11 N/m^1.5)
    assert np.isclose(w["penetration_m"][0], (w["force_n"][0] / 1e11) ** (2 / 3), rtol=1e-9).all()
    # the rail under a wheel is never lower than the rail's largest deflection (mm in the summary)
    assert w["rail_w_m"].max() * 1e3 <= s["max_rail_deflection_mm"]
    assert w["rail_w_m"].max() * 1e3 > 0.9 * s["max_rail_deflection_mm"]
    # the leading wheel moves at the car's speed (160 km/h)
    v = np.diff(w["x_m"][:, 0]) / np.diff(baseline.t_s)
    np.testing.assert_allclose(v, 160 / 3.6, rtol=1e-9)
    p = baseline.probes
    assert p.names == ["mid_track"] and p["displacement_m"].shape == (n, 1)
    b = baseline.bodies
    assert b.names[0] == "car1.carbody" and len(b.names) == 7
    assert b["bounce_m"].shape == (n, 7)
    # a wheelset has no pitch: masked, not zero
    assert np.ma.getmaskarray(b["pitch_rad"])[:, b.names.index("car1.wheel1")].all()
    e = baseline.envelope
    bins = round(scenario["track"]["length_m"] / scenario["track"]["element_length_m"]) + 1
    assert e["x_m"].shape == (bins,) and e["max_rail_w_m"].shape == (bins,)
    # the envelope's largest deflection is the summary's, to the bit
    assert e["max_rail_w_m"].max() * 1e3 == s["max_rail_deflection_mm"]
    # the 3D scene and the rail's deflection are not kept unless asked for
    assert "/foxglove/scene" not in baseline.channels
    assert "/rail/deflection" not in baseline.channels


def test_a_log_written_from_python_is_the_command_lines(tmp_path, dip_file):
    py_log, cli_log = tmp_path / "py.mcap", tmp_path / "cli.mcap"
    r = railvti.simulate(dip_file, log=py_log)
    assert r.log == py_log and py_log.is_file()
    cli("simulate", "--quiet", str(dip_file), "-o", str(cli_log))
    a, b = railvti.read_log(py_log), railvti.read_log(cli_log)
    assert a.damage is None and b.damage is None
    assert list(a.channels) == list(b.channels)
    for topic, ca in a.channels.items():
        assert ca.to_polars().equals(b.channels[topic].to_polars(), null_equal=True), topic
    varying = {"start_time_utc", "wall_s", "dof_steps_per_s"}
    for name, record in a.metadata.items():
        other = b.metadata[name]
        assert {k for k in record if record[k] != other.get(k)} <= varying, name
    assert a.summary == r.summary  # the log's summary record is the run's
    # the channels the run kept are the file's, value for value
    for topic, c in r.channels.items():
        assert c.to_polars().equals(a.channels[topic].to_polars(), null_equal=True), topic
    # an existing log is kept unless force=True
    before = py_log.read_bytes()
    with pytest.raises(ValueError, match="exists"):
        railvti.simulate(dip_file, log=py_log)
    assert py_log.read_bytes() == before
    railvti.simulate(dip_file, log=py_log, force=True)


def test_read_log_gives_the_tables_of_analyze_export(tmp_path):
    assert SAMPLE.is_file(), f"{SAMPLE} is missing"
    out = tmp_path / "export"
    cli("analyze", "export", "--out", str(out), str(SAMPLE))
    log = railvti.read_log(SAMPLE)
    exported = sorted(p for p in out.glob("*.parquet") if p.name != "runs.parquet")
    assert len(exported) == len(log.channels) >= 8
    frames = log.frames()
    for topic, df in frames.items():
        want = pl.read_parquet(out / (topic.strip("/").replace("/", "_") + ".parquet"))
        assert df.columns == want.columns, topic
        assert df.height == want.height == log.channels[topic].rows, topic
        for name in df.columns:
            got, exp = df[name], want[name]
            if got.dtype == pl.Null:  # export writes an all-null column as text
                assert exp.null_count() == exp.len(), (topic, name)
            else:
                assert got.equals(exp, check_dtypes=True, check_names=True, null_equal=True), (
                    topic,
                    name,
                )
    meta = json.loads((out / "metadata.json").read_text())
    assert log.metadata == meta
    # the metadata as dicts: the summary's keys are simulate --json's
    assert log.summary["max_rail_deflection_mm"] == float(meta["railvti.summary"]["max_rail_deflection_mm"])
    assert list(log.summary) == list(cli_summary("--set", "vehicle.end_m=25.6"))
    assert log.scenario["name"] == "paper-baseline" and log.run["program"] == "railvti"
    # NumPy: the rail's deflection along the track is a 2-D array (messages x nodes)
    d = log.channels["/rail/deflection"]
    assert d["w_m"].ndim == 2 and d["w_m"].shape == d["x_m"].shape and d["w_m"].shape[0] == d.rows


def test_a_cut_or_damaged_log_is_read_as_far_as_it_is_sound(tmp_path):
    data = SAMPLE.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    log = railvti.read_log(cut)
    assert log.damage is not None and log.damage["truncated"]
    assert 0 < log.channels["/contact/wheel_rail"].rows < railvti.read_log(SAMPLE).channels["/contact/wheel_rail"].rows
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError, match="junk.mcap: not an MCAP file"):
        railvti.read_log(junk)
    with pytest.raises(FileNotFoundError, match="missing.mcap"):
        railvti.read_log(tmp_path / "missing.mcap")


@pytest.mark.parametrize(
    "overrides",
    [
        {"track.support.modulus_mpa": -1},
        {"vehicle.speed_kmh": "fast"},
        {"solver.dt_s": 0},
        {"track.suport.modulus_mpa": 10},
    ],
)
def test_bad_scenarios_raise_value_error_with_the_command_lines_message(overrides):
    (key, value), = overrides.items()
    text = value if isinstance(value, str) else json.dumps(value)
    run = cli("simulate", "--quiet", "--set", f"{key}={text}", check=False)
    assert run.returncode == 2
    want = run.stderr.strip().removeprefix("error: ")
    for call in (railvti.scenario, railvti.simulate):
        with pytest.raises(ValueError) as e:
            call(overrides=overrides)
        assert str(e.value) == want
    assert key.split(".")[-1] in want or key.split(".")[1] in want


def test_other_bad_input_is_named():
    with pytest.raises(ValueError, match=r"(?s)invalid scenario: .*<TOML string>.*lenght_m"):
        railvti.scenario("[track]\nlenght_m = 3\n")
    with pytest.raises(ValueError, match=r"(?s)<dict>.*speed_kmh"):
        railvti.scenario({"vehicle": {"speed_kmh": "fast"}})
    with pytest.raises(OSError, match="cannot read scenario nowhere.toml"):
        railvti.simulate("nowhere.toml")
    with pytest.raises(ValueError, match="None has no TOML value"):
        railvti.scenario(overrides={"track.length_m": None})
    with pytest.raises(ValueError, match="no channel `/no/such`"):
        railvti.simulate(channels=["/no/such"])
    with pytest.raises(TypeError, match="scenario: expected None, a path"):
        railvti.scenario(42)


CHILD_CASES = {
    # a value nested 20,000 deep, and lists and dicts that contain themselves
    "nested": "v = 1.0\nfor _ in range(20_000):\n    v = [v]\nrailvti.scenario(overrides={'track.length_m': v})",
    "cyclic list": "l = []\nl.append(l)\nrailvti.scenario(overrides={'irregularity': l})",
    "cyclic dict": "d = {}\nd['x'] = d\nrailvti.scenario({'track': d})",
    "empty log path": "railvti.simulate(log='')",
}


def nested_mcap(path, depth):
    """A valid MCAP file (no chunks, no summary) whose one message on
    /contact/wheel_rail is JSON nested `depth` arrays deep."""
    import struct

    def string(t):
        b = t.encode()
        return struct.pack("<I", len(b)) + b

    def record(op, body):
        return struct.pack("<BQ", op, len(body)) + body

    magic = b"\x89MCAP0\r\n"
    data = ('{"t_s":0.0,"step":0,"wheels":' + "[" * depth + "]" * depth + "}").encode()
    out = magic
    out += record(0x01, string("railvti") + string("test"))
    out += record(0x03, struct.pack("<H", 1) + string("railvti.WheelRailContact") + string("jsonschema")
                  + struct.pack("<I", 17) + b'{"type":"object"}')
    out += record(0x04, struct.pack("<HH", 1, 1) + string("/contact/wheel_rail") + string("json")
                  + struct.pack("<I", 0))
    out += record(0x05, struct.pack("<HIQQ", 1, 1, 0, 0) + data)
    out += record(0x0F, struct.pack("<I", 0))
    out += record(0x02, struct.pack("<QQI", 0, 0, 0))
    out += magic
    path.write_bytes(out)


def test_a_log_nested_100_000_deep_is_an_exception_in_a_child_interpreter(tmp_path):
    import sys

    log = tmp_path / "nested.mcap"
    nested_mcap(log, 100_000)
    code = f"import railvti\nrailvti.read_log({str(log)!r})"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 1, (out.returncode, out.stderr[-2000:])
    assert "nested.mcap" in out.stderr and "at most 256 nested arrays and objects" in out.stderr, out.stderr[-2000:]
    # within the limit, the same file reads
    nested_mcap(log, 100)
    railvti.read_log(str(log))


@pytest.mark.parametrize("name", sorted(CHILD_CASES))
def test_input_that_crashed_the_interpreter_is_an_exception_in_a_child_interpreter(name, tmp_path):
    # A crash here would kill pytest itself: each case runs in a child
    # interpreter, which must end with the exception's message (exit 1), not
    # a signal; and the empty log path leaves no .partial behind.
    import sys

    code = "import railvti\n" + CHILD_CASES[name]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 1, (out.returncode, out.stderr[-2000:])
    assert "ValueError" in out.stderr, out.stderr[-2000:]
    if name == "empty log path":
        assert "is not a file name" in out.stderr
        assert list(tmp_path.iterdir()) == [], list(tmp_path.iterdir())
    else:
        assert "nested more than 64 lists or dicts deep" in out.stderr, out.stderr[-2000:]


def test_a_panic_in_rust_is_a_runtime_error():
    with pytest.raises(RuntimeError, match="internal error .*a test panic"):
        railvti._railvti._panic("a test panic")


def test_scenario_gives_the_resolved_scenario_as_scenario_show_does():
    show = cli("scenario", "show", "--set", "track.support.modulus_mpa=10").stdout
    import tomllib  # the machine's Python is 3.11

    assert railvti.scenario(overrides={"track.support.modulus_mpa": 10}) == tomllib.loads(show)


def test_four_runs_in_four_threads_give_the_runs_in_a_row():
    # The speed of threads is measured by python/bench/threads.py (figures in
    # docs/performance.md); a test asserts no clock.
    moduli = [10, 40, 62.3, 200]

    def one(m):
        return railvti.simulate(overrides={"track.support.modulus_mpa": m}).summary["rd_mm_per_t"]

    in_a_row = [one(m) for m in moduli]
    with cf.ThreadPoolExecutor(4) as ex:
        threaded = list(ex.map(one, moduli))
    assert threaded == in_a_row


def test_a_list_of_scenarios_gives_each_runs_result_to_the_bit():
    # stepped together in one batch (issue 35): each result is its run alone,
    # summary and arrays, bit for bit
    scenarios = [
        {"track": {"support": {"modulus_mpa": m}}, "vehicle": {"start_m": 25.5, "end_m": 27.0}}
        for m in (10, 40, 62.3)
    ] + [DIP_TOML]
    batched = railvti.simulate(scenarios)
    assert isinstance(batched, list) and len(batched) == 4
    for s, b in zip(scenarios, batched):
        alone = railvti.simulate(s)
        strip = lambda d: {k: v for k, v in d.items() if k not in TIMINGS}
        assert strip(b.summary) == strip(alone.summary)
        assert np.array_equal(b.wheels["force_n"], alone.wheels["force_n"])
        assert np.array_equal(b.probes["displacement_m"], alone.probes["displacement_m"])
    with pytest.raises(ValueError, match="scenario 1 of the list"):
        railvti.simulate([None, {"track": {"support": {"modulus_mpa": -1}}}])
    with pytest.raises(ValueError, match="railvti sweep"):
        railvti.simulate([None], log="x.mcap")


def test_a_run_releases_the_gil(tmp_path):
    # While a logged run goes on in a thread, this thread runs Python and sees
    # the run's .partial, which exists only while the run lasts (it is renamed
    # when the run ends): with the GIL held for the run, this loop could not
    # run until the run had returned, and would see the final file only.
    log = tmp_path / "run.mcap"
    partial = tmp_path / "run.mcap.partial"
    started = cf.ThreadPoolExecutor(1)
    future = started.submit(railvti.simulate, None, log=str(log))
    seen = False
    while not future.done():
        seen = seen or partial.exists()
    future.result()
    started.shutdown()
    assert log.exists() and not partial.exists()
    assert seen, "the run's .partial was never seen while the run went on"


def test_a_logged_run_stopped_after_writing_keeps_its_partial_and_says_so(tmp_path):
    # The one logged run's policy (crates/log/src/logged_run.rs): a finished
    # log is renamed and leaves no .partial; a run whose writing fails after
    # it began (here a 1 MiB file size limit in a child interpreter, as
    # tests/crash_disk_full.rs sets one) keeps its .partial, and the
    # RuntimeError names it.
    import sys

    log = tmp_path / "run.mcap"
    partial = tmp_path / "run.mcap.partial"
    code = (
        "import resource, signal, railvti\n"
        "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
        "resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 20, 1 << 20))\n"
        f"railvti.simulate(log={str(log)!r})\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 1, (out.returncode, out.stderr[-2000:])
    assert "RuntimeError" in out.stderr, out.stderr[-2000:]
    assert f"what was written is kept in {partial}" in out.stderr, out.stderr[-2000:]
    assert partial.exists() and not log.exists()
    # the next run is told of it, and with force=True replaces it
    with pytest.raises(ValueError, match="railvti recover"):
        railvti.simulate(overrides={"vehicle.end_m": 26}, log=str(log))
    railvti.simulate(overrides={"vehicle.end_m": 26}, log=str(log), force=True)
    assert log.exists() and not partial.exists()


def test_the_example_study_runs(tmp_path):
    import sys

    example = ROOT / "python" / "examples" / "modulus_study.py"
    out = subprocess.run(
        [sys.executable, str(example), "--out", str(tmp_path / "rd.png")],
        capture_output=True, text=True, check=True,
    ).stdout
    def numeric(line):
        try:
            return len([float(x) for x in line.split()]) == 4
        except ValueError:
            return False

    rows = [l for l in out.splitlines() if numeric(l)]
    assert len(rows) == 7, out
    rd = [float(r.split()[1]) for r in rows]
    assert all(a > b for a, b in zip(rd, rd[1:])), "RD falls as the support stiffens"
    assert "RD = " in out and " M^-" in out, out


def test_stats_gives_the_tables_of_analyze_stats(tmp_path):
    # 6 short runs (3 speeds x 2 dip depths) logged by the command line; the
    # tables it writes (runs, peaks, line) handed to railvti.stats give the
    # tables `railvti analyze stats` writes, cell for cell
    logs = tmp_path / "logs"
    logs.mkdir()
    i = 0
    for speed in (100, 160, 220):
        for depth in (0.5, 2.0):
            cli(
                "simulate", "-q", "-o", str(logs / f"run{i}.mcap"),
                "--set", "vehicle.end_m=27.5",
                "--set", f'irregularity=[{{kind="v_dip",x_m=26.5,depth_mm={depth},length_m=1.0}}]',
                "--set", f"vehicle.speed_kmh={speed}",
            )
            i += 1
    tables, stats_dir = tmp_path / "tables", tmp_path / "stats"
    cli("analyze", str(logs), "--format", "parquet", "--out", str(tables))
    cli("analyze", "line", str(logs), "--out", str(tables / "line.parquet"))
    cli("analyze", "stats", str(logs), "--threshold", "max_contact_force_kn=150",
        "--format", "parquet", "--out", str(stats_dir))
    got = railvti.stats(
        pl.read_parquet(tables / "runs.parquet"),
        pl.read_parquet(tables / "peaks.parquet"),
        line=pl.read_parquet(tables / "line.parquet"),
        thresholds={"max_contact_force_kn": 150},
    )
    assert list(got) == list(railvti.STATS_TABLES)
    for name, df in got.items():
        want = pl.read_parquet(stats_dir / f"{name}.parquet")
        assert df.columns == want.columns, name
        assert df.height == want.height > 0, name
        # every number to the bit (an all-null column is written as text)
        assert df.to_dicts() == want.to_dicts(), name
    ex = got["exceedance"].row(0, named=True)
    assert ex["n"] == 6 and ex["p"] == ex["exceed"] / 6
    # bad input: the command line's messages
    with pytest.raises(ValueError, match="no output or line column `max_force`"):
        railvti.stats(pl.read_parquet(tables / "runs.parquet"), pl.read_parquet(tables / "peaks.parquet"),
                      thresholds={"max_force": 1})
    with pytest.raises(ValueError, match="a distribution needs at least 2"):
        railvti.stats(pl.read_parquet(tables / "runs.parquet").head(1),
                      pl.read_parquet(tables / "peaks.parquet").head(1))


#: One bogie's two moving forces on a short uniform continuous track: a twin
#: whose run takes milliseconds, so that a calibration (a few tens of runs)
#: stays a second.
TWIN_TOML = """
name = "twin-calibrate"
[track]
length_m = 40.0
element_length_m = 0.5
[track.support]
kind = "continuous"
modulus_mpa = 40.0
[vehicle]
kind = "moving_forces"
speed_kmh = 160.0
start_m = 12.0
end_m = 24.0
forces = [
    { offset_m = 0.0, force_kn = 97.86 },
    { offset_m = 2.5, force_kn = 97.86 },
]
[solver]
dt_s = 2e-3
"""

MODULUS = "track.support.modulus_mpa"


@pytest.fixture(scope="module")
def twin(tmp_path_factory):
    """The twin's scenario (40 MPa) and its measured rail deflection under
    the leading force from a railvti run (every 4th step), with 0.01 mm of
    seeded noise."""
    d = tmp_path_factory.mktemp("twin")
    scenario = d / "twin.toml"
    scenario.write_text(TWIN_TOML)
    w = railvti.simulate(scenario, channels=["/contact/wheel_rail"]).wheels
    lead = int(np.argmax(w["x_m"][0]))  # the leading force is the one farthest ahead
    x, mm = w["x_m"][1::4, lead], w["rail_w_m"][1::4, lead] * 1e3
    mm = mm + np.random.default_rng(0).normal(0.0, 0.01, mm.shape)
    measured = d / "rail.csv"
    measured.write_text(
        "chainage_m,rail_deflection_mm\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(x, mm))
    )
    return scenario, measured


def test_calibrate_recovers_the_twins_modulus_with_an_interval(twin):
    scenario, measured = twin
    # the start (80 MPa) is an override of the scenario's 40 MPa truth
    r = railvti.calibrate(
        scenario, measured=measured, fit=[f"{MODULUS}=5..500"], overrides={MODULUS: 80.0}
    )
    p = r["parameters"][MODULUS]
    assert p["initial"] == 80.0 and r["keys"] == [MODULUS]
    # 0.01 mm of noise on the 1.3 mm deflection, 34 rows: a standard error of
    # about 0.15 %, so within 1 %; the 95 % interval holds the value and, for
    # this seed (noise whose mean is 0.8 of its standard error), the truth
    assert abs(p["value"] / 40.0 - 1.0) < 0.01, p
    lo, hi = p["ci95"]
    assert lo < p["value"] < hi and lo < 40.0 < hi, p
    assert p["identified"] and not p["at_bound"] and (p["lower"], p["upper"]) == (5.0, 500.0)
    assert r["converged"], r["stop"]
    assert r["measured"] == {"file": str(measured), "quantity": "rail_deflection", "rows": r["measured"]["rows"]}
    assert r["measured"]["rows"] == 34
    for k in ("runs", "iterations"):
        assert type(r[k]) is int and r[k] > 0, (k, r[k])
    assert 0.005 < r["rms_residual"] < 0.02 and r["residual_unit"] == "mm"
    import tomllib  # the machine's Python is 3.11

    calibrated = tomllib.loads(r["calibrated_toml"])
    assert calibrated["track"]["support"]["modulus_mpa"] == p["value"]
    assert calibrated["vehicle"]["kind"] == "moving_forces", "the rest of the scenario is kept"


def test_calibrate_names_the_bad_key_bounds_or_file(twin, tmp_path):
    scenario, measured = twin
    nonsense = tmp_path / "nonsense.csv"
    nonsense.write_text("chainage_m,nonsense\n12.0,1.0\n13.0,1.1\n")
    cases = [
        (dict(measured=measured, fit=["track.support.nothing=5..500"]), r"--fit track\.support\.nothing: not a key"),
        (dict(measured=measured, fit=[f"{MODULUS}=10..5"]), rf"--fit {MODULUS}=10\.\.5: bounds 10\.\.5: LO must be below HI"),
        (dict(measured=tmp_path / "missing.csv", fit=[MODULUS]), r"missing\.csv"),
        (dict(measured=nonsense, fit=[MODULUS]), r"nonsense\.csv: header `chainage_m,nonsense`"),
        (dict(measured=measured, fit_field="track.rail.ei_n_m2", section_m=5.0), r"--fit-field track\.rail\.ei_n_m2: a field can be fitted for"),
        (dict(measured=measured, fit_field=MODULUS), r"needs section_m"),
        (dict(measured=measured), r"nothing to fit"),
    ]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            railvti.calibrate(scenario, **kwargs)
