"""Core subcommands: ``plugins``, ``observe``, ``execute``, ``evaluate``, ``schema``."""
from __future__ import annotations

import argparse
import ast
import importlib
import importlib.util
import inspect
import json
import re
import shutil
import sys
import textwrap
import warnings
from importlib import metadata
from pathlib import Path

from . import plugins as registry
from .errors import MirrorError, PluginError, ValidationError
from .fileio import is_terminal, read_text
from .observations import Consequence, Plan, Triplet, VisualSentence, json_schemas


def _options(pairs: list[str] | None) -> dict:
    """``--option key=value`` pairs (values parsed as JSON when they are JSON)."""
    out = {}
    for pair in pairs or []:
        if "=" not in pair:
            raise ValidationError(f"--option expects key=value, got {pair!r}")
        key, value = pair.split("=", 1)
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def cmd_plugins(args) -> int:
    with warnings.catch_warnings():  # the table itself says what was skipped and why
        warnings.simplefilter("ignore", RuntimeWarning)
        infos = registry.list_plugins(load=args.check)
    if args.json:
        print(json.dumps([{"name": i.name, "kind": i.kind, "version": i.version, "status": i.status,
                           "origin": i.origin, "reason": i.reason} for i in infos], indent=2))
        return 0
    rows = [("NAME", "KIND", "VERSION", "STATUS", "REASON")] + [
        (i.name, i.kind, i.version, i.status, i.reason) for i in infos]
    widths = [max(len(r[c]) for r in rows) for c in range(4)]
    for r in rows:
        print("  ".join(r[c].ljust(widths[c]) for c in range(4)) + ("  " + r[4] if r[4] else ""))
    return 0


# ---- mirror observe --help: the installed perception plugins, and one plugin's own help ----

def _plain(text: str) -> str:
    """A docstring's reST literals (````x````) as plain text."""
    return re.sub(r"``([^`]*)``", r"\1", text)


def _first_sentence(doc: str | None) -> str:
    """The first sentence of a docstring's first paragraph, on one line."""
    if not doc:
        return ""
    paragraph = re.sub(r"\s+", " ", _plain(inspect.cleandoc(doc)).split("\n\n", 1)[0]).strip()
    end = re.search(r"[.!?](\s|$)", paragraph)
    return paragraph[:end.start() + 1] if end else paragraph


def _one_line(text: str, width: int) -> str:
    """``text`` cut at a word to at most ``width`` characters (an ellipsis says it was cut)."""
    if len(text) <= width:
        return text
    cut = text[:width - 1].rsplit(" ", 1)[0].rstrip(",;:(")
    return cut + "…"


def _module_source(module: str) -> Path:
    """The source file of ``module``, found without importing it or its packages (only the
    top-level name is looked up, which imports nothing)."""
    parts = module.split(".")
    try:
        spec = importlib.util.find_spec(parts[0])
    except (ImportError, ValueError) as exc:
        raise PluginError(f"module {parts[0]!r} cannot be looked up: {exc}") from None
    if spec is None:
        raise PluginError(f"module {parts[0]!r} is not installed")
    if len(parts) == 1:
        if not spec.origin or not spec.origin.endswith(".py"):
            raise PluginError(f"module {module!r} has no Python source")
        return Path(spec.origin)
    folders = [Path(f) for f in (spec.submodule_search_locations or ())]
    for i, part in enumerate(parts[1:], start=2):
        last = i == len(parts)
        found = None
        for folder in folders:
            if last and (folder / f"{part}.py").is_file():
                return folder / f"{part}.py"
            if (folder / part / "__init__.py").is_file() or (not last and (folder / part).is_dir()):
                found = folder / part
                break
        if found is None:
            raise PluginError(f"module {'.'.join(parts[:i])!r} is not installed")
        if last:
            return found / "__init__.py"
        folders = [found]
    raise AssertionError("unreachable")  # pragma: no cover (the loop returns or raises)


def _source_summary(value: str) -> str:
    """The first sentence of the docstring of entry point ``value`` (``module:Class``), read from
    the source with ``ast`` (the plugin is not imported: torch, OpenCV); the module's docstring
    when the class has none or is not a class defined in the module."""
    module, _, attr = value.partition(":")
    attr = attr.split("[", 1)[0].strip()
    path = _module_source(module.strip())
    try:
        tree = ast.parse(read_text(path), filename=str(path))
    except SyntaxError as exc:
        raise PluginError(f"{path}:{exc.lineno}: syntax error: {exc.msg}") from None
    classes = [n for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef)) and n.name == attr]
    return _first_sentence(ast.get_docstring(classes[-1]) if classes else None) \
        or _first_sentence(ast.get_docstring(tree)) or "(no description)"


def _perception_infos() -> list:
    with warnings.catch_warnings():  # duplicates and skipped plugins are said in the listing itself
        warnings.simplefilter("ignore", RuntimeWarning)
        return [i for i in registry.list_plugins() if i.kind == "perception"]


def plugins_listing(width: int | None = None) -> str:
    """The installed perception plugins, one line each: name and the first sentence of its
    description, read from the entry points and the plugins' sources without importing them; a
    plugin skipped (a duplicate) or whose source cannot be read says so and why."""
    width = width or max(60, shutil.get_terminal_size().columns - 2)
    infos = _perception_infos()
    if not infos:
        return "installed perception plugins: none (entry-point group mirror.perception)\n"
    column = max(len(i.name) for i in infos) + 2
    lines = ["installed perception plugins (entry-point group mirror.perception):"]
    for info in infos:
        if info.status == "skipped":   # the reason in full: it is what the line is for
            lines.append(f"  {info.name.ljust(column)}skipped ({info.origin}): {info.reason}")
            continue
        if info.cls is not None:   # already loaded (or added with register())
            text = _first_sentence(info.cls.__doc__) or _first_sentence(
                getattr(sys.modules.get(info.cls.__module__), "__doc__", None)) or "(no description)"
        else:
            try:
                text = _source_summary(info.origin.split(":", 1)[1])
            except MirrorError as exc:
                lines.append(f"  {info.name.ljust(column)}description could not be read: {exc}")
                continue
        lines.append(_one_line(f"  {info.name.ljust(column)}{text}", width))
    lines += textwrap.wrap("Descriptions are read from the plugins' sources, nothing is imported: "
                           "'mirror observe PLUGIN --help' loads that plugin and shows its description "
                           "and options; 'mirror plugins --check' says whether each one loads.", width)
    return "\n".join(lines) + "\n"


def _indent(text: str) -> str:
    return "\n".join(("  " + line).rstrip() for line in text.splitlines())


def plugin_help(name: str) -> str:
    """The help of perception plugin ``name``, which is imported: its description (the class's
    docstring, else its module's), its ``observe()`` docstring and the option keys ``observe()``
    declares as keyword parameters. A plugin that cannot be loaded gives one line saying why; an
    unknown name is a ``PluginError``."""
    infos = _perception_infos()
    usable = [i for i in infos if i.name == name and i.status != "skipped"]
    if not usable:
        known = sorted({i.name for i in infos if i.status != "skipped"})
        raise PluginError(f"no perception plugin named {name!r}; available: {', '.join(known) or 'none'}")
    origin = usable[0].origin
    try:
        with warnings.catch_warnings():   # the reason is said below, once
            warnings.simplefilter("ignore", RuntimeWarning)
            plugin = registry.get_perception(name)
    except PluginError as exc:
        skipped = [i for i in _perception_infos() if i.name == name and i.status == "skipped"
                   and i.origin == origin]
        reason = skipped[-1].reason if skipped else str(exc)
        return f"perception plugin {name!r} ({origin}) could not be loaded: {reason}\n"
    cls = type(plugin)
    version = usable[0].version
    head = f"perception plugin {name!r} ({origin}" + (f", version {version}" if version not in ("-", "?") else "") + "):"
    parts = [head]
    doc = inspect.getdoc(cls) if cls.__doc__ else getattr(sys.modules.get(cls.__module__), "__doc__", None)
    parts.append(_indent(_plain(inspect.cleandoc(doc))) if doc else "  (no description)")
    observe = getattr(cls, "observe", None)
    if observe is not None and observe.__doc__:
        parts.append("  observe(source, ...): " + _indent(_plain(inspect.cleandoc(observe.__doc__))).lstrip())
    try:
        params = list(inspect.signature(observe).parameters.values())[2:]   # self, source
    except (TypeError, ValueError):
        params = []
    keys = [p.name + ("" if p.default is inspect.Parameter.empty else f"={p.default!r}")
            for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    if keys:
        parts.append(f"  option keys declared by observe() (give them as -o KEY=VALUE): {', '.join(keys)}")
    return "\n".join(parts) + "\n"


class _ObserveHelp(argparse.Action):
    """``-h/--help`` of ``mirror observe``: the usage and, after a plugin name (``mirror observe
    PLUGIN --help``), that plugin's help, else the list of installed plugins."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        name = getattr(namespace, "plugin", None)
        extra = plugin_help(name) if name else plugins_listing()   # an unknown name raises: exit 2
        sys.stdout.write(parser.format_help() + "\n" + extra)
        sys.stdout.flush()
        parser.exit()


def cmd_observe(args) -> int:
    """Observations as JSONL. With ``--stream``, or when stdout is a terminal, each line is
    printed as soon as the plugin yields it (on a terminal the plugin's progress line on stderr
    is cleared first, so the two do not mix); otherwise only a complete stream is printed, or,
    when the run is stopped (Ctrl-C, SIGTERM: ``cli.Stopped``), what was found until then."""
    plugin = registry.get_perception(args.plugin)
    options = _options(args.option)
    stream = args.stream or is_terminal(sys.stdout)
    clear = stream and is_terminal(sys.stderr)
    lines = []   # held back until the stream is complete (when not streaming)
    count = 0
    found = None   # the plugin's generator (a stop is thrown into it: _stop_plugin)
    try:
        found = plugin.observe(args.source, **options)
        for obs in found:
            if not isinstance(obs, (Triplet, VisualSentence, Consequence)):
                raise _NotAnObservation(obs, count + 1)
            if stream:  # each observation as soon as the plugin yields it
                if clear:
                    sys.stderr.write("\r\x1b[K")
                    sys.stderr.flush()
                sys.stdout.write(obs.model_dump_json() + "\n")
                sys.stdout.flush()
            else:
                lines.append(obs.model_dump_json())
            count += 1   # observations serialised (a malformed one raises above)
    except KeyboardInterrupt as exc:
        exc = _stop_plugin(found, exc)
        sys.stdout.write("".join(line + "\n" for line in lines))
        sys.stdout.flush()
        exc.add_note(f"{count} observation(s) found so far printed" if count else "nothing found so far")
        raise exc from None
    except MirrorError:
        if stream and count:
            sys.stderr.write(f"mirror observe: {count} observations were printed before the error\n")
        raise
    except Exception as exc:  # a plugin's own crash: report it, keep what came before
        if lines and args.partial:
            sys.stdout.write("".join(line + "\n" for line in lines))
        what = str(exc) if isinstance(exc, _NotAnObservation) else f"{type(exc).__name__}: {exc}"
        raise PluginError(f"perception plugin {args.plugin!r} failed after {count} observations: {what}") from exc
    sys.stdout.write("".join(line + "\n" for line in lines))  # only a complete stream is printed
    return 0


class _NotAnObservation(Exception):
    """A perception plugin yielded something that is no observation value (a dict, a number)."""

    def __init__(self, value, index: int):
        super().__init__(f"it yielded a {type(value).__name__} (observation {index}), not an observation: a "
                         "perception plugin yields Triplet, VisualSentence or Consequence values (mirror schema "
                         "Triplet; reasoner.observations)")


def _stop_plugin(found, exc: KeyboardInterrupt) -> KeyboardInterrupt:
    """A stop (``exc``) that came while the plugin's generator ``found`` waited at a ``yield``
    (this loop was printing) is thrown into it, so it cleans up and notes how far it got as it
    does when the stop comes inside it; the exception it ends with is returned."""
    if getattr(found, "gi_frame", None) is None or getattr(found, "gi_running", False):
        return exc           # the stop came inside the plugin (it has unwound), or it is no generator
    try:
        found.throw(exc)
    except KeyboardInterrupt as raised:
        return raised
    except Exception:        # noqa: BLE001 — a plugin failing as it stops: the stop is what is said
        return exc
    found.close()            # it yielded again: it is closed
    return exc


def cmd_execute(args) -> int:
    from .streams import read_plan
    executors = registry.registry.names("executor")
    if args.plan is None and args.commands is None and args.executor not in executors \
            and Path(args.executor).exists():
        raise ValidationError(f"{args.executor!r} is a file, not an executor: name the executor first, "
                              f"mirror execute EXECUTOR {args.executor} (executors: {', '.join(executors)})")
    if (args.plan is None) == (args.commands is None):
        raise ValidationError("give a plan file or --commands \"Cmd(...); Cmd(...)\" (exactly one)")
    plan = read_plan(args.plan) if args.plan else Plan.parse(args.commands, source="observed")
    executor = registry.get_executor(args.executor)
    options = _options(args.option)
    for key in ("scene", "out"):
        if getattr(args, key, None):
            options[key] = getattr(args, key)
    if args.json and args.executor == "log":
        options.setdefault("stream", sys.stderr)
    shown = CommandLines(args.executor, len(plan.commands), sys.stderr if args.json else sys.stdout,
                         quiet=getattr(args, "quiet", False))
    options.update(shown.options(executor))
    try:
        report = executor.execute(plan, **options)
    except MirrorError:
        raise
    except Exception as exc:
        raise PluginError(f"executor {args.executor!r} crashed: {type(exc).__name__}: {exc}") from exc
    if args.json:
        print(json.dumps(report.to_json(), indent=2))
    else:
        for c in report.commands[shown.printed:]:   # those not printed as they ended
            print(result_line(c))
        print(_summary(report))
    return 0 if report.success else 1


def result_line(c) -> str:
    """A command's line in ``mirror execute``'s output: ``ok   Cut(Knife, Tofu)  1.234s`` or
    ``FAIL ...  (reason)``."""
    mark = "ok  " if c.success else "FAIL"
    extra = f"  ({c.reason})" if c.reason else ""
    return f"{mark} {c.command}  {c.duration_s:.3f}s{extra}"


class CommandLines:
    """What ``mirror execute`` and ``mirror instruct --execute`` say while a plan runs on an
    executor whose ``execute()`` takes ``progress`` (the baxter executor: seconds per command):
    a line on stderr as each command starts (``baxter: command 2/3: Cut(Knife, Tofu) ...``, not
    with ``--quiet``) and its ``result_line`` on ``results`` as it ends, both flushed at once, also
    when piped (``printed`` counts those). The log executor prints its own lines."""

    def __init__(self, executor: str, total: int, results, quiet: bool = False):
        self.executor, self.total, self.results, self.quiet = executor, total, results, quiet
        self.printed = 0

    def options(self, plugin) -> dict:
        """``{"progress": self}`` for an executor whose ``execute()`` takes it, else nothing."""
        try:
            takes = "progress" in inspect.signature(plugin.execute).parameters
        except (TypeError, ValueError):
            takes = False
        return {"progress": self} if takes else {}

    def __call__(self, index: int, command: str, result) -> None:
        if result is None:
            if not self.quiet:
                sys.stderr.write(f"{self.executor}: command {index + 1}/{self.total}: {command} ...\n")
                sys.stderr.flush()
            return
        if self.results is sys.stdout or not self.quiet:
            self.results.write(result_line(result) + "\n")
            self.results.flush()
        self.printed = index + 1


def _summary(report) -> str:
    """The last line of ``mirror execute``: "success: 8/8 commands done" or "failed: 2 of 8
    commands failed (6 done)"."""
    total, done = len(report.commands), sum(c.success for c in report.commands)
    if report.success:
        return f"success: {done}/{total} commands done"
    return f"failed: {total - done} of {total} commands failed ({done} done)"


def cmd_evaluate(args) -> int:
    """``mirror evaluate NAME ...`` → an evaluator plugin named NAME, else the lexicon evaluator."""
    argv = list(args.rest)
    if not argv:
        raise ValidationError("usage: mirror evaluate LEXICON TEST.jsonl [--json] [--all] [--no-generalize] "
                              "| mirror evaluate <evaluator> ARGS...")
    evaluators = {ep.name: ep for ep in metadata.entry_points(group="mirror.evaluators")}
    if argv[0] in evaluators:
        try:
            func = evaluators[argv[0]].load()
        except Exception as exc:
            raise PluginError(f"evaluator {argv[0]!r} failed to import: {exc}") from exc
        return int(func(argv[1:]) or 0)
    try:
        module = importlib.import_module("reasoner.ccg.evaluation")
    except ModuleNotFoundError:
        raise PluginError("the lexicon evaluator is not built yet; known evaluators: "
                          + (", ".join(sorted(evaluators)) or "none")) from None
    return int(module.main(argv) or 0)


def cmd_schema(args) -> int:
    schemas = json_schemas()
    if args.name:
        if args.name not in schemas:
            raise ValidationError(f"no schema {args.name!r}; known: {', '.join(sorted(schemas))}")
        print(json.dumps(schemas[args.name], indent=2))
    else:
        print(json.dumps(schemas, indent=2))
    return 0


def register(sub) -> None:
    p = sub.add_parser("plugins", help="list perception and executor plugins with their status",
                       description="List the plugins of the entry-point groups mirror.perception and "
                                   "mirror.executors from their metadata, without importing them (status "
                                   "'available'); --check imports and checks each one (status 'loaded', "
                                   "or 'skipped' with the reason).")
    p.add_argument("--json", action="store_true",
                   help="a JSON list, one object per plugin: name, kind, version, status, origin (its entry "
                        "point), reason (why skipped)")
    p.add_argument("--check", action="store_true",
                   help="import every plugin and check its protocol and api_version (slow: torch, OpenCV)")
    p.set_defaults(func=cmd_plugins)

    p = sub.add_parser("observe", help="run a perception plugin on a source; prints observations as JSONL",
                       description="Run the perception plugin PLUGIN on SOURCE and print its observations "
                                   "(Triplet, VisualSentence, Consequence) as JSON lines.",
                       add_help=False)
    p.add_argument("-h", "--help", action=_ObserveHelp,
                   help="show this help and the installed plugins; after PLUGIN: that plugin's "
                        "description and options")
    p.add_argument("plugin", metavar="PLUGIN",
                   help="a perception plugin (entry-point group mirror.perception; listed below)")
    p.add_argument("source", metavar="SOURCE",
                   help="what the plugin reads: a video, an image folder, an observation file "
                        "(mirror observe PLUGIN --help says which)")
    p.add_argument("--option", "-o", action="append", metavar="KEY=VALUE", help="plugin option (repeatable)")
    p.add_argument("--partial", action="store_true", help="on a plugin crash, still print what came before")
    p.add_argument("--stream", action="store_true",
                   help="print each observation as soon as it is found, also when piped (on a terminal this "
                        "is the default; piped, only a complete stream is printed unless --stream; "
                        "lines printed before an error stay printed)")
    p.set_defaults(func=cmd_observe)

    p = sub.add_parser("execute", help="run a plan on an executor (exit 0 all done, 1 a command failed)",
                       description="Run a plan (a file, or --commands) on an executor plugin (entry-point group "
                                   "mirror.executors: 'log' records the commands, 'baxter' performs them on a "
                                   "simulated Baxter) and print one line per command as it ends (ok or FAIL, "
                                   "its duration, why it failed) and a summary. An executor that takes seconds "
                                   "per command (baxter) also says on stderr each command as it starts. Exit 0 "
                                   "when every command was done, 1 when one failed, 2 for bad input.")
    p.add_argument("executor", metavar="EXECUTOR",
                   help="the executor plugin: log, baxter, ... ('mirror plugins' lists them)")
    p.add_argument("plan", nargs="?", help="plan file (JSON {'commands': [...]}, e.g. mirror plan --json's output, "
                                           "or one command per line)")
    p.add_argument("--commands", help="commands separated by ';' instead of a plan file")
    p.add_argument("--scene", help="scene file (executors that model one)")
    p.add_argument("--out", help="output folder or log file")
    p.add_argument("--option", "-o", action="append", metavar="KEY=VALUE",
                   help="executor option (repeatable; e.g. baxter: speed=0.8, stop_on_failure=true; "
                        "an unknown key is refused with the list of known ones)")
    p.add_argument("--json", action="store_true",
                   help="the execution report as JSON on stdout (per command: success, duration, reason; "
                        "the executor's details) instead of the lines; those go to stderr")
    p.set_defaults(func=cmd_execute)

    p = sub.add_parser(
        "evaluate", help="evaluate a lexicon on test data, or run a named evaluator",
        usage="%(prog)s LEXICON TEST.jsonl [--json] [--all] [--no-generalize]\n"
              "       %(prog)s EVALUATOR [ARGS...]",
        description="With a lexicon: parse every example of TEST.jsonl (training lines or test "
                    "chains) and compare the best meaning with the annotation (exact match by "
                    "α-equivalence, logical equivalence by sympy); words with no entry are "
                    "generalised as the lexicon's 'generalize' directive says (written by "
                    "'mirror learn'). Exit 0 when every example parsed, 1 otherwise. With the "
                    "name of an evaluator plugin (entry-point group mirror.evaluators) first, "
                    "the remaining arguments go to that evaluator.",
        epilog="Lexicon evaluator arguments: LEXICON (a .ccg or NLTK lexicon file), TEST.jsonl "
               "(annotated examples), --json (machine output: summary and outcomes), --all (list "
               "every example, not only errors and generalisations), --no-generalize (ignore the "
               "lexicon's 'generalize' directive: an unknown word fails its example). "
               "'mirror evaluate LEXICON TEST.jsonl --help' prints the evaluator's own help.")
    p.add_argument("rest", nargs=argparse.REMAINDER, metavar="ARGS",
                   help="LEXICON TEST.jsonl [options], or EVALUATOR [ARGS...] (see below)")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("demo", help="the end-to-end demo: video → trees → meanings → plan → robot (writes a report)",
                       description="From nothing to a robot imitating a goal: generate a kitchen video, perceive "
                                   "it (lab and consequences plugins), parse the triplets into trees and "
                                   "meanings, deduce the final state, plan the goal for the robot with other "
                                   "objects and run it on the simulated Baxter; writes OUT/index.html (offline) "
                                   "with every stage (what make demo runs).")
    p.add_argument("--out", default="demo-out", metavar="DIR",
                   help="folder for the report, the video and the overlays (default demo-out)")
    p.add_argument("--seed", type=int, default=3,
                   help="seed of the generated kitchen video (default 3): another seed, another scene")
    p.set_defaults(func=lambda a: __import__("reasoner.demo", fromlist=["main"]).main(
        ["--out", a.out, "--seed", str(a.seed)] + (["--quiet"] if a.quiet else [])))

    p = sub.add_parser("schema", help="print the JSON Schemas of the data model",
                       description="Print the JSON Schema of one value of the data model (reasoner/observations.py), "
                                   "or of all of them as one JSON object keyed by name (docs/schemas holds the "
                                   "same files).")
    p.add_argument("name", nargs="?", metavar="NAME",
                   help="Triplet, VisualSentence, Consequence, Belief, Command, Plan, Episode or "
                        "ExecutionReport (none: all)")
    p.set_defaults(func=cmd_schema)
