#!/usr/bin/env python3
"""Check a `descent` Rerun recording against the CSV and summary of the same run.

Usage: check_recording.py RRD CSV SUMMARY_JSON

Exits 0 when every check passes; otherwise prints what differs (or why an input cannot be
read) and exits 1; bad usage exits 2. Needs the official reader pinned to the writer's version:
`.ci/setup-python` installs rerun-sdk[datafusion]==0.36.3 into .venv.

What is checked (the recording is read with the official dataframe reader, as a user would):
  a. the `sim_time` timeline exists and is a nanosecond duration, and the expected entities
     exist with the expected archetypes;
  b. three scalar series equal the CSV bit for bit, at exactly the CSV's times;
  c. each jet's 0/1 on-series, read as a step function, equals the CSV's jet column at
     every CSV row;
  d. firings logged per jet + stuck-on events = the summary's pulse count;
  e. /scenario and /summary are static TextDocuments with text;
  f. the deploy criteria's limit lines have a row at every CSV time holding the summary's
     limit (one line for alpha, two at +/- for omega_x);
  g. after a console rewind, the abandoned branches are apart: every entity under
     `/rewind/<n>/` mirrors one of the flight's, and `/events/rewinds` has a line naming each
     branch. Checks b to f read the flight's own entities by their exact paths (a path
     without `/**` matches that entity only), so a branch's rows are never taken for the
     flight's: the CSV and summary to check against are the final flight's.

How the reader treats rows at equal times (measured on rerun-sdk 0.36.3; the edge-order case
of make_fake_recording.py depends on it): the dataframe gives ONE row per distinct index
value per entity, the row with the highest RowId, i.e. the one logged last, whatever chunk
it is in; earlier rows at that time are hidden. That is exactly "the state
after everything logged at t", which check c needs. Checks b and d also count the raw rows
(chunk by chunk), so a duplicate the dataframe hides is still caught.
"""

from __future__ import annotations

import bisect
import csv
import json
import math
import re
import struct
import sys
from dataclasses import dataclass, field

import pyarrow as pa
import pyarrow.compute as pc
import rerun as rr
from rerun.experimental import ChunkStore, RrdReader

TIMELINE = "sim_time"
SCALAR = "Scalars:scalars"
JETS = ["roll+", "roll-", "transverse+", "transverse-"]
# A jet's entities live under /jets/<folder>/. The planned layout names the folder after the
# jet (`/jets/roll+/on`, stored escaped as `/jets/roll\+/on`); src/record/rerun.rs spells it
# out (`/jets/roll_plus/on`). Either is accepted, whichever the recording has.
JET_FOLDERS = {
    "roll+": ("roll+", "roll_plus"),
    "roll-": ("roll-", "roll_minus"),
    "transverse+": ("transverse+", "transverse_plus"),
    "transverse-": ("transverse-", "transverse_minus"),
}

# (entity, CSV column) for the series compared value by value (check b).
COMPARED_SERIES = [
    ("/attitude/alpha_rad", "alpha_rad"),
    ("/attitude/omega_x_rad_s", "omega_x_rad_s"),
    ("/trajectory/altitude_m", "altitude_m"),
]

# Every scalar entity a recording must have (unescaped paths; `+` is escaped by Rerun).
REQUIRED_SCALARS = [
    "/trajectory/altitude_m",
    "/trajectory/velocity_m_s",
    "/trajectory/flight_path_angle_rad",
    "/trajectory/dynamic_pressure_pa",
    "/trajectory/mach",
    "/attitude/alpha_rad",
    "/attitude/alpha_avg_rad",
    "/attitude/omega_x_rad_s",
    "/attitude/omega_x_avg_rad_s",
    "/attitude/theta_rad",
    "/validity/k_alpha",
    "/validity/k_alpha_bound",
    "/validity/k_omega",
    "/validity/phase_rate_rad_s",
    "/validity/decay_limit_rad_s",
    "/control/torque/roll_cmd_n_m",
    "/control/torque/roll_n_m",
    "/control/torque/transverse_cmd_n_m",
    "/control/torque/transverse_n_m",
    "/control/propellant_kg",
]
# Of a jet's entities (on, firing_duration_s, firing_impulse_n_s) only `on` must exist: a
# jet that never fires may have no rows at all (check c then takes it as off throughout, and
# check d counts zero firings).
# (entity, the summary's criterion it draws, the sign of each of its lines) for check f.
LIMIT_SERIES = [
    ("/criteria/alpha_max_rad", "|alpha| rad", [1.0]),
    ("/criteria/omega_x_max_rad_s", "|omega_x| rad/s", [1.0, -1.0]),
]
STATIC_DOCUMENTS = ["/scenario", "/summary"]
TEXT_LOG = "/log"
MARKS = "/events/marks"
# Abandoned branch n of a console rewind is under /rewind/<n>/, its rewind a line here.
REWIND_ROOT = "/rewind"
REWINDS = "/events/rewinds"

MAX_SHOWN = 10  # differences printed per check; the count of the rest is given


# ----- small helpers -----


def entity(path: str) -> str:
    """The escaped form Rerun stores and filters by (e.g. `/jets/roll\\+/on`)."""
    return rr.new_entity_path([part for part in path.split("/") if part])


def bits(x: float) -> int:
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def same_float(a: float, b: float) -> bool:
    """Bit equality; any NaN equals any NaN (the CSV's "NaN" cannot carry a payload)."""
    return (math.isnan(a) and math.isnan(b)) or bits(a) == bits(b)


def show(x: float) -> str:
    return f"{x!r} (0x{bits(x):016x})"


def jet_folders(present: set[str]) -> dict[str, str]:
    """`/jets/<folder>` of each jet, in the spelling this recording uses (see JET_FOLDERS)."""

    def folder(jet: str) -> str:
        for name in JET_FOLDERS[jet]:
            prefix = entity(f"/jets/{name}") + "/"
            if any(path.startswith(prefix) for path in present):
                return f"/jets/{name}"
        return f"/jets/{JET_FOLDERS[jet][0]}"  # absent: report the planned name

    return {jet: folder(jet) for jet in JETS}


def seconds(ns: int) -> float:
    """Seconds of a nanosecond count, as Rust's `ns as f64 / 1e9` computes them.

    int -> float rounds to nearest-even like `as f64`, and the division is one correctly
    rounded IEEE operation in both languages, so the results are bit-identical.
    """
    return float(ns) / 1e9


@dataclass
class Report:
    """Failures grouped by check, each group capped at MAX_SHOWN lines when printed."""

    failures: dict[str, list[str]] = field(default_factory=dict)

    def fail(self, check: str, message: str) -> None:
        self.failures.setdefault(check, []).append(message)

    def print(self) -> None:
        for check, messages in self.failures.items():
            print(f"FAIL {check}: {len(messages)} difference(s)")
            for message in messages[:MAX_SHOWN]:
                print(f"  {message}")
            if len(messages) > MAX_SHOWN:
                print(f"  ... and {len(messages) - MAX_SHOWN} more")


# ----- inputs -----


@dataclass
class Csv:
    times: list[float]  # time_s of each row, in file order
    columns: dict[str, list[str]]  # raw text of each column, by header name

    def floats(self, name: str) -> list[float]:
        # The CSV holds shortest round-trip decimals (and NaN/inf/-inf): float() is exact.
        return [float(text) for text in self.columns[name]]


def read_csv(path: str) -> Csv:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file")
    header, body = rows[0], rows[1:]
    for number, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{number}: {len(row)} fields, the header has {len(header)}")
    columns = {name.strip(): [row[i].strip() for row in body] for i, name in enumerate(header)}
    if "time_s" not in columns:
        raise ValueError(f"{path}: no time_s column in the header {header}")
    return Csv(times=[float(t) for t in columns["time_s"]], columns=columns)


def open_recording(path: str) -> ChunkStore:
    # stream().collect() also reads files without a footer, unlike RrdReader.store().
    return RrdReader(path).stream().collect()


@dataclass
class Series:
    """One entity's scalar series on sim_time, as the dataframe reader returns it."""

    times_ns: list[int]  # sorted, distinct (the reader keeps one row per time)
    values: list[float | None]  # None: a row without exactly one scalar


def read_series(store: ChunkStore, path: str) -> Series:
    """The dataframe view of one scalar entity on sim_time, sorted by time."""
    table = store.reader(index=TIMELINE, contents=[entity(path)]).to_arrow_table()
    column = f"{entity(path)}:{SCALAR}"
    if column not in table.column_names:
        return Series([], [])
    times = pc.cast(table[TIMELINE], pa.int64()).to_pylist()  # durations as integer ns
    values = [v[0] if v is not None and len(v) == 1 else None for v in table[column].to_pylist()]
    rows = sorted(zip(times, values), key=lambda row: row[0])  # the reader does not promise order
    return Series([t for t, _ in rows], [v for _, v in rows])


def raw_row_count(store: ChunkStore, path: str) -> int:
    """Temporal rows carrying a scalar, counted in the chunks: no deduplication by time."""
    chunks = store.stream().filter(content=entity(path), is_static=False, components=SCALAR)
    count = 0
    for chunk in chunks:
        batch = chunk.to_record_batch()
        if SCALAR in batch.schema.names:
            scalars = batch.column(SCALAR)
            count += len(scalars) - scalars.null_count
    return count


# ----- checks -----


def check_layout(store: ChunkStore, jets: dict[str, str], report: Report) -> bool:
    """a. sim_time is a nanosecond-duration timeline; the entities have the right archetypes.

    Returns whether sim_time exists, since checks b and c cannot be run without it.
    """
    schema = store.schema()
    timelines = [c.name for c in schema.index_columns()]
    has_timeline = TIMELINE in timelines
    if not has_timeline:
        report.fail("a/timeline", f"no `{TIMELINE}` timeline; the recording has {timelines}")
    elif (time_type := pa.schema(schema).field(TIMELINE).type) != pa.duration("ns"):
        # The Schema exports as Arrow; a duration timeline is Arrow duration[ns].
        report.fail("a/timeline", f"`{TIMELINE}` is {time_type}, expected a duration (duration[ns])")

    present = set(schema.entity_paths())
    for path in REQUIRED_SCALARS:
        if entity(path) not in present:
            report.fail("a/entities", f"missing {path}")
        elif schema.column_for(entity(path), SCALAR) is None:
            report.fail("a/entities", f"{path} has no {SCALAR} column (not rr.Scalars)")
    for folder in jets.values():
        if entity(f"{folder}/on") not in present:
            report.fail("a/entities", f"missing {folder}/on")
    if schema.column_for(entity(TEXT_LOG), "TextLog:text") is None:
        report.fail("a/entities", f"missing {TEXT_LOG} (TextLog)")
    return has_timeline


def check_series(store: ChunkStore, data: Csv, report: Report) -> None:
    """b. Each compared series has the CSV's times and values, bit for bit."""
    if len(set(map(bits, data.times))) != len(data.times):
        report.fail("b/csv", "the CSV repeats a time_s, so rows cannot be matched by time")
        return
    csv_times = {bits(t) for t in data.times}
    for path, name in COMPARED_SERIES:
        check = f"b{path}"
        if name not in data.columns:
            report.fail(check, f"the CSV has no {name} column")
            continue
        try:
            expected = {bits(t): v for t, v in zip(data.times, data.floats(name))}
        except ValueError as e:
            report.fail(check, f"the CSV's {name} column: {e}")
            continue
        series = read_series(store, path)
        seen = set()
        for ns, value in zip(series.times_ns, series.values):
            t = seconds(ns)
            seen.add(bits(t))
            if bits(t) not in expected:
                report.fail(check, f"row at {ns} ns (t = {t!r} s) has no CSV row at that time")
            elif value is None:
                report.fail(check, f"row at t = {t!r} s: not exactly one scalar")
            elif not same_float(value, expected[bits(t)]):
                report.fail(check, f"t = {t!r} s: recording {show(value)} != CSV {show(expected[bits(t)])}")
        for t in data.times:
            if bits(t) not in seen:
                report.fail(check, f"no row at CSV time t = {t!r} s")
        # The dataframe shows one row per time; more raw rows means hidden duplicates.
        raw = raw_row_count(store, path)
        if raw != len(csv_times):
            report.fail(check, f"{raw} rows logged, the CSV has {len(csv_times)} samples")


def jet_state(series: Series, edge_times_s: list[float], t: float) -> float:
    """A jet's state at CSV time t: the value of its last row at or before t.

    The reader already kept only the last row logged at each time, so that row is the state
    after every edge at that time. Before the first row a jet is off (jets start off).
    `edge_times_s` is seconds() of series.times_ns: comparing seconds is comparing ns,
    since seconds() is increasing and one-to-one on simulator times.
    """
    i = bisect.bisect_right(edge_times_s, t)
    return series.values[i - 1] if i > 0 else 0.0


def check_jets(store: ChunkStore, jets: dict[str, str], data: Csv, report: Report) -> None:
    """c. Each CSV row's 0/1 jet column equals the jet's on-series as a step function."""
    for jet, folder in jets.items():
        check = f"c{folder}/on"
        if jet not in data.columns:
            report.fail(check, f"the CSV has no `{jet}` column")
            continue
        series = read_series(store, f"{folder}/on")
        for ns, v in zip(series.times_ns, series.values):
            if v not in (0.0, 1.0):
                report.fail(check, f"row at {ns} ns is {v!r}, not 0 or 1")
        edge_times_s = [seconds(ns) for ns in series.times_ns]
        for t, text in zip(data.times, data.columns[jet]):
            if text not in ("0", "1"):
                report.fail(check, f"CSV t = {t!r} s: `{text}` is not 0 or 1")
                continue
            state = jet_state(series, edge_times_s, t)
            if float(text) != state:
                report.fail(check, f"t = {t!r} s: CSV {text}, recording state {state!r}")


def check_firings(store: ChunkStore, jets: dict[str, str], summary: dict, report: Report) -> None:
    """d. Logged firings + stuck-on events = the summary's pulse count, per jet.

    A jet that sticks on starts a firing with no planned duration, which is not logged as a
    firing_duration_s row but is counted in `pulses`; hence the `stuck_on_events` term.
    """
    pulses = summary.get("pulses")
    stuck = summary.get("stuck_on_events", {})
    if not isinstance(pulses, dict):
        report.fail("d/summary", "the summary has no `pulses` object keyed by jet")
        return
    if not isinstance(stuck, dict):
        report.fail("d/summary", f"`stuck_on_events` should be an object keyed by jet, got {stuck!r}")
        return
    for jet, folder in jets.items():
        logged = raw_row_count(store, f"{folder}/firing_duration_s")
        expected = pulses.get(jet)
        if logged + stuck.get(jet, 0) != expected:
            report.fail(
                f"d{folder}/firing_duration_s",
                f"{logged} rows + {stuck.get(jet, 0)} stuck-on events != pulses[{jet!r}] = {expected!r}",
            )


def check_limits(store: ChunkStore, data: Csv, summary: dict, report: Report) -> None:
    """f. Each limit series is the summary's limit, at exactly the CSV's times."""
    limits = {c["name"]: c["limit"] for c in summary.get("criteria", [])}
    csv_times = sorted(bits(t) for t in data.times)
    for path, criterion, signs in LIMIT_SERIES:
        check = f"f{path}"
        if criterion not in limits:
            report.fail(check, f"the summary has no criterion {criterion!r}")
            continue
        expected = [sign * limits[criterion] for sign in signs]
        table = store.reader(index=TIMELINE, contents=[entity(path)]).to_arrow_table()
        column = f"{entity(path)}:{SCALAR}"
        if column not in table.column_names:
            report.fail(check, f"missing {path} (Scalars)")
            continue
        times = pc.cast(table[TIMELINE], pa.int64()).to_pylist()
        rows = [(t, v) for t, v in zip(times, table[column].to_pylist()) if v is not None]
        got_times = sorted(bits(seconds(t)) for t, _ in rows)
        if got_times != csv_times:
            report.fail(check, f"{len(rows)} rows, not at the CSV's {len(csv_times)} times")
        wrong = [(t, v) for t, v in rows if not (len(v) == len(expected) and all(map(same_float, v, expected)))]
        for t, v in wrong[:MAX_SHOWN]:
            report.fail(check, f"at {t} ns: {v}, expected {expected}")


def check_documents(store: ChunkStore, report: Report) -> None:
    """e. /scenario and /summary are static TextDocuments with non-empty text."""
    schema = store.schema()
    # index=None is the reader's static-only view: one row holding every static component.
    table = store.reader(index=None, contents=STATIC_DOCUMENTS).to_arrow_table()
    for path in STATIC_DOCUMENTS:
        check = f"e{path}"
        descriptor = schema.column_for(path, "TextDocument:text")
        if descriptor is None:
            report.fail(check, "missing (no TextDocument:text column)")
            continue
        if not descriptor.is_static:
            report.fail(check, "TextDocument is not static")
            continue
        texts = table[descriptor.name].to_pylist() if descriptor.name in table.column_names else []
        if not texts or not texts[-1] or not texts[-1][0]:
            report.fail(check, "static TextDocument has no text")


def branches(present: set[str]) -> dict[int, set[str]]:
    """The abandoned branches: number -> the sub-paths of its entities (`/attitude/alpha_rad`)."""
    found: dict[int, set[str]] = {}
    for path in present:
        parts = path.split("/")  # "", "rewind", n, rest...
        if len(parts) > 3 and "/".join(parts[:2]) == REWIND_ROOT and parts[2].isdigit():
            found.setdefault(int(parts[2]), set()).add("/" + "/".join(parts[3:]))
    return found


def check_branches(store: ChunkStore, report: Report) -> None:
    """g. Each branch mirrors the flight's entities; each has its rewind in the event log."""
    present = set(store.schema().entity_paths())
    found = branches(present)
    if not found:
        return
    # A branch's log and marks need no counterpart: the final flight may have logged none.
    text_logs = {entity(TEXT_LOG), entity(MARKS)}
    for number, paths in sorted(found.items()):
        for path in sorted(paths):
            if path not in present and path not in text_logs:
                report.fail("g/branches", f"{REWIND_ROOT}/{number}{path} mirrors no entity of the flight")
    table = store.reader(index=TIMELINE, contents=[entity(REWINDS)]).to_arrow_table()
    column = f"{entity(REWINDS)}:TextLog:text"
    lines = [t for row in table[column].to_pylist() if row for t in row] if column in table.column_names else []
    for number in sorted(found):
        name = f"{REWIND_ROOT}/{number}"
        if not any(re.search(rf"{re.escape(name)}(?!\d)", line) for line in lines):
            report.fail("g/rewinds", f"no line of {REWINDS} names {name}: {lines}")


# ----- main -----


def main(argv: list[str]) -> int:
    if len(argv) != 4:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    rrd_path, csv_path, summary_path = argv[1:]
    try:
        store = open_recording(rrd_path)
        data = read_csv(csv_path)
        with open(summary_path) as f:
            summary = json.load(f)
    except (OSError, ValueError, RuntimeError) as e:  # the reader raises ValueError/RuntimeError
        print(f"FAIL: cannot read the inputs: {e}")
        return 1

    report = Report()
    jets = jet_folders(set(store.schema().entity_paths()))
    if check_layout(store, jets, report):
        check_series(store, data, report)
        check_jets(store, jets, data, report)
        check_limits(store, data, summary, report)
    check_firings(store, jets, summary, report)
    check_documents(store, report)
    check_branches(store, report)

    if report.failures:
        report.print()
        return 1
    rewound = len(branches(set(store.schema().entity_paths())))
    print(f"OK: {rrd_path}: {len(data.times)} samples, {len(COMPARED_SERIES)} series bit-exact, "
          f"jets ({', '.join(jets.values())}) consistent, pulse counts, limit lines and static documents match"
          + (f", {rewound} abandoned branch(es) apart" if rewound else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
