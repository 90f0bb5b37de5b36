"""`python -m solver reproduce --out DIR`: the paper's results regenerated in one offline HTML report + JSON.

The report builder lives in the top-level package `reports/` (it uses plotly; solver/ stays free of it) and is
imported only when this command runs.
"""
from __future__ import annotations

import argparse

NAME = "reproduce"
HELP = "regenerate the paper's figures and tables into one offline HTML report with its JSON"
DESCRIPTION = (HELP + ": stiffness and omega_n, Fig. 4 (K-chart), Fig. 5 (error spectrum), Tables 3/4, Fig. 7, "
               "Fig. 8 with regimes and Lyapunov exponents, Figs. 9-10, ten error realisations, the Table 2 pair. "
               "Each figure beside the paper's statement and a computed sentence on the agreement.")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (report.html, report.json)")
    p.add_argument("--quick", action="store_true", help="coarse grids and few realisations (a smoke test, ~20 s)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _check_out_dir(out: str) -> None:
    """Before minutes of computing: --out is a folder (or can be made) where files can be written."""
    from pathlib import Path

    from ..validation import InputError
    from .outputs import check_output

    if not str(out).strip():
        raise InputError("--out", "must be a folder, got an empty string")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise InputError("--out", f"must be a folder, got a file: {str(out)[:200]}")
    check_output("--out", path / "report.json")


def run(args) -> int:
    from reports.compute import Settings
    from reports.paper import build_report

    _check_out_dir(args.out)
    settings = Settings.quick() if args.quick else Settings()
    out = build_report(args.out, settings=settings, progress=not args.no_progress)
    skipped = [k for k, v in out["results"].items() if isinstance(v, dict) and "skipped" in v]
    print(f"wrote {out['html']} and {out['json']} in {out['elapsed_s']:.0f} s"
          + (f"; not computed: {', '.join(skipped)}" if skipped else ""))
    return 0
