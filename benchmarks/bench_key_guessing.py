#!/usr/bin/env python3
"""Guesses a second achievable against the presenter key over the wire, before vs after (issue 10 item 3).

    python benchmarks/bench_key_guessing.py                      # before = commit 4acdbe2, 15 s per attack
    python benchmarks/bench_key_guessing.py --before REV --seconds 30 --json out.json

Starts two servers on loopback in the same run: ``run_dashboard.py`` of the commit ``--before`` (extracted with
``git archive`` into a temporary directory, run with this venv) and of this tree, each with a long random key
from SPURDYN_PRESENTER_KEY (so no guess succeeds). Against each, two attackers for ``--seconds`` each:

* ``reconnect``: one address (127.0.0.1); on every lock-out it reconnects (the attack of the issue);
* ``addresses``: like ``reconnect`` but each new connection comes from another loopback address
  (127.0.0.2 … 127.0.0.250, Linux routes all of 127/8), the distributed guesser.

A guess counts when the server actually compared it: the key box was cleared (the Unlock callback ran) and the
panel says "wrong key"; a "try again in N s" / "locked" answer was not compared and does not count. Prints
guesses per second for each (server, attacker); the ratio before/after is the figure to read, the absolute
rates depend on the machine.
"""
from __future__ import annotations

import argparse
import asyncio
import json
import os
import secrets
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

KEY_LABEL, UNLOCK_LABEL = bench_load.KEY_LABEL, bench_load.UNLOCK_LABEL


class TreeServer(bench_load.Server):
    """bench_load.Server, but run_dashboard.py of another source tree."""

    def __init__(self, root: Path, *args, **kw):
        self._root = root
        saved = bench_load.ROOT
        bench_load.ROOT = root
        try:
            super().__init__(*args, **kw)
        finally:
            bench_load.ROOT = saved


def _role(c: vc.RawClient):
    for x in c.components.values():
        if x.type == "GuiMarkdownMessage" and ("Viewing" in x.text or "You have control" in x.text):
            return x
    return None


async def _attack(url: str, seconds: float, rotate: bool) -> dict:
    checked = refused = connections = 0
    ip_n = 1
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        ip = f"127.0.0.{ip_n}" if rotate else "127.0.0.1"
        ip_n = ip_n % 249 + 2 if rotate else 1
        c = await vc.RawClient(url, source_ip=ip).connect()
        connections += 1
        try:
            if not await vc.wait_until(lambda: c.has(KEY_LABEL) and _role(c) is not None, 30):
                continue
            box, unlock = c.find(KEY_LABEL), c.find(UNLOCK_LABEL)
            while time.monotonic() < deadline:
                n_md = len(c.markdown_updates)
                box.value = guess = secrets.token_hex(8)  # as a browser's own box shows it
                await c.set_value(box.uuid, guess)
                await c.click(unlock.uuid)
                if not await vc.wait_until(lambda: box.value == "", 10):
                    break  # no answer
                await vc.wait_until(lambda: len(c.markdown_updates) > n_md, 0.2)  # the panel's text, if it changed
                text = _role(c).text
                if "wrong key" in text:
                    checked += 1
                if "try again" in text or "locked" in text:
                    if "wrong key" not in text:
                        refused += 1
                    break  # locked: reconnect (from another address when rotating)
        finally:
            await c.close()
    return dict(checked=checked, refused_unchecked=refused, connections=connections,
                guesses_per_s=checked / seconds)


def measure(root: Path, seconds: float) -> dict:
    key = secrets.token_urlsafe(24)
    server = TreeServer(root, "--no-animation", "--mode", "shared", env={"SPURDYN_PRESENTER_KEY": key})
    loop = vc.Loop()
    try:
        out = {}
        for name, rotate in (("reconnect", False), ("addresses", True)):
            out[name] = loop.run(_attack(server.url, seconds, rotate), timeout=seconds + 120)
        out["key_in_log"] = key in server.log_text()
        return out
    finally:
        loop.close()
        server.stop()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--before", default="4acdbe2", help="git revision of the 'before' server (default 4acdbe2)")
    ap.add_argument("--seconds", type=float, default=15.0, help="length of each attack (default 15)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    res = {"seconds": args.seconds, "before_rev": args.before}
    with tempfile.TemporaryDirectory(prefix="spurdyn-before-") as tmp:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.before], check=True, capture_output=True)
        subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        os.symlink(ROOT / ".numba_cache", Path(tmp) / ".numba_cache")
        res["before"] = measure(Path(tmp), args.seconds)
    res["after"] = measure(ROOT, args.seconds)
    for who in ("before", "after"):
        for attack in ("reconnect", "addresses"):
            r = res[who][attack]
            print(f"{who:6s} {attack:9s} {r['guesses_per_s']:8.2f} guesses/s  ({r['checked']} compared, "
                  f"{r['refused_unchecked']} refused unchecked, {r['connections']} connections)")
    for attack in ("reconnect", "addresses"):
        b, a = res["before"][attack]["guesses_per_s"], res["after"][attack]["guesses_per_s"]
        print(f"ratio before/after ({attack}): {b / a:.0f}x" if a else f"ratio ({attack}): after = 0")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
