"""``montecarlo --scheduler``: the address checked and the scheduler reached, within a bounded time, before any work.

Without this a closed port cost distributed's 30 s connect retries and ended in an OSError traceback, a malformed
address in a ValueError traceback, and a listener that accepts but never answers hung for good (distributed
2026.11's handshake read has no time limit; its ``timeout`` does not cover it). Here: the address parsed
(``tcp://HOST:PORT``, HOST a name, an IPv4 address or ``[IPv6]``), a TCP connect within ``timeout_s`` (a refusal
is told at once), then distributed's handshake and an ``identity`` request answered within ``timeout_s`` (cut off
by asyncio.wait_for). Every failure is an InputError naming the address.
"""
from __future__ import annotations

import asyncio
import re
import socket

from ..validation import InputError

_ADDRESS = re.compile(r"^(?:tcp://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):(\d{1,5})$")


def parse_scheduler(address: str) -> tuple[str, int]:
    """(host, port) of ``tcp://HOST:PORT`` or ``HOST:PORT``; InputError otherwise."""
    m = _ADDRESS.match(str(address).strip())
    shown = repr(str(address)[:100])
    if not m:
        raise InputError("--scheduler", f"must be tcp://HOST:PORT (e.g. tcp://127.0.0.1:8786), got {shown}")
    host, port = m.group(1).strip("[]"), int(m.group(2))
    if not 1 <= port <= 65535:
        raise InputError("--scheduler", f"port must be in 1..65535, got {port} in {shown}")
    return host, port


def check_scheduler(address: str, timeout_s: float) -> str:
    """The normalised address ``tcp://HOST:PORT`` of a scheduler that answered; InputError naming it otherwise."""
    host, port = parse_scheduler(address)
    url = f"tcp://[{host}]:{port}" if ":" in host else f"tcp://{host}:{port}"
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            pass
    except socket.timeout:
        raise InputError("--scheduler", f"no connection to {url} within {timeout_s:g} s "
                         f"(--connect-timeout-s)") from None
    except OSError as err:  # refused, unknown host, unreachable network
        raise InputError("--scheduler", f"cannot connect to {url}: {err.strerror or err}") from None
    try:
        asyncio.run(asyncio.wait_for(_identity(url, timeout_s), timeout_s))
    except (asyncio.TimeoutError, TimeoutError):
        raise InputError("--scheduler", f"{url} accepted the connection but did not answer as a Dask scheduler "
                         f"within {timeout_s:g} s (--connect-timeout-s)") from None
    except (OSError, ValueError, TypeError, KeyError) as err:
        raise InputError("--scheduler", f"{url} did not answer as a Dask scheduler: {err}") from None
    return url


async def _identity(url: str, timeout_s: float) -> None:
    from distributed.comm import connect

    comm = await connect(url, timeout=timeout_s)
    try:
        await comm.write({"op": "identity", "reply": True})
        reply = await comm.read()
        if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
            raise ValueError(f"the identity reply is not a scheduler's ({str(reply)[:80]})")
    finally:
        comm.abort()
