"""Core subcommands: ``plugins``, ``observe``, ``execute``, ``evaluate``, ``schema``."""
from __future__ import annotations

import argparse
import importlib
import json
import sys
from importlib import metadata
from pathlib import Path

from . import plugins as registry
from .errors import MirrorError, PluginError, ValidationError
from .fileio import is_terminal
from .observations import Plan, json_schemas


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
    import warnings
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


def cmd_observe(args) -> int:
    """Observations as JSONL. With ``--stream``, or when stdout is a terminal, each line is
    printed as soon as the plugin yields it (on a terminal the plugin's progress line on stderr
    is cleared first, so the two do not mix); otherwise only a complete stream is printed."""
    plugin = registry.get_perception(args.plugin)
    options = _options(args.option)
    stream = args.stream or is_terminal(sys.stdout)
    clear = stream and is_terminal(sys.stderr)
    lines = []   # held back until the stream is complete (when not streaming)
    count = 0
    try:
        for obs in plugin.observe(args.source, **options):
            if stream:  # each observation as soon as the plugin yields it
                if clear:
                    sys.stderr.write("\r\x1b[K")
                    sys.stderr.flush()
                sys.stdout.write(obs.model_dump_json() + "\n")
                sys.stdout.flush()
            else:
                lines.append(obs.model_dump_json())
            count += 1   # observations serialised (a malformed one raises above)
    except MirrorError:
        if stream and count:
            sys.stderr.write(f"mirror observe: {count} observations were printed before the error\n")
        raise
    except Exception as exc:  # a plugin's own crash: report it, keep what came before
        if lines and args.partial:
            sys.stdout.write("".join(line + "\n" for line in lines))
        raise PluginError(f"perception plugin {args.plugin!r} failed after {count} observations: "
                          f"{type(exc).__name__}: {exc}") from exc
    sys.stdout.write("".join(line + "\n" for line in lines))  # only a complete stream is printed
    return 0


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
    try:
        report = executor.execute(plan, **options)
    except MirrorError:
        raise
    except Exception as exc:
        raise PluginError(f"executor {args.executor!r} crashed: {type(exc).__name__}: {exc}") from exc
    if args.json:
        print(json.dumps(report.to_json(), indent=2))
    else:
        for c in report.commands:
            mark = "ok  " if c.success else "FAIL"
            extra = f"  ({c.reason})" if c.reason else ""
            print(f"{mark} {c.command}  {c.duration_s:.3f}s{extra}")
        print(_summary(report))
    return 0 if report.success else 1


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
    p.add_argument("--json", action="store_true")
    p.add_argument("--check", action="store_true",
                   help="import every plugin and check its protocol and api_version (slow: torch, OpenCV)")
    p.set_defaults(func=cmd_plugins)

    p = sub.add_parser("observe", help="run a perception plugin on a source; prints observations as JSONL")
    p.add_argument("plugin")
    p.add_argument("source")
    p.add_argument("--option", "-o", action="append", metavar="KEY=VALUE", help="plugin option (repeatable)")
    p.add_argument("--partial", action="store_true", help="on a plugin crash, still print what came before")
    p.add_argument("--stream", action="store_true",
                   help="print each observation as soon as it is found, also when piped (on a terminal this "
                        "is the default; piped, only a complete stream is printed unless --stream; "
                        "lines printed before an error stay printed)")
    p.set_defaults(func=cmd_observe)

    p = sub.add_parser("execute", help="run a plan on an executor (exit 0 all done, 1 a command failed)")
    p.add_argument("executor")
    p.add_argument("plan", nargs="?", help="plan file (JSON {'commands': [...]} or one command per line)")
    p.add_argument("--commands", help="commands separated by ';' instead of a plan file")
    p.add_argument("--scene", help="scene file (executors that model one)")
    p.add_argument("--out", help="output folder or log file")
    p.add_argument("--option", "-o", action="append", metavar="KEY=VALUE")
    p.add_argument("--json", action="store_true")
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

    p = sub.add_parser("demo", help="the end-to-end demo: video → trees → meanings → plan → robot (writes a report)")
    p.add_argument("--out", default="demo-out")
    p.add_argument("--seed", type=int, default=3)
    p.set_defaults(func=lambda a: __import__("reasoner.demo", fromlist=["main"]).main(
        ["--out", a.out, "--seed", str(a.seed)] + (["--quiet"] if a.quiet else [])))

    p = sub.add_parser("schema", help="print the JSON Schemas of the data model")
    p.add_argument("name", nargs="?")
    p.set_defaults(func=cmd_schema)
