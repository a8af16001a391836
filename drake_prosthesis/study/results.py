"""Crash-safe study results: one JSON line per finished episode, appended and fsync'd.

A study folder holds ``study.json`` (the study spec that produced it) and ``episodes.jsonl``.
Each line is one record::

    {"episode_id": ..., "status": "ok" | "error", "spec": {...episode spec...},
     "metrics": {...} | null, "error": null | "...", "wall_s": ..., "worker": ..., "finished_at": ...}

A record is written with one ``write`` of the whole line followed by ``fsync``, so a crash
leaves at most a half-written *last* line. Reading ignores such a line, and opening the file
for appending cuts it off first, so the next record starts on a fresh line. Resuming a study
skips every episode that has an ``ok`` record (errored episodes are run again).
"""

from __future__ import annotations

import json
import os
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

from drake_prosthesis.errors import UserError

RESULTS_FILE = "episodes.jsonl"
SPEC_FILE = "study.json"
FORMAT = "drake_prosthesis.study_results"
FORMAT_VERSION = 1


@dataclass
class ReadResult:
    """Records of a results file: the last record per episode id, in file order."""

    records: dict[str, dict] = field(default_factory=dict)
    skipped_lines: int = 0
    """Lines that were not valid records (a half-written last line after a crash)."""

    @property
    def finished(self) -> set[str]:
        return {k for k, r in self.records.items() if r.get("status") == "ok"}


def read_records(path: str | Path) -> ReadResult:
    """Read a results file, ignoring lines that are not complete JSON records."""
    out = ReadResult()
    path = Path(path)
    if not path.exists():
        return out
    with open(path, "rb") as f:
        for raw in f:
            if not raw.endswith(b"\n"):  # half-written last line
                out.skipped_lines += 1
                continue
            try:
                rec = json.loads(raw)
            except (json.JSONDecodeError, UnicodeDecodeError):
                out.skipped_lines += 1
                continue
            if not isinstance(rec, dict) or "episode_id" not in rec:
                out.skipped_lines += 1
                continue
            out.records[rec["episode_id"]] = rec
    return out


def _repair_tail(path: Path) -> None:
    """Cut a half-written last line (no trailing newline) so appends start on a fresh line."""
    if not path.exists():
        return
    with open(path, "rb+") as f:
        f.seek(0, os.SEEK_END)
        size = f.tell()
        if size == 0:
            return
        f.seek(size - 1)
        if f.read(1) == b"\n":
            return
        # Find the last newline and truncate after it.
        pos, chunk = size, 4096
        keep = 0
        while pos > 0:
            start = max(0, pos - chunk)
            f.seek(start)
            data = f.read(pos - start)
            i = data.rfind(b"\n")
            if i >= 0:
                keep = start + i + 1
                break
            pos = start
        f.truncate(keep)
        f.flush()
        os.fsync(f.fileno())


class ResultStore:
    """The results of one study folder.

    Parameters
    ----------
    folder : path
        Created if missing. Holds ``study.json`` and ``episodes.jsonl``.
    """

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.path = self.folder / RESULTS_FILE
        self.spec_path = self.folder / SPEC_FILE
        self._file = None

    # ---- the study spec
    def write_spec(self, spec_dict: dict) -> None:
        """Record the study spec, or check that the folder holds results of the same study."""
        self.folder.mkdir(parents=True, exist_ok=True)
        doc = {"format": FORMAT, "format_version": FORMAT_VERSION, "study": spec_dict}
        if self.spec_path.exists():
            try:
                old = json.loads(self.spec_path.read_text())["study"]
            except (json.JSONDecodeError, KeyError, TypeError):
                raise UserError(f"{self.spec_path}: not a study results file") from None
            if old != spec_dict:
                diff = [k for k in sorted(set(old) | set(spec_dict)) if old.get(k) != spec_dict.get(k)]
                raise UserError(
                    f"{self.folder} holds results of a different study (differs in: "
                    f"{', '.join(diff)}); use another --out folder or delete this one")
            return
        tmp = self.spec_path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
        os.replace(tmp, self.spec_path)

    def read_spec(self) -> dict:
        if not self.spec_path.exists():
            raise UserError(f"{self.folder}: no {SPEC_FILE}; not a study results folder")
        try:
            return json.loads(self.spec_path.read_text())["study"]
        except (json.JSONDecodeError, KeyError, TypeError):
            raise UserError(f"{self.spec_path}: not a study results file") from None

    # ---- records
    def read(self) -> ReadResult:
        return read_records(self.path)

    def __enter__(self) -> "ResultStore":
        self.open()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def open(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        _repair_tail(self.path)
        self._file = open(self.path, "ab")

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def append(self, record: dict) -> None:
        """Append one record as one line and fsync it."""
        if self._file is None:
            self.open()
        line = (json.dumps(record, sort_keys=True, allow_nan=False) + "\n").encode()
        self._file.write(line)
        self._file.flush()
        os.fsync(self._file.fileno())


def make_record(spec: dict, metrics: dict | None, error: str | None, wall_s: float) -> dict:
    """A results line for one episode."""
    return {
        "episode_id": spec["episode_id"],
        "status": "ok" if error is None else "error",
        "spec": spec,
        "metrics": metrics,
        "error": error,
        "wall_s": float(wall_s),
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def iter_ok(records: dict[str, dict]) -> Iterator[dict]:
    for r in records.values():
        if r.get("status") == "ok":
            yield r
