"""The command line (``python -m mobilitylab COMMAND``, or ``mobilitylab COMMAND``).

Commands::

    analyze FILE [--json] [--only KEY,KEY] [--rtol X]   the report (``analyse`` works too)
    catalogue [--json]                                  the named mechanisms and their counts
    catalogue show NAME                                 one of them as a mechanism file (JSON)
    examples [NAME]                                     the shipped example files, or one of them
    draw FILE -o PICTURE                                a planar sketch, or a 3-D one (SVG, PNG, PDF)
    handout CHAPTER.ipynb... -o DIR [--all]             student and teacher notebooks of chapters

Bad input gets one line on standard error that names the joint and field, and
exit status 2; never a traceback.  ``analyze`` imports no plotting library.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import sys
from pathlib import Path
from typing import Sequence

from mobilitylab.analysis.report import ANALYSES, analyze, report
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.io import load
from mobilitylab.core.linalg import DEFAULT_RTOL


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, like our other errors
        self.print_usage(sys.stderr)
        self.exit(2, f"mobilitylab: error: {message}\n")


def _prog() -> str:
    return "mobilitylab" if Path(sys.argv[0]).name == "mobilitylab" else "python -m mobilitylab"


def build_parser(prog: str | None = None) -> argparse.ArgumentParser:
    """The argument parser of every command (``prog`` names the program in the usage line)."""
    parser = _Parser(prog=prog or _prog(),
                     description="Degree of freedom of a mechanism (Wittenburg, Kinematics, Ch. 4).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    # `analyse` is its own parser (not an alias) so that its usage line names what was typed
    for name in ("analyze", "analyse"):
        a = sub.add_parser(name, help="analyse a mechanism file (JSON or YAML)" if name == "analyze"
                           else "the same as analyze")
        a.add_argument("file", help="mechanism file")
        a.add_argument("--json", action="store_true", help="print one JSON object instead of a report")
        a.add_argument("--only", default=None,
                       help=f"comma-separated analyses to run, from: {', '.join(ANALYSES)}")
        a.add_argument("--rtol", type=float, default=DEFAULT_RTOL,
                       help=f"relative singular-value tolerance for ranks (default {DEFAULT_RTOL:g})")
    c = sub.add_parser("catalogue", help="list the named mechanisms with their counts, or `show NAME`")
    c.add_argument("action", nargs="?", choices=["show"], help="show: print one as a mechanism file")
    c.add_argument("name", nargs="?", help="the mechanism's name (with `show`)")
    c.add_argument("--json", action="store_true", help="the list as JSON")
    e = sub.add_parser("examples", help="list the shipped example files, or print one")
    e.add_argument("name", nargs="?", help="an example file name, e.g. planar_fourbar.json")
    d = sub.add_parser("draw", help="draw a mechanism file (planar: a sketch; otherwise 3-D)")
    d.add_argument("file", help="mechanism file")
    d.add_argument("-o", "--output", required=True, help="picture file (.svg, .png or .pdf)")
    d.add_argument("--3d", dest="three_d", action="store_true", help="draw a planar mechanism in 3-D too")
    h = sub.add_parser("handout", help="write chapters as student notebooks (and the teacher's answers)")
    h.add_argument("chapters", nargs="*", help="chapter notebooks, e.g. book/grubler.ipynb")
    h.add_argument("-o", "--output", required=True, help="folder for the notebooks")
    h.add_argument("--all", action="store_true", help="every chapter with exercises (from the chapters' folder)")
    h.add_argument("--book", default=None, help="with --all: the folder of the chapters (default: book/)")
    return parser


def _analyze(args: argparse.Namespace) -> int:
    if not (args.rtol > 0 and args.rtol < 1):
        raise MechanismError(f"--rtol must be between 0 and 1, got {args.rtol}")
    mechanism = load(args.file)
    only = None if args.only is None else [k.strip() for k in args.only.split(",") if k.strip()]
    result = analyze(mechanism, only=only, rtol=args.rtol)
    print(json.dumps(result, indent=1, ensure_ascii=False) if args.json else report(result))
    return 0


def _entry_name(name: str | None) -> str:
    from mobilitylab.mechanisms.catalogue import entries

    names = list(entries())
    if not name:
        raise MechanismError("catalogue show needs a NAME (see `catalogue` for the list)")
    if name in names:
        return name
    folded = {n.casefold(): n for n in names}
    if name.casefold() in folded:
        return folded[name.casefold()]
    close = difflib.get_close_matches(name, names, n=3, cutoff=0.5)
    hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else " (see `catalogue` for the list)"
    raise MechanismError(f"no mechanism named {name!r} in the catalogue{hint}")


def catalogue_rows() -> list[dict]:
    """One row per catalogue entry: name, motion, n, m and every count of :func:`~mobilitylab.analysis.report.analyze`.

    Examples
    --------
    >>> row = [r for r in catalogue_rows() if r["name"] == "planar four-bar"][0]
    >>> row["grubler"], row["finite"], row["F"].split(" (")[0]
    (1, 1, 'F = 1')
    """
    from mobilitylab.analysis.report import headline
    from mobilitylab.mechanisms.catalogue import build, entries

    rows = []
    for name in entries():
        r = analyze(build(name))
        rows.append({"name": name, "motion": r["motion"], "bodies": r["bodies"], "joints": r["joints"],
                     "grubler": r["grubler"], "generic": r["generic"], "instantaneous": r["instantaneous"],
                     "idle": r["idle"], "finite": r["finite"], "F": headline(r)})
    return rows


def _catalogue(args: argparse.Namespace) -> int:
    from mobilitylab.core.io import dumps
    from mobilitylab.mechanisms.catalogue import build

    if args.action == "show":
        print(dumps(build(_entry_name(args.name))))
        return 0
    if args.name:
        raise MechanismError(f"unknown catalogue action {args.name!r} (use `catalogue show NAME`)")
    rows = catalogue_rows()
    if args.json:
        print(json.dumps(rows, indent=1, ensure_ascii=False))
        return 0
    width = max(len(r["name"]) for r in rows)
    cols = ("grubler", "generic", "instantaneous", "idle", "finite")
    heads = ("Grübler", "generic", "rank", "idle", "finite")
    print(f"{'name':<{width}}  {'motion':<9} {'n':>3} {'m':>3}  " + " ".join(f"{h:>7}" for h in heads))
    for r in rows:
        vals = " ".join(f"{'-' if r[k] is None else r[k]:>7}" for k in cols)
        print(f"{r['name']:<{width}}  {r['motion']:<9} {r['bodies']:>3} {r['joints']:>3}  {vals}")
    print(f"\n{len(rows)} mechanisms; `{_prog()} catalogue show NAME > file.json` writes one as a mechanism file.")
    return 0


def _examples(args: argparse.Namespace) -> int:
    from mobilitylab.mechanisms import examples

    if args.name:
        sys.stdout.write(examples.read_text(args.name))
        return 0
    for name in examples.names() + examples.names(bad=True):
        print(f"{name:<32} {examples.path(name)}")
    print(f"\n`{_prog()} examples NAME > NAME` copies one here.")
    return 0


def _draw(args: argparse.Namespace) -> int:
    mechanism = load(args.file)
    from mobilitylab.viz.spatial import save_drawing  # matplotlib only for this command

    print(f"wrote {save_drawing(mechanism, args.output, three_d=args.three_d)}")
    return 0


def _handout(args: argparse.Namespace) -> int:
    from mobilitylab.notebook.handout import chapters_with_exercises, write_handouts

    chapters = [Path(c) for c in args.chapters]
    if args.all:
        chapters += chapters_with_exercises(Path(args.book) if args.book else Path("book"))
    if not chapters:
        raise MechanismError("handout needs chapter notebooks (or --all)")
    for student, teacher in write_handouts(chapters, Path(args.output)):
        print(f"wrote {student} (student) and {teacher} (teacher)")
    return 0


COMMANDS = {"analyze": _analyze, "analyse": _analyze, "catalogue": _catalogue, "examples": _examples,
            "draw": _draw, "handout": _handout}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (2 for bad input, with one line on stderr)."""
    args = build_parser().parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except MechanismError as err:
        print(f"mobilitylab: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `... | head`: the reader has gone, which is no error
        sys.stdout = open(os.devnull, "w")
        return 0
