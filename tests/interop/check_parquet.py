"""Checks a campaign's Parquet file against its CSV with pyarrow, as an analyst reads it.

    check_parquet.py ROWS.parquet ROWS.csv KEY=VALUE...

Every column of the CSV is in the Parquet file, in the same order, with a type that fits it
(whole numbers uint64, numbers float64, criteria_met bool, end_reason and the faults
dictionary-encoded strings, error a string), and every value equals the CSV's cell (an
empty cell is a null; floats compare bit for bit). Each KEY=VALUE must be in the file's
key-value metadata. Prints one line `ok: R rows, C columns` or exits 1 naming the first
difference.
"""

import csv
import math
import struct
import sys

import pyarrow as pa
import pyarrow.parquet as pq


def fail(message):
    print(f"FAIL: {message}")
    sys.exit(1)


def same_float(cell, value):
    expected = float(cell)
    if math.isnan(expected):
        return value is not None and math.isnan(value)
    return value is not None and struct.pack("<d", expected) == struct.pack("<d", value)


def expected_type(name):
    whole = {
        "run_index", "run_seed", "pulses", "steps", "rhs_evaluations", "campaign_seed",
        "campaign_runs", "campaign_dispersed_keys", "campaign_jets_with_failures",
    }
    labels = {
        "end_reason", "campaign_scenario", "campaign_scenario_hash", "campaign_name",
        "law_name", "law_version",
    }
    if name in whole:
        return "whole"
    if name in labels or name.endswith("_failure"):
        return "label"
    if name == "criteria_met":
        return "flag"
    if name == "error":
        return "text"
    return "real"


def check_type(field):
    kind = expected_type(field.name)
    t = field.type
    ok = {
        "whole": t == pa.uint64(),
        "real": t == pa.float64(),
        "flag": t == pa.bool_(),
        "label": pa.types.is_dictionary(t) and t.value_type == pa.string(),
        "text": t == pa.string(),
    }[kind]
    if not ok:
        fail(f"column {field.name} is {t}, expected a {kind} column")
    return kind


def check_cell(kind, name, row, cell, value):
    if cell == "":
        if value is not None:
            fail(f"row {row} column {name}: CSV empty, Parquet {value!r}")
        return
    good = {
        "whole": lambda: value == int(cell),
        "real": lambda: same_float(cell, value),
        "flag": lambda: value == (cell == "true"),
        "label": lambda: value == cell,
        "text": lambda: value == cell,
    }[kind]()
    if not good:
        fail(f"row {row} column {name}: CSV {cell!r}, Parquet {value!r}")


def main():
    parquet_path, csv_path, *wanted = sys.argv[1:]
    table = pq.read_table(parquet_path)
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    if table.column_names != header:
        fail(f"columns differ:\n  parquet {table.column_names}\n  csv     {header}")
    if table.num_rows != len(body):
        fail(f"{table.num_rows} Parquet rows, {len(body)} CSV rows")
    for at, name in enumerate(header):
        kind = check_type(table.schema.field(name))
        values = table.column(name).to_pylist()
        for row, (cells, value) in enumerate(zip(body, values)):
            check_cell(kind, name, row, cells[at], value)
    file_metadata = pq.read_metadata(parquet_path).metadata or {}
    metadata = {k.decode(): v.decode() for k, v in file_metadata.items()}
    for pair in wanted:
        key, value = pair.split("=", 1)
        if metadata.get(key) != value:
            fail(f"metadata {key} is {metadata.get(key)!r}, expected {value!r}")
    print(f"ok: {table.num_rows} rows, {len(header)} columns")


main()
