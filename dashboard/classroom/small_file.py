"""Reading a small file an operator named (state file, key file) without letting the path hurt the server.

Opened with O_NONBLOCK (a FIFO would otherwise block the start until someone writes to it) and checked with
fstat on the open descriptor (no race with a swap of the path): only a regular file is read, and at most
``max_bytes``. A symlink to a regular file is followed (an operator may keep the file elsewhere); a symlink to
/dev/zero or a device is refused as "not a regular file".
"""
from __future__ import annotations

import os
import stat


class FileProblem(ValueError):
    """The file exists but cannot be used; the message says why in a few words."""


def read_small_file(path, max_bytes: int) -> bytes:
    """The whole content. FileNotFoundError if missing; FileProblem for anything else that is wrong."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise
    except IsADirectoryError:
        raise FileProblem("is a directory, not a file") from None
    except OSError as err:
        raise FileProblem(f"cannot be opened ({err.strerror or err})") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise FileProblem("is a directory, not a file")
        if not stat.S_ISREG(st.st_mode):
            raise FileProblem("is not a regular file (a FIFO, a device or a socket)")
        if st.st_size > max_bytes:
            raise FileProblem(f"is {st.st_size} bytes, more than the {max_bytes} allowed")
        chunks, n = [], 0
        while n <= max_bytes:  # read to the cap + 1: a file that grew since fstat is caught too
            chunk = os.read(fd, max_bytes + 1 - n)
            if not chunk:
                break
            chunks.append(chunk)
            n += len(chunk)
        if n > max_bytes:
            raise FileProblem(f"is more than the {max_bytes} bytes allowed")
        return b"".join(chunks)
    except OSError as err:
        raise FileProblem(f"cannot be read ({err.strerror or err})") from None
    finally:
        os.close(fd)
