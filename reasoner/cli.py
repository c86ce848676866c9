"""The ``mirror`` command line.

Each part of the project contributes its subcommands through a module with a
``register(subparsers)`` function (listed in ``COMMAND_MODULES``); plugins contribute theirs
through the ``mirror.commands`` entry-point group the same way. A subcommand's handler takes the
parsed ``argparse.Namespace`` and returns an exit code: 0 ok, 1 a failed result, 2 bad input.
A ``MirrorError`` prints one message on stderr and exits 2; ``--verbose`` shows the traceback.
"""
from __future__ import annotations

import argparse
import importlib
import sys
import traceback
import warnings
from importlib import metadata

from .errors import MirrorError

# Modules of the reasoner that add subcommands. A module not yet built is absent and skipped.
COMMAND_MODULES = [
    "reasoner.cli_core",
    "reasoner.logic.cli",
    "reasoner.ccg.cli",
    "reasoner.ccg.learn_cli",
    "reasoner.macfg.cli",
    "reasoner.axioms.cli",
    "reasoner.repl",
    "reasoner.batch",
]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's default also exits 2; keep the message to one line
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)


def version() -> str:
    try:
        return metadata.version("mirror")
    except metadata.PackageNotFoundError:
        return "0+unknown"


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mirror", description="Understand manipulation actions, reason about them, plan and execute.")
    parser.add_argument("--version", action="version", version=f"mirror {version()}")
    parser.add_argument("--verbose", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and name.startswith(exc.name):
                continue  # that part of the project is not built: its commands are absent
            raise
        module.register(sub)
    for ep in sorted(metadata.entry_points(group="mirror.commands"), key=lambda e: e.name):
        try:
            ep.load()(sub)
        except Exception as exc:  # a broken plugin must not take the CLI down
            print(f"mirror: warning: plugin commands {ep.name!r} skipped: {exc}", file=sys.stderr)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    verbose = "--verbose" in argv
    warnings.formatwarning = lambda message, category, *a, **k: f"{message}\n"
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return 2
        return int(args.func(args) or 0)
    except MirrorError as exc:
        if verbose:
            traceback.print_exc()
        print(f"mirror: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mirror: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
