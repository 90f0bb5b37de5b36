"""Run fuzz cases in ONE child process (``python tests/fuzz_runner.py CASES.json OUT.jsonl``), each bounded.

Why a child: a fuzzed "huge" value may ask for gigabytes (e.g. 10^9 mesh positions); the child runs under an
address-space limit, so such a case fails inside it (MemoryError = a crash we count) instead of taking the shared
machine down, and one process avoids paying the import time per case.

A case is ``{"kind": "cli" | "dashboard" | "load_case", "argv": [...]} `` or ``{"kind": "load_case", "path": P,
"model": bool}``. Each result line: the case, ``outcome`` (rejected | accepted | crash | timeout), ``rc``, the
stderr text, and the traceback of an uncaught exception.
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import resource
import signal
import sys
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

CASE_TIME_LIMIT_S = int(os.environ.get("FUZZ_CASE_TIME_LIMIT_S", "30"))
MEMORY_LIMIT_BYTES = int(os.environ.get("FUZZ_MEMORY_LIMIT_GB", "6")) * 2**30


class CaseTimeout(BaseException):
    """Raised by SIGALRM (a BaseException so library code's `except Exception` cannot swallow it)."""


def _alarm(signum, frame):
    raise CaseTimeout()


def run_case(case: dict) -> dict:
    from solver.validation import InputError

    out, err = io.StringIO(), io.StringIO()
    res = {"case": case, "rc": None, "stderr": "", "traceback": "", "outcome": ""}
    signal.alarm(CASE_TIME_LIMIT_S)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            if case["kind"] == "cli":
                from solver.cli import main
                res["rc"] = main(case["argv"])
            elif case["kind"] == "dashboard":
                sys.path.insert(0, str(ROOT))
                import run_dashboard
                res["rc"] = run_dashboard.main(case["argv"])
            elif case["kind"] == "load_case":
                from solver.case_io import load_case
                c = load_case(case["path"])
                if case.get("model"):
                    c.to_model()
                res["rc"] = 0
    except SystemExit as exc:  # argparse errors exit 2 after printing usage + message
        res["rc"] = exc.code if isinstance(exc.code, int) else 1
    except InputError as exc:
        res["rc"] = 2
        err.write(f"InputError: {exc}\n")
    except CaseTimeout:
        res["outcome"] = "timeout"
    except BaseException:  # noqa: BLE001 - the point is to count every escape
        res["traceback"] = traceback.format_exc(limit=-6)
    finally:
        signal.alarm(0)
    res["stderr"] = err.getvalue()[:2000]  # the head: the message starts with the field name
    res["stdout_tail"] = out.getvalue()[-300:]
    if not res["outcome"]:
        if res["traceback"] or "Traceback" in res["stderr"]:
            res["outcome"] = "crash"
        elif res["rc"] == 0:
            res["outcome"] = "accepted"
        elif res["rc"] == 2:
            res["outcome"] = "rejected"
        else:
            res["outcome"] = "crash"  # any other exit code is not the documented contract
    return res


def main() -> int:
    cases = json.loads(Path(sys.argv[1]).read_text())
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT_BYTES, MEMORY_LIMIT_BYTES))
    signal.signal(signal.SIGALRM, _alarm)
    with open(sys.argv[2], "w", encoding="utf-8") as f:
        for case in cases:
            f.write(json.dumps(run_case(case)) + "\n")
            f.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
