"""Issue 10, item 6: the server's memory stays flat under repeated exports and private-mode churn.

Over the wire (a real run_dashboard.py subprocess, raw websocket clients): benchmarks/bench_memory.py's two
scenarios, asserting the bound instead of printing it. A memory bound is correctness (a server that keeps 1 GB
after 30 clicks goes down in a classroom), so it is a test; the baseline is the start of the same run.
On 4acdbe2: +974 MB after the export burst, +381 MB over 8 churn rounds.
"""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import bench_memory as bm  # noqa: E402

GROWTH_BOUND_MB = 50.0  # the "flat within 50 MB"


@pytest.mark.slow
def test_export_clicks_keep_memory_flat():
    res = bm.run_export(clicks=30)
    assert res["files_from_sequential"] == 30, res  # every click that waits gets its file
    assert res["files_from_burst"] >= 1, res  # a burst is answered (once: the file on its way answers the rest)
    assert res["growth_mb"] <= GROWTH_BOUND_MB, res
    assert not res["server_log_errors"], res


@pytest.mark.slow
def test_private_mode_churn_keeps_memory_flat():
    """Flat under churn: 8 rounds of 3 clients that come and go, each at speeds new to the run. The first round
    (the first sandboxes) and the rounds after it (the byte-bounded result caches filling, 48 MB at most) are each
    within the issue's 50 MB. The server imports numba (65 MB of LLVM) at start (dashboard/app.py): when the first
    viewer's notable speeds imported it, the first round cost +68 to +126 MB. On a82fbf9 (load 7): first round
    +11.5 MB, rounds 2-8 +22.6 MB, whole run +34.1 MB."""
    res = bm.run_churn(rounds=8, clients=3, moves=3)
    first_round_mb = res["samples_mb"][1][1] - res["samples_mb"][0][1]
    assert first_round_mb <= GROWTH_BOUND_MB, res
    assert res["growth_after_round_1_mb"] <= GROWTH_BOUND_MB, res
    assert not res["server_log_errors"], res
