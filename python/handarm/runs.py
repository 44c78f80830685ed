"""Run folders from Python: handarm.read_run(folder) reads what any run wrote (four processes, --inproc,
replay) in the data vocabulary of docs/data.md: run.json as a dict and every table as a numpy record array
(text columns as str, numbers as float64)."""
import csv
import json
import os

import numpy as np


class RunError(ValueError):
    """A folder that is not a run, or a table that cannot be read; the message names the file."""


class Run:
    """A run folder: `record` (run.json), `summary` (its summary numbers), `tables` (name -> record array),
    and each table as an attribute (run.state, run.figure, run.command, ...)."""

    def __init__(self, folder, record, tables):
        self.folder = folder
        self.record = record
        self.summary = record.get("summary", {})
        self.tables = tables

    def __getattr__(self, name):
        tables = self.__dict__.get("tables", {})
        if name in tables:
            return tables[name]
        raise AttributeError(f"{self.__dict__.get('folder')}: no table '{name}' (tables: {', '.join(sorted(tables))})")

    def __repr__(self):
        return f"Run({self.folder!r}, tables={sorted(self.tables)})"


def _is_number_column(name):
    if name in ("run_id", "reason", "pid", "exit_code", "command_code") or name.endswith("_name"):
        return False
    return True


def read_table(path):
    """One CSV of a run as a numpy record array: number columns float64 (nan stays nan), text columns str."""
    try:
        with open(path, newline="") as file:
            rows = list(csv.reader(file))
    except OSError as error:
        raise RunError(f"{path}: {error.strerror}") from None
    if not rows:
        raise RunError(f"{path}: empty (no header row)")
    header, body = rows[0], rows[1:]
    for number, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise RunError(f"{path}:{number}: {len(row)} values for {len(header)} columns")
    columns = []
    for index, name in enumerate(header):
        values = [row[index] for row in body]
        if _is_number_column(name):
            try:
                columns.append(np.array([float(v) for v in values], dtype=np.float64))
            except ValueError:
                bad = next(v for v in values if not _parses(v))
                raise RunError(f"{path}: column {name}: '{bad}' is not a number") from None
        else:
            columns.append(np.array(values, dtype=str))
    return np.rec.fromarrays(columns, names=header) if body else np.rec.fromarrays(
        [np.zeros(0) for _ in header], names=header)


def _parses(value):
    try:
        float(value)
        return True
    except ValueError:
        return False


def read_run(folder):
    """The run in `folder`. Raises RunError naming the folder when it holds no run.json (not a run folder)."""
    record_path = os.path.join(folder, "run.json")
    if not os.path.isdir(folder):
        raise RunError(f"{folder}: not a folder")
    if not os.path.isfile(record_path):
        raise RunError(f"{folder}: not a run folder (no run.json)")
    try:
        with open(record_path) as file:
            record = json.load(file)
    except json.JSONDecodeError as error:
        raise RunError(f"{record_path}: not JSON ({error.msg}, line {error.lineno})") from None
    tables = {}
    for entry in sorted(os.listdir(folder)):
        if entry.endswith(".csv"):
            tables[entry[: -len(".csv")]] = read_table(os.path.join(folder, entry))
    return Run(folder, record, tables)
