"""Command line: ``python -m mobilitylab analyze FILE [--json] [--only KEY,KEY] [--rtol X]``.

Bad input gets one line on standard error that names the joint and field, and
exit status 2; never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from mobilitylab.analysis.report import ANALYSES, analyze, report
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.io import load
from mobilitylab.core.linalg import DEFAULT_RTOL


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, like our other errors
        self.print_usage(sys.stderr)
        self.exit(2, f"mobilitylab: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m mobilitylab",
                     description="Degree of freedom of a mechanism (Wittenburg, Kinematics, Ch. 4).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    a = sub.add_parser("analyze", help="analyse a mechanism file (JSON or YAML)")
    a.add_argument("file", help="mechanism file")
    a.add_argument("--json", action="store_true", help="print one JSON object instead of a report")
    a.add_argument("--only", default=None,
                   help=f"comma-separated analyses to run, from: {', '.join(ANALYSES)}")
    a.add_argument("--rtol", type=float, default=DEFAULT_RTOL,
                   help=f"relative singular-value tolerance for ranks (default {DEFAULT_RTOL:g})")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if not (args.rtol > 0 and args.rtol < 1):
            raise MechanismError(f"--rtol must be between 0 and 1, got {args.rtol}")
        mechanism = load(args.file)
        only = None if args.only is None else [k.strip() for k in args.only.split(",") if k.strip()]
        result = analyze(mechanism, only=only, rtol=args.rtol)
    except MechanismError as err:
        print(f"mobilitylab: error: {err}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result, indent=1, ensure_ascii=False))
    else:
        print(report(result))
    return 0
