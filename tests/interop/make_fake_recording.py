#!/usr/bin/env python3
"""Write a small fake `descent` run (run.rrd, run.csv, summary.json) to test check_recording.py.

Usage: make_fake_recording.py [--out DIR] [--perturb KIND] [--jet-folders symbols|words]

The recording has the real layout (entities, archetypes, static series styles, `sim_time` as
durations and a `step` sequence) with a few samples and jet edges; the CSV and summary match
it exactly. Jet entities are `/jets/roll+/...` (symbols, the planned layout) or
`/jets/roll_plus/...` (words, as src/record/rerun.rs spells them).
`--perturb` breaks one thing so that the checker must fail:

  none        nothing (the checker must pass)
  alpha-ulp   one /attitude/alpha_rad value in the recording is one ulp higher than the CSV's
  time-ns     one /trajectory/altitude_m row in the recording is 1 ns late
  duplicate   one extra /attitude/omega_x_rad_s row at an existing time (the dataframe hides it)
  edge-order  one jet edge is logged new value first, then old value
  jet-csv     one CSV jet cell is flipped
  pulses      the summary claims one more roll+ pulse
  limit       one row of the omega_x limit lines is off the summary's limit

Prints the three paths, space-separated, on stdout (a temp dir unless --out is given).
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import uuid
from pathlib import Path

import numpy as np
import rerun as rr

# The layout the checker requires (one list, in the checker).
from check_recording import LIMIT_SERIES  # noqa: E402
from check_recording import REQUIRED_SCALARS as SCALARS  # noqa: E402

JETS = ["roll+", "roll-", "transverse+", "transverse-"]
WORDS = {"roll+": "roll_plus", "roll-": "roll_minus", "transverse+": "transverse_plus", "transverse-": "transverse_minus"}
THRUST_N = 40.0
# The deploy criteria in the fake summary, by the summary's criterion name.
LIMITS = {"|alpha| rad": 0.1, "|omega_x| rad/s": 0.07}

# Samples every 50 ms and a last one off the grid, as a run that ends on an event.
SAMPLE_NS = [k * 50_000_000 for k in range(20)] + [987_654_321]

# Commanded firings: (jet, start ns, duration ns). roll- never fires (no firing entities).
# Some edges fall exactly on sample times, where the CSV shows the state after the edge.
FIRINGS = [
    ("transverse+", 50_000_000, 100_000_000),
    ("roll+", 120_000_000, 50_000_000),
    ("transverse-", 200_000_000, 50_000_000),
    ("roll+", 300_000_000, 100_000_000),
]
# Stuck-on faults: (jet, ns). The jet stays on to the end; no firing_duration_s row.
STUCK_ON = [("transverse-", 600_000_000)]


def seconds(ns: int) -> float:
    return float(ns) / 1e9  # as Rust's `ns as f64 / 1e9`


def shortest(x: float) -> str:
    """Shortest round-trip decimal, like the Rust CSV writer (which drops a trailing .0)."""
    text = repr(x)
    return text[:-2] if text.endswith(".0") else text


def sample_values(ns: int) -> dict[str, float]:
    """Made-up but non-trivial values (irrational-looking, so bit errors would show)."""
    t = seconds(ns)
    values = {path: math.sin(1.7 * t + i) * 10.0 ** (i % 5 - 2) for i, path in enumerate(SCALARS)}
    values["/trajectory/altitude_m"] = 12_000.0 - 431.7 * t + 3.1 * t * t
    values["/attitude/alpha_rad"] = 0.35 * math.exp(-0.9 * t) * math.cos(11.3 * t)
    values["/attitude/omega_x_rad_s"] = -0.02 + 0.013 * math.sin(5.1 * t) / (1.0 + t)
    return values


def jet_edges() -> list[tuple[int, str, bool]]:
    """(ns, jet, on) for every switch, sorted by time."""
    edges = []
    for jet, start, duration in FIRINGS:
        edges += [(start, jet, True), (start + duration, jet, False)]
    edges += [(ns, jet, True) for jet, ns in STUCK_ON]
    return sorted(edges)


def state_at(edges: list[tuple[int, str, bool]], jet: str, ns: int) -> bool:
    on = False
    for t, j, value in edges:
        if j == jet and t <= ns:
            on = value
    return on


def write_recording(path: Path, perturb: str, summary: dict, folder: dict[str, str]) -> None:
    edges = jet_edges()
    with rr.RecordingStream("descent-fake", recording_id=uuid.uuid4()) as rec:
        rec.save(path)
        rec.set_log_time_enabled(False)
        rec.log("/scenario", rr.TextDocument("# fake\nname = \"fake\"\n", media_type="text/markdown"), static=True)
        # Static styles, as the simulator logs them: every jet entity exists even if unused.
        for series in SCALARS:
            rec.log(series, rr.SeriesLines(names=[series.rsplit("/", 1)[1]]), static=True)
        for jet in JETS:
            rec.log(f"{folder[jet]}/on", rr.SeriesLines(names=[f"{jet} on"]), static=True)
            for name in ("firing_duration_s", "firing_impulse_n_s"):
                rec.log(f"{folder[jet]}/{name}", rr.SeriesPoints(names=[f"{jet} {name}"]), static=True)

        def at(step: int, ns: int) -> None:
            rec.set_time("step", sequence=step)
            rec.set_time("sim_time", duration=np.timedelta64(ns, "ns"))  # exact ns, no float

        # Initial jet states at t = 0, so every /jets/<jet>/on exists even if it never fires.
        at(0, 0)
        for jet in JETS:
            rec.log(f"{folder[jet]}/on", rr.Scalars(0.0))
        rec.log("/log", rr.TextLog("scenario `fake` loaded", level=rr.TextLogLevel.INFO))

        # Everything in time order; at equal times edges and firings come before the sample.
        events = [(ns, 0, ("edge", jet, on)) for ns, jet, on in edges]
        events += [(start, 1, ("firing", jet, duration)) for jet, start, duration in FIRINGS]
        events += [(ns, 2, ("sample", k)) for k, ns in enumerate(SAMPLE_NS)]
        perturbed_edge = False
        for ns, _, event in sorted(events, key=lambda e: (e[0], e[1])):
            at(step_of(ns), ns)
            if event[0] == "edge":
                _, jet, on = event
                old, new = float(not on), float(on)
                if perturb == "edge-order" and not perturbed_edge:
                    old, new, perturbed_edge = new, old, True
                rec.log(f"{folder[jet]}/on", rr.Scalars(old))  # old then new: a vertical step
                rec.log(f"{folder[jet]}/on", rr.Scalars(new))
            elif event[0] == "firing":
                _, jet, duration = event
                rec.log(f"{folder[jet]}/firing_duration_s", rr.Scalars(seconds(duration)))
                rec.log(f"{folder[jet]}/firing_impulse_n_s", rr.Scalars(THRUST_N * seconds(duration)))
            else:
                log_sample(rec, event[1], ns, perturb)
                rec.log("/world/lander", rr.Boxes3D(half_sizes=[[1.0, 1.0, 0.5]]))

        rec.log("/log", rr.TextLog("time limit", level=rr.TextLogLevel.INFO))
        # Logged last, as the simulator does once the run has ended.
        rec.log("/summary", rr.TextDocument(json.dumps(summary, indent=2)), static=True)


def step_of(ns: int) -> int:
    return ns // 1_000_000  # one fake integration step per ms


def log_sample(rec: rr.RecordingStream, k: int, ns: int, perturb: str) -> None:
    values = sample_values(ns)
    if perturb == "alpha-ulp" and k == 7:
        values["/attitude/alpha_rad"] = math.nextafter(values["/attitude/alpha_rad"], math.inf)
    for path, value in values.items():
        if perturb == "time-ns" and k == 5 and path == "/trajectory/altitude_m":
            rec.set_time("sim_time", duration=np.timedelta64(ns + 1, "ns"))
            rec.log(path, rr.Scalars(value))
            rec.set_time("sim_time", duration=np.timedelta64(ns, "ns"))
            continue
        rec.log(path, rr.Scalars(value))
    for path, criterion, signs in LIMIT_SERIES:
        row = [sign * LIMITS[criterion] for sign in signs]
        if perturb == "limit" and k == 9 and len(row) > 1:
            row[1] = -row[0] * 2.0
        rec.log(path, rr.Scalars(row))
    if perturb == "duplicate" and k == 3:
        rec.log("/attitude/omega_x_rad_s", rr.Scalars(values["/attitude/omega_x_rad_s"]))


# The real CSV's columns, in order, and the entity each number comes from.
CSV_BEFORE_JETS = [
    ("altitude_m", "/trajectory/altitude_m"),
    ("velocity_m_s", "/trajectory/velocity_m_s"),
    ("dynamic_pressure_pa", "/trajectory/dynamic_pressure_pa"),
    ("alpha_rad", "/attitude/alpha_rad"),
    ("omega_x_rad_s", "/attitude/omega_x_rad_s"),
    ("theta_rad", "/attitude/theta_rad"),
    ("k_alpha", "/validity/k_alpha"),
    ("k_omega", "/validity/k_omega"),
    ("alpha_avg_rad", "/attitude/alpha_avg_rad"),
    ("omega_x_avg_rad_s", "/attitude/omega_x_avg_rad_s"),
]
CSV_AFTER_JETS = [
    ("flight_path_angle_rad", "/trajectory/flight_path_angle_rad"),
    ("torque_roll_cmd_n_m", "/control/torque/roll_cmd_n_m"),
    ("torque_transverse_cmd_n_m", "/control/torque/transverse_cmd_n_m"),
    ("torque_roll_n_m", "/control/torque/roll_n_m"),
    ("torque_transverse_n_m", "/control/torque/transverse_n_m"),
    ("propellant_kg", "/control/propellant_kg"),
]


def write_csv(path: Path, perturb: str) -> None:
    edges = jet_edges()
    header = ["time_s"] + [c for c, _ in CSV_BEFORE_JETS] + JETS + [c for c, _ in CSV_AFTER_JETS]
    lines = [",".join(header)]
    for k, ns in enumerate(SAMPLE_NS):
        values = sample_values(ns)
        jets = ["1" if state_at(edges, jet, ns) else "0" for jet in JETS]
        if perturb == "jet-csv" and k == 13:
            jets[0] = "1" if jets[0] == "0" else "0"
        fields = [shortest(seconds(ns))] + [shortest(values[e]) for _, e in CSV_BEFORE_JETS]
        fields += jets + [shortest(values[e]) for _, e in CSV_AFTER_JETS]
        lines.append(",".join(fields))
    path.write_text("\n".join(lines) + "\n")


def make_summary(perturb: str) -> dict:
    pulses = {jet: sum(1 for j, _, _ in FIRINGS if j == jet) for jet in JETS}
    stuck = {jet: sum(1 for j, _ in STUCK_ON if j == jet) for jet in JETS}
    for jet in JETS:
        pulses[jet] += stuck[jet]  # a stuck-on jet counts as a pulse, as in the simulator
    if perturb == "pulses":
        pulses["roll+"] += 1
    criteria = [{"name": name, "value": 0.0, "limit": limit, "met": True} for name, limit in LIMITS.items()]
    return {
        "scenario": "fake",
        "end_reason": "time_limit",
        "pulses": pulses,
        "stuck_on_events": stuck,
        "criteria": criteria,
    }


PERTURBATIONS = ["none", "alpha-ulp", "time-ns", "duplicate", "edge-order", "jet-csv", "pulses", "limit"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, help="output folder (default: a new temp dir)")
    parser.add_argument("--perturb", choices=PERTURBATIONS, default="none")
    parser.add_argument("--jet-folders", choices=["symbols", "words"], default="symbols")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="descent-fake-"))
    out.mkdir(parents=True, exist_ok=True)
    rrd, csv_path, summary_path = out / "run.rrd", out / "run.csv", out / "summary.json"

    summary = make_summary(args.perturb)
    summary_path.write_text(json.dumps(summary, indent=2) + "\n")
    write_csv(csv_path, args.perturb)
    folder = {jet: f"/jets/{jet if args.jet_folders == 'symbols' else WORDS[jet]}" for jet in JETS}
    write_recording(rrd, args.perturb, summary, folder)
    print(rrd, csv_path, summary_path)


if __name__ == "__main__":
    main()
