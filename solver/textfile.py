"""Reading an input file named by the user (a model or preset TOML) without letting the path hurt the process.

Only a regular file is read (a FIFO would block, ``/dev/zero`` would fill the memory), at most
``MAX_INPUT_BYTES``, as UTF-8; TOML nested too deeply for the parser is refused. Every problem is an
:class:`~solver.validation.InputError` naming the field and the file (one line, exit 2 on the command line).
"""
from __future__ import annotations

import os
import stat
import tomllib

from .validation import InputError

MAX_INPUT_BYTES = 1 << 20  # a preset is a few KB; 1 MB leaves room for a long error table


def read_input_text(path, field: str, max_bytes: int = MAX_INPUT_BYTES) -> str:
    """The text of ``path``; InputError(field, why) for a missing, special, oversized or non-UTF-8 file."""
    shown = str(path)[:200]
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise InputError(field, f"file not found: {shown}") from None
    except (OSError, ValueError) as err:
        raise InputError(field, f"cannot be read ({shown}): {getattr(err, 'strerror', None) or err}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise InputError(field, f"is not a regular file ({shown}: a directory, FIFO or device)")
        data = os.read(fd, max_bytes + 1)  # a regular file: one read returns what there is, up to the cap
        while len(data) <= max_bytes:
            more = os.read(fd, max_bytes + 1 - len(data))
            if not more:
                break
            data += more
    except OSError as err:
        raise InputError(field, f"cannot be read ({shown}): {err.strerror or err}") from None
    finally:
        os.close(fd)
    if len(data) > max_bytes:
        raise InputError(field, f"is larger than {max_bytes} bytes ({shown})")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(field, f"is not UTF-8 text ({shown}: byte {err.start})") from None


def parse_toml(text: str, field: str, source: str) -> dict:
    """tomllib.loads with its failures as InputError (a syntax error, or nesting too deep for the parser)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(field, f"is not valid TOML ({source}): {err}") from None
    except RecursionError:
        raise InputError(field, f"is not valid TOML ({source}): nested too deeply") from None
