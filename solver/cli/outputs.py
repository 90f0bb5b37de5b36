"""Output files of a command: every path checked before any work, then all written or none.

    check_outputs([("--json", args.json), ("--csv", args.csv)])      # at the start: InputError for a bad path
    write_all([("--json", args.json, lambda p: write_json(p, data)), ...])   # at the end

``write_all`` first has each writer produce its whole file under a temporary name beside the target (the
writers are the usual atomic ones, so a temporary is complete or absent), and only when every one succeeded
renames them into place. A failure on the way (disk full, a folder that vanished) removes the temporaries and is
an InputError naming the flag: no output is half-written, and none is written when another one failed. (A rename
that fails after an earlier one succeeded cannot be undone; that needs the target to change between the check
and the rename.)
"""
from __future__ import annotations

import os
import secrets
import tempfile
from pathlib import Path
from typing import Callable

from ..validation import InputError


def check_output(flag: str, path) -> None:
    """InputError unless ``path`` can be written: not empty, not a directory or special file, in a folder that
    exists or can be created, where a file can be made."""
    if path is None:
        return
    if not str(path).strip():
        raise InputError(flag, "must be a file path, got an empty string")
    p = Path(path)
    shown = str(path)[:200]
    try:
        if p.is_dir():
            raise InputError(flag, f"is a directory: {shown} (give a file name)")
        if p.exists() and not p.is_file():
            raise InputError(flag, f"is not a regular file: {shown}")
        folder = p.absolute().parent
        while not folder.exists():  # the writers create missing folders: check the nearest one that exists
            folder = folder.parent
    except OSError as err:  # a name too long, a loop of links
        raise InputError(flag, f"is not a usable path ({shown}): {err.strerror or err}") from None
    if not folder.is_dir():
        raise InputError(flag, f"cannot be written: {folder} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".spurdyn-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise InputError(flag, f"cannot be written in {folder}: {err.strerror or err}") from None


def check_outputs(pairs) -> None:
    for flag, path in pairs:
        check_output(flag, path)


def write_all(items: list[tuple[str, object, Callable[[Path], None]]]) -> None:
    """Write every ``(flag, path, writer)`` with ``path`` not None, all or nothing (module docstring)."""
    items = [(flag, Path(path), fn) for flag, path, fn in items if path is not None]
    staged: list[tuple[str, Path, Path]] = []
    try:
        for flag, path, fn in items:
            tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.part")
            try:
                fn(tmp)
            except OSError as err:
                raise InputError(flag, f"cannot be written ({str(path)[:200]}): {err.strerror or err}") from None
            staged.append((flag, tmp, path))
        for flag, tmp, path in staged:
            try:
                os.replace(tmp, path)
            except OSError as err:
                raise InputError(flag, f"cannot be written ({str(path)[:200]}): {err.strerror or err}") from None
    finally:
        for _, tmp, _ in staged:
            if tmp.exists():
                tmp.unlink()
