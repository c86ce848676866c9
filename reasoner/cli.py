"""The ``mirror`` command line.

Each part of the project contributes its subcommands through a module with a
``register(subparsers)`` function (listed in ``COMMAND_MODULES`` with the commands it adds);
plugins contribute theirs through the ``mirror.commands`` entry-point group the same way, the
entry point named after the command it adds. Registration is lazy: ``mirror COMMAND ...`` imports
only the module (or loads only the entry point) that adds COMMAND, so a reasoner command never
imports a plugin (torch, OpenCV); ``mirror --help``, no command or an unknown one build the whole
parser (an unknown command gets the nearest names suggested). A subcommand's handler takes the
parsed ``argparse.Namespace`` and returns an exit code: 0 ok, 1 a failed result, 2 bad input.
A ``MirrorError`` prints one message on stderr and exits 2; ``--verbose`` shows the traceback.
A run stopped by Ctrl-C (SIGINT) or SIGTERM/SIGHUP (``Stopped``) unwinds as Ctrl-C does (its
``finally`` blocks run: a worker process is stopped, what was found is printed), prints one
line ``mirror: stopped by SIGTERM (...)`` on stderr with what the command noted (``add_note``:
how far it got, what it printed) and exits 128 + the signal's number (130 for Ctrl-C).
Every warning the CLI prints, Python's while a command runs and its own, is one line
``mirror: warning: MESSAGE`` (``warning_line``).
"""
from __future__ import annotations

import argparse
import contextlib
import difflib
import importlib
import signal
import sys
import traceback
import warnings
from importlib import metadata

from .errors import MirrorError

# Modules of the reasoner that add subcommands, with the commands each adds (a test checks that
# this matches what their register() adds). A module not yet built is absent and skipped.
COMMAND_MODULES = {
    "reasoner.cli_core": ("plugins", "observe", "execute", "evaluate", "demo", "schema"),
    "reasoner.logic.cli": ("normalize", "type"),
    "reasoner.ccg.cli": ("parse",),
    "reasoner.ccg.learn_cli": ("learn",),
    "reasoner.macfg.cli": ("trees", "treebank", "grammar", "commands"),
    "reasoner.axioms.cli": ("deduce", "plan", "asp"),
    "reasoner.repl": ("repl",),
    "reasoner.batch": ("batch", "query"),
    "reasoner.instruct": ("instruct",),
}
COMMANDS = {command: module for module, commands in COMMAND_MODULES.items() for command in commands}
_TOP_OPTIONS = {"--version", "--verbose", "--quiet", "-h", "--help"}


class _Parser(argparse.ArgumentParser):
    _words: tuple[str, ...] = ()   # the arguments this parser was last given (for error())
    #: What a positional argument is called when it may start with '-' (``"TERM"``, set by
    #: ``logic.cli.dash_hint``): a usage error about a missing one, or an option no parser knows
    #: (``-p(x)``), says it goes after '--'.
    dash_hint: str | None = None

    def parse_known_args(self, args=None, namespace=None):
        self._words = tuple(sys.argv[1:] if args is None else args)
        return super().parse_known_args(args, namespace)

    def parse_args(self, args=None, namespace=None):
        """As argparse's, but arguments no parser took are refused by the subcommand they were
        given to (its usage; a misspelt option named, with the nearest of its options), and a
        misspelt top-level option before the command (``mirror --vrebose parse ...``) by this
        parser, before the subcommand reports what it then lacks."""
        words = tuple(sys.argv[1:] if args is None else args)
        if any(isinstance(a, argparse._SubParsersAction) for a in self._actions):
            ahead = []
            for word in words:              # the top-level options: every word before the command
                if not word.startswith("-") or word == "--":
                    break
                ahead.append(word)
            unknown = self._unknown_option(ahead)
            if unknown:
                self.error(unknown)
        args, extras = self.parse_known_args(words, namespace)
        if extras:
            target = self._subparser(getattr(args, "command", None)) or self
            unknown = target._unknown_option(extras)
            target.error(unknown or f"unrecognised arguments: {' '.join(extras)}")
        return args

    def _subparser(self, command):
        for action in self._actions:
            if isinstance(action, argparse._SubParsersAction):
                return action.choices.get(command)
        return None

    def _unknown_option(self, words) -> str | None:
        """``unrecognised option '--jsn' (did you mean --json?)`` for the first of ``words`` that
        is an option this parser does not know (not even as an abbreviation), or None."""
        for word in words:
            if word == "--":
                return None
            name = word.split("=", 1)[0]
            if not name.startswith("-") or name == "-" or name[1:].replace(".", "", 1).isdigit():
                continue
            known = list(self._option_string_actions)
            if name in known or (name.startswith("--") and any(k.startswith(name) for k in known)):
                continue
            close = difflib.get_close_matches(name, [k for k in known if k.startswith("--")] or known,
                                              n=1, cutoff=0.6)
            return f"unrecognised option {name!r}" + (f" (did you mean {close[0]}?)" if close else "")
        return None

    def error(self, message):  # argparse's default also exits 2; keep the message to one line
        if message.startswith("the following arguments are required"):
            # a misspelt option (--lexicn) leaves its option missing: name the misspelling
            message = self._unknown_option(self._words) or message
        if self.dash_hint and ("required" in message or (message.startswith("unrecognised option '-")
                                                         and "did you mean" not in message)):
            message += f" (a {self.dash_hint} starting with '-' goes after '--': {self.prog} -- '-p(x)')"
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)

    def _check_value(self, action, value):
        if isinstance(action, argparse._SubParsersAction) and value not in action.choices:
            close = did_you_mean(value, action.choices)
            hint = f"; {close}" if close else f" (known: {', '.join(sorted(action.choices))})"
            raise argparse.ArgumentError(action, f"unknown command {value!r}{hint}")
        super()._check_value(action, value)


def did_you_mean(name: str, known, n: int = 3) -> str:
    """``did you mean 'x'?`` (``'x' or 'y'`` when several are as close) for the names of
    ``known`` close to a misspelt ``name``, or an empty string: the one wording of the CLI's
    suggestions (commands, plugins, scenes), the caller placing it in its message."""
    close = difflib.get_close_matches(name, sorted(set(known)), n=n, cutoff=0.6)
    return f"did you mean {' or '.join(repr(c) for c in close)}?" if close else ""


def version() -> str:
    try:
        return metadata.version("mirror")
    except metadata.PackageNotFoundError:
        return "0+unknown"


def command_of(argv: list[str]) -> str | None:
    """The subcommand named by ``argv`` (the first word that is not a top-level option)."""
    for word in argv:
        if word == "--":
            return None
        if word not in _TOP_OPTIONS:
            return None if word.startswith("-") else word
    return None


def _add_module(sub, name: str) -> None:
    try:
        module = importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name is not None and name.startswith(exc.name):
            return  # that part of the project is not built: its commands are absent
        raise
    module.register(sub)


WARNING_PREFIX = "mirror: warning: "


def warning_line(message) -> str:
    """A warning as the CLI prints it: one ``mirror: warning: `` prefix (a message that already
    starts with it, or with ``mirror: ``, is not prefixed twice), ending in a newline."""
    text = str(message).rstrip("\n")
    for own in (WARNING_PREFIX, "mirror: "):
        if text.startswith(own):
            text = text[len(own):]
            break
    return f"{WARNING_PREFIX}{text}\n"


def _format_warning(message, category, filename, lineno, line=None) -> str:
    return warning_line(message)


@contextlib.contextmanager
def _cli_warnings():
    """While a command runs, Python warnings are printed as ``warning_line`` says (one line, no
    category or source line); Python's own format is put back afterwards."""
    previous = warnings.formatwarning
    warnings.formatwarning = _format_warning
    try:
        yield
    finally:
        warnings.formatwarning = previous


def _add_plugin_commands(sub, ep) -> None:
    try:
        ep.load()(sub)
    except Exception as exc:  # noqa: BLE001 (a broken plugin must not take the CLI down)
        sys.stderr.write(warning_line(f"plugin commands {ep.name!r} skipped: {exc}"))


def _plugin_commands() -> list:
    return sorted(metadata.entry_points(group="mirror.commands"), key=lambda e: e.name)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``mirror`` parser: with ``command``, only the module or plugin entry point that adds it
    is registered (fast start); without (or for a command nobody adds), every command."""
    parser = _Parser(prog="mirror", description="Understand manipulation actions, reason about them, plan and execute.")
    parser.add_argument("--version", action="version", version=f"mirror {version()}")
    parser.add_argument("--verbose", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    plugin_commands = None   # the mirror.commands entry points, read only when needed (~10 ms)
    if command is not None:
        if command in COMMANDS:
            _add_module(sub, COMMANDS[command])
        else:
            plugin_commands = _plugin_commands()
            named = [ep for ep in plugin_commands if ep.name == command]
            if named:
                _add_plugin_commands(sub, named[0])
        if command in sub.choices:
            return parser
        if sub.choices:  # the module or entry point did not add its command: build everything
            return build_parser()
    for name in COMMAND_MODULES:
        _add_module(sub, name)
    for ep in plugin_commands if plugin_commands is not None else _plugin_commands():
        _add_plugin_commands(sub, ep)
    return parser


class Stopped(KeyboardInterrupt):
    """The run was stopped by the signal ``signum`` (SIGTERM, SIGHUP; Ctrl-C is Python's own
    KeyboardInterrupt): raised in the main thread by the handler ``main`` installs. A
    KeyboardInterrupt, so whatever cleans up after Ctrl-C cleans up after it; what Ctrl-C only
    interrupts (the REPL's current command) lets it through."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = int(signum)


def _raise_stopped(signum, frame):
    raise Stopped(signum)


@contextlib.contextmanager
def _stop_on_signals():
    """While a command runs, SIGTERM and SIGHUP raise ``Stopped`` (the previous handlers are put
    back afterwards; outside the main thread nothing is installed)."""
    previous = {}
    try:
        for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", signal.SIGTERM)):
            previous[sig] = signal.signal(sig, _raise_stopped)
    except ValueError:      # not the main thread: signals are the caller's business
        pass
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def stopped_line(exc: KeyboardInterrupt) -> str:
    """``mirror: stopped by SIGTERM (lab: 175 of 795 frames read; ...)``: the signal and the notes
    the command added on the way out."""
    signum = getattr(exc, "signum", signal.SIGINT)
    notes = "; ".join(getattr(exc, "__notes__", ()))
    return f"mirror: stopped by {signal.Signals(signum).name}" + (f" ({notes})" if notes else "")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    verbose = "--verbose" in argv
    with _cli_warnings(), _stop_on_signals():
        return _run(argv, verbose)


def _run(argv: list[str], verbose: bool) -> int:
    try:
        parser = build_parser(command_of(argv))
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
    except KeyboardInterrupt as exc:     # Ctrl-C, or a signal (Stopped): 128 + its number
        with contextlib.suppress(OSError, ValueError):
            sys.stdout.flush()            # what was printed goes out before the last line
        print(stopped_line(exc), file=sys.stderr)
        return 128 + getattr(exc, "signum", signal.SIGINT)
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
