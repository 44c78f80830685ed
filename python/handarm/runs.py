"""Run folders from Python: handarm.read_run(folder) reads what any run wrote (four processes, --inproc,
replay) in the data vocabulary of docs/data.md: run.json as a dict and every table as a numpy record array
(text columns as str, numbers as float64)."""
import csv
import io
import json
import os
import stat

import numpy as np

# The most bytes read_run reads of one table (a 4-joint state table reaches it after 4 million ticks; read as
# Python rows it takes ten times that in memory) and of run.json (as handarm-run view reads it, runtime/view.cpp).
MAX_TABLE_BYTES = 1 << 30
MAX_RECORD_BYTES = 16 << 20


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

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.tables))

    def __repr__(self):
        shown = [repr(self.folder)]
        if "run_id" in self.record:
            shown.append(f"run_id={self.record['run_id']!r}")
        if isinstance(self.record.get("exit"), dict) and "name" in self.record["exit"]:
            shown.append(f"exit={self.record['exit']['name']!r}")
        if "ticks_count" in self.summary:
            shown.append(f"ticks={self.summary['ticks_count']}")
        return f"Run({', '.join(shown)}, tables={sorted(self.tables)})"

    def to_pandas(self, table):
        """The table `table` (a name of `tables`) as a pandas DataFrame, one column per column of the CSV."""
        if table not in self.tables:
            raise KeyError(f"{self.folder}: no table '{table}' (tables: {', '.join(sorted(self.tables))})")
        try:
            import pandas
        except ImportError as error:
            raise ImportError(f"Run.to_pandas needs pandas, which this Python cannot import ({error}): install "
                              "it (pip install pandas, or apt install python3-pandas), or use the record array "
                              f"run.{table} (numpy)") from None
        return pandas.DataFrame(self.tables[table])


def _is_number_column(name):
    if name in ("run_id", "reason", "pid", "exit_code", "command_code") or name.endswith("_name"):
        return False
    return True


def _path_of(path):
    path = os.fspath(path)
    if "\0" in path:
        raise RunError(f"{path!r}: the path contains a NUL byte")
    return path


_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def _refuse_unless_regular(path, mode):
    if not stat.S_ISREG(mode):
        kind = next((name for test, name in _KINDS if test(mode)), "not a file")
        raise RunError(f"{path}: not a regular file ({kind})")


def _read_text(path, limit, limit_name, folder):
    """The text of the regular file `path` (UTF-8, at most `limit` bytes), inside `folder` (symbolic links resolved)
    unless None; else RunError naming it and why. (A FIFO would block the reader, a device never end.)"""
    too_large = RunError(f"{path}: holds more than {limit} bytes ({limit_name})")
    try:
        _refuse_unless_regular(path, os.stat(path).st_mode)
        real = os.path.realpath(path)
        if folder is not None and os.path.commonpath([real, folder]) != folder:
            raise RunError(f"{path}: a link to {real}, outside the run folder")
        # O_NONBLOCK, O_NOFOLLOW and fstat: what is read is what was checked, even if the folder changed meanwhile.
        descriptor = os.open(real, os.O_RDONLY | os.O_NONBLOCK | os.O_NOFOLLOW | os.O_CLOEXEC)
        with open(descriptor, "rb") as file:
            status = os.fstat(descriptor)
            _refuse_unless_regular(path, status.st_mode)
            if status.st_size > limit:
                raise too_large
            data = file.read(status.st_size + 1)
            if len(data) > status.st_size:  # it grows (a run still writing it): the rest, up to the limit
                data += file.read(limit + 1 - len(data))
    except OSError as error:
        raise RunError(f"{path}: {error.strerror}") from None
    if len(data) > limit:
        raise too_large
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise RunError(f"{path}: not text (byte 0x{data[error.start]:02x} at offset {error.start} is not UTF-8)") \
            from None
    nul = text.find("\0")
    if nul >= 0:
        line = text.count("\n", 0, nul) + 1
        raise RunError(f"{path}:{line}: a NUL byte, not text")
    return text


def read_table(path):
    """One CSV of a run as a numpy record array: number columns float64 (nan stays nan), text columns str.
    Raises RunError naming the file: not a regular file, more than MAX_TABLE_BYTES, not UTF-8 text, a row of the
    wrong length, a number column with a value that is no number."""
    return _table(_path_of(path), None)


def _table(path, folder):
    rows = list(csv.reader(io.StringIO(_read_text(path, MAX_TABLE_BYTES, "handarm.runs.MAX_TABLE_BYTES", folder),
                                       newline="")))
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
    """The run in `folder`. Raises RunError naming the folder when it holds no run.json (not a run folder), or
    the file that cannot be read: only regular files inside the folder are (a link out of it is refused)."""
    folder = _path_of(folder)
    record_path = os.path.join(folder, "run.json")
    if not os.path.isdir(folder):
        raise RunError(f"{folder}: not a folder")
    if not os.path.lexists(record_path):
        raise RunError(f"{folder}: not a run folder (no run.json)")
    inside = os.path.realpath(folder)
    try:
        record = json.loads(_read_text(record_path, MAX_RECORD_BYTES, "handarm.runs.MAX_RECORD_BYTES", inside))
    except json.JSONDecodeError as error:
        raise RunError(f"{record_path}: not JSON ({error.msg}, line {error.lineno})") from None
    tables = {}
    for entry in sorted(os.listdir(folder)):
        if entry.endswith(".csv"):
            tables[entry[: -len(".csv")]] = _table(os.path.join(folder, entry), inside)
    return Run(folder, record, tables)
