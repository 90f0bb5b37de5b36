"""The presenter key from ``--presenter-key-file FILE``: the first line, stripped."""
from __future__ import annotations

import os

from solver.validation import InputError

from .small_file import FileProblem, read_small_file

MAX_KEY_FILE_BYTES = 4096
MIN_KEY_CHARS = 12  # why: shorter keys are refused, a 6-character one was guessed in 2 s before the lock-out


def read_key_file(path: str) -> str:
    """The key in ``path``; InputError naming --presenter-key-file and the problem otherwise."""
    flag = "--presenter-key-file"
    try:
        data = read_small_file(os.path.expanduser(path), MAX_KEY_FILE_BYTES)
    except FileNotFoundError:
        raise InputError(flag, f"file not found: {path}") from None
    except FileProblem as err:
        raise InputError(flag, f"{path} {err}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(flag, f"{path} is not UTF-8 text") from None
    lines = text.splitlines()
    key = lines[0].strip() if lines else ""
    if not key:
        raise InputError(flag, f"{path} is empty (the key is its first line)")
    if len(key) < MIN_KEY_CHARS:
        raise InputError(flag, f"the key in {path} has {len(key)} characters, at least {MIN_KEY_CHARS} needed")
    return key
