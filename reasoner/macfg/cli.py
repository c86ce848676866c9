"""``mirror trees`` (on-line MACFG forests of a triplet stream) and ``mirror commands``
(Viterbi trees of visual sentences, reverse-parsed into robot commands)."""
from __future__ import annotations

import gc
import json
import math
import shutil
import sys
import tempfile
import warnings
from contextlib import contextmanager
from pathlib import Path

from ..cli import warning_line
from ..errors import MACFGError, MirrorError, ValidationError
from ..fileio import iter_lines
from ..streams import (
    iter_triplets_from_blocks,
    iter_visual_sentences_from_blocks,
    path_blocks,
)

__all__ = ["cmd_commands", "cmd_grammar", "cmd_treebank", "cmd_trees", "register"]

_json_string = json.encoder.encode_basestring_ascii   # json.dumps's string encoder (ensure_ascii)


@contextmanager
def _triplets_of(path: str):
    """The triplets of the file ``path`` (``-``: standard input), read a block of lines at a time;
    an error in the block is reported as if the whole input had been read first (``TextBlocks``)."""
    blocks, source = path_blocks(path)
    with blocks:
        yield iter_triplets_from_blocks(blocks, source)


@contextmanager
def _spooled_stdout():
    """A text spool (in memory up to 4 MiB, then a temporary file) written to standard output
    when the block ends without an error: output is printed only once all of it was made."""
    with tempfile.SpooledTemporaryFile(max_size=1 << 22, mode="w+", encoding="utf-8", newline="") as spool:
        yield spool
        spool.seek(0)
        shutil.copyfileobj(spool, sys.stdout, 1 << 16)


@contextmanager
def _start_up_frozen():
    """The objects made so far (modules, grammar, parser tables) left out of the garbage
    collector's passes while a long input is read (``gc.freeze``; unfrozen after): a full
    collection scans every tracked object, and start-up's were most of those during
    ``mirror commands`` (about 10% of its time). The youngest generation is collected every
    50,000 allocations of containers instead of 700: a record's dicts, beliefs and trees are freed
    by their reference counts (they hold no cycles), so the passes over them found nothing and
    cost ~5% of ``mirror commands``; what cycles there are still go, a bounded number at a time."""
    gc.freeze()
    thresholds = gc.get_threshold()
    gc.set_threshold(max(thresholds[0], 50_000), *thresholds[1:])
    try:
        yield
    finally:
        gc.set_threshold(*thresholds)
        gc.unfreeze()


def _format_step(step, fmt: str, ids: bool) -> list[str]:
    f = step.forest
    if fmt == "penn":
        return [f.to_penn(ids=ids)]
    if fmt == "json":
        return [json.dumps({"index": step.index, "observation": str(step.observation),
                            "forest": f.to_json() if ids else [t.strip_ids().to_json() for t in f],
                            "penn": f.to_penn(ids=ids), "error": step.error.message if step.error else None})]
    if fmt == "text":
        return [f"# {step.index}: {step.observation}" + (" (rejected)" if step.error else ""), f.draw(ids=ids)]
    return [f.to_dot(ids=ids, name=f"forest_{step.index}")]


def _follow(args, parser) -> int:
    """Print each forest as soon as its observation arrives (a live pipe from perception)."""
    from ..streams import iter_triplets
    source = "<stdin>" if args.file == "-" else args.file
    lines = sys.stdin if args.file == "-" else iter_lines(args.file)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for t in iter_triplets(lines, source=source):
            try:
                parser.feed(t)
            except MirrorError as exc:
                for w in caught:      # a warning may explain the error
                    sys.stderr.write(warning_line(w.message))
                raise type(exc)(exc.message, source=source) from None
            for w in caught:
                sys.stderr.write(warning_line(w.message))
            caught.clear()
            step = parser.latest
            if step.error is not None:
                print(f"mirror: error (lenient, skipped): {source}: {step.error.message}", file=sys.stderr)
            sys.stdout.write("".join(line + "\n" for line in _format_step(step, args.format, args.ids)))
            sys.stdout.flush()
    return 1 if parser.errors else 0


def cmd_trees(args) -> int:
    from . import (
        OnlineParser,
        Treebank,
        episode_from_parser,
        load_grammar,
        write_treebank,
    )
    from .actions import load_action_table
    from .commands import commands_from_forests
    grammar = load_grammar(args.grammar) if args.grammar else None
    table = load_action_table(args.actions) if args.actions else None
    if args.follow:
        if args.commands or args.treebank:
            raise ValidationError("--follow prints forests as they come; it does not combine with --commands or --treebank")
        if args.format == "svg":
            raise ValidationError("--follow prints forests as they come; --format svg draws the whole sequence "
                                  "as one picture (use penn, text, json or dot with --follow)")
        return _follow(args, OnlineParser(grammar, table, lenient=args.lenient))
    # printing forests needs only the latest step: the history stays one step long and the
    # output is spooled (to a temporary file past 4 MiB), written out only when the whole stream
    # parsed, so memory stays bounded however long the stream (a tree bank, the commands and the
    # svg picture need the whole history)
    keep = bool(args.treebank or args.commands or args.format == "svg")
    parser = OnlineParser(grammar, table, lenient=args.lenient, max_history=None if keep else 1)
    source = args.file if args.file != "-" else "<stdin>"
    fmt, ids = args.format, args.ids
    with _triplets_of(args.file) as triplets, _spooled_stdout() as out, _start_up_frozen():
        write = out.write
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # reported below from parser.warnings
            feed = parser.feed
            for t in triplets:
                try:
                    feed(t)
                except MirrorError as exc:
                    for msg in parser.warnings:   # they may explain the error ('treated as constructive')
                        sys.stderr.write(warning_line(msg))
                    raise type(exc)(exc.message, source=source) from None
                if not keep:
                    if fmt == "penn" and not ids:
                        write(parser.latest.forest.to_penn())
                        write("\n")
                    else:
                        write("".join(line + "\n" for line in _format_step(parser.latest, fmt, ids)))
        for msg in parser.warnings:
            sys.stderr.write(warning_line(msg))
        for err in parser.errors:
            print(f"mirror: error (lenient, skipped): {source}: {err.message}", file=sys.stderr)
        if args.treebank:
            from .treebank import episode_name
            name = args.episode or episode_name("stdin" if args.file == "-" else Path(args.file).stem)
            write_treebank(args.treebank, Treebank((episode_from_parser(name, parser, {"source": args.file}),)))
        if args.commands:
            cmds = commands_from_forests(parser.forests(), grasp_types=parser.grasp_types,
                                         default_grasp=args.default_grasp, grammar=parser.grammar)
            lines = [json.dumps([str(c) for c in cmds])] if args.format == "json" else [str(c) for c in cmds]
            write("".join(line + "\n" for line in lines))
        elif fmt == "svg":  # drawn by the project (reasoner.report): no graphviz needed
            from ..report import forests_svg_document
            write(forests_svg_document([
                (f"after observation {step.index}: {step.observation}" + (" (rejected)" if step.error else ""),
                 [t if ids else t.strip_ids() for t in step.forest]) for step in parser.history]).rstrip("\n") + "\n")
        elif keep:
            for step in parser.history:
                write("".join(line + "\n" for line in _format_step(step, fmt, ids)))
    return 1 if parser.errors else 0


def cmd_commands(args) -> int:
    from . import load_grammar
    from .commands import reverse_parser
    from .viterbi import ViterbiParser
    grammar = load_grammar(args.grammar) if args.grammar else load_grammar("pmacfg")
    parser = ViterbiParser(grammar)
    if args.k < 1:
        raise ValidationError(f"--k must be at least 1, got {args.k}")
    # one at a time through the one JSONL reader, a block of lines read at a time (file or stdin:
    # the same checks and messages), the output spooled (bounded memory) and written when all parsed
    blocks, source = path_blocks(args.file)
    sentences = iter_visual_sentences_from_blocks(blocks, source)
    k, as_json = args.k, args.json
    parse, reverse = parser.parse, reverse_parser(grammar)
    texts: dict[int, tuple] = {}   # a command's text by the command (shared values: see reverse_parse)

    def text(c) -> str:
        hit = texts.get(id(c))
        if hit is None or hit[0] is not c:
            if len(texts) >= 4096:
                texts.clear()
            hit = texts[id(c)] = (c, str(c))
        return hit[1]

    with blocks, _spooled_stdout() as spool, _start_up_frozen():
        pending: list[str] = []   # lines given to the spool 256 at a time (its write is Python code)
        write, add = spool.write, pending.append
        for n, vs in enumerate(sentences, 1):
            try:
                _check_action_labels(vs)
                parses = parse(vs, k=k)
                if not parses:
                    raise MirrorError("the grammar has no parse for this sentence")
                results = [(p, reverse(p.tree)) for p in parses]
            except MirrorError as exc:
                raise type(exc)(f"sentence {n}{f' ({vs.id})' if vs.id else ''}: {exc.message}", source=args.file) from None
            best, cmds = results[0]
            if as_json and k == 1:   # the common case: one line
                add(_json_line(best.tree.to_penn(), best.probability, [text(c) for c in cmds]))
            else:
                out = []
                if as_json:
                    record = {"tree": best.tree.to_penn(), "probability": best.probability,
                              "commands": [str(c) for c in cmds]}
                    record["kbest"] = [{"tree": p.tree.to_penn(), "probability": p.probability,
                                        "commands": [str(c) for c in c_]} for p, c_ in results]
                    out.append(json.dumps(record))
                else:
                    out.append(f"# sentence {n}" + (f" ({vs.id})" if vs.id else ""))
                    for rank, (p, c_) in enumerate(results, 1):
                        prefix = f"{rank}. " if args.k > 1 else ""
                        out.append(f"{prefix}tree: {p.tree.to_penn()}")
                        out.append(f"{' ' * len(prefix)}probability: {p.probability:.6g}")
                        out.append(f"{' ' * len(prefix)}commands: {'; '.join(str(c) for c in c_)}")
                add("".join(line + "\n" for line in out))
            if len(pending) >= 256:
                write("".join(pending))
                pending.clear()
        write("".join(pending))
    return 0


def _json_line(tree: str, probability: float, commands: list[str]) -> str:
    """``json.dumps({"tree": …, "probability": …, "commands": […]}) + "\n"``, written out: the
    same text (json's string escapes, ``repr`` of a finite float, its separators) without the
    encoder's per-call set-up."""
    if not math.isfinite(probability):
        return json.dumps({"tree": tree, "probability": probability, "commands": commands}) + "\n"
    quote = _json_string
    return (f'{{"tree": {quote(tree)}, "probability": {float.__repr__(probability)}, '
            f'"commands": [{", ".join(map(quote, commands))}]}}\n')


def _check_action_labels(vs) -> None:
    """The rule `trees` applies to triplets (``online.digit_ending``)."""
    for label in vs.action.p:
        if label[-1].isdigit():
            from .online import digit_ending
            raise MACFGError(digit_ending(label))


def cmd_treebank(args) -> int:
    from . import (
        OnlineParser,
        Treebank,
        episode_from_parser,
        load_grammar,
        read_treebank,
        write_treebank,
    )
    from .actions import load_action_table
    grammar = load_grammar(args.grammar) if args.grammar else None
    table = load_action_table(args.actions) if args.actions else None
    if args.check:
        bank, bad = read_treebank(args.check), 0
        for ep in bank.episodes:
            parser = OnlineParser(grammar, table, lenient=True)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                parser.feed_all(ep.triplets())
            for entry, step in zip(ep.entries, parser.history):
                if entry.forest != step.forest or entry.error != (step.error.message if step.error else None):
                    bad += 1
                    print(f"{args.check}: episode {ep.name}, observation {entry.index} ({entry.observation}): "
                          f"stored forest differs from the parser's", file=sys.stderr)
                    break
        print(f"{len(bank.episodes)} episodes, {sum(len(e.entries) for e in bank.episodes)} observations, "
              f"{bad} differing")
        return 1 if bad else 0
    if not args.output or not args.files:
        raise ValidationError("give triplet files and -o OUT (or --check BANK)")
    episodes = []
    for path in args.files:
        parser = OnlineParser(grammar, table, lenient=args.lenient)
        with _triplets_of(path) as triplets:
            for t in triplets:
                try:
                    parser.feed(t)
                except MirrorError as exc:
                    raise type(exc)(exc.message, source=path) from None
        from .treebank import episode_name
        episodes.append(episode_from_parser(episode_name(Path(path).stem), parser, {"source": Path(path).name}))
    write_treebank(args.output, Treebank(tuple(episodes)))
    print(f"wrote {args.output}: {len(episodes)} episodes, {sum(len(e.entries) for e in episodes)} observations")
    return 0


def cmd_grammar(args) -> int:
    from . import load_grammar
    g = load_grammar(args.grammar)
    if args.json:
        print(json.dumps({"start": g.start, "probabilistic": g.probabilistic,
                          "sentence": [str(s) for s in g.sentence], "rules": [str(r) for r in g.rules]}))
    else:
        sys.stdout.write(str(g))
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("trees", help="on-line MACFG forests of a triplet stream (thesis §5.3.1–5.3.2)",
                              description="Parse a triplet stream (one 'Subject Action Patient' per line, JSONL "
                                          "or CSV; '-' for stdin) and print the forest after each observation.")
    p.add_argument("file", help="triplet stream file, or - for stdin")
    p.add_argument("--format", choices=("penn", "text", "json", "dot", "svg"), default="penn",
                   help="penn: one line per observation, the forest as space-separated bracketed trees; text: "
                        "drawn in characters; json: one object per observation; dot: graphviz input; svg: one "
                        "picture of the whole sequence (drawn by mirror itself, no graphviz needed: "
                        "mirror trees FILE --format svg > trees.svg)")
    p.add_argument("--ids", action="store_true", help="show node ids (HP.1)")
    p.add_argument("--lenient", action="store_true", help="record rejected observations and go on (exit 1)")
    p.add_argument("--grammar", help="a MACFG grammar file (default: the shipped macfg)")
    p.add_argument("--actions", help="a constructive/destructive action table (TSV)")
    p.add_argument("--treebank", metavar="OUT", help="also write the forests as a tree bank")
    p.add_argument("--episode", help="episode name in the tree bank (default: the file's stem)")
    p.add_argument("--commands", action="store_true", help="print the reverse-parsed command sequence instead")
    p.add_argument("--follow", action="store_true",
                   help="print each forest as its observation arrives (for a live pipe); an error stops "
                        "after the forests already printed")
    p.add_argument("--default-grasp", help="grasp type for grasps whose triplet carries none (e.g. PoS)")
    p.set_defaults(func=cmd_trees)

    b = subparsers.add_parser("treebank", help="build or check a MACFG tree bank of triplet streams",
                              description="Parse each triplet file on-line and write one tree-bank episode per "
                                          "file (named by the file's stem), or re-parse a tree bank and check it.")
    b.add_argument("files", nargs="*", help="triplet stream files")
    b.add_argument("-o", "--output", help="tree-bank file to write")
    b.add_argument("--check", metavar="BANK", help="re-parse BANK's triplets and compare the forests")
    b.add_argument("--lenient", action="store_true", help="record rejected observations in the bank")
    b.add_argument("--grammar", help="a MACFG grammar file")
    b.add_argument("--actions", help="a constructive/destructive action table (TSV)")
    b.set_defaults(func=cmd_treebank)

    gr = subparsers.add_parser("grammar", help="validate and print a MACFG grammar (shipped name or file)",
                               description="Load a MACFG grammar file (or a shipped one: macfg, pmacfg), validate "
                                           "it and print it in canonical form.")
    gr.add_argument("grammar", nargs="?", default="macfg", help="macfg, pmacfg or a grammar file")
    gr.add_argument("--json", action="store_true")
    gr.set_defaults(func=cmd_grammar)

    c = subparsers.add_parser("commands", help="Viterbi trees of visual sentences as robot commands (thesis §7.3.2)",
                              description="Read visual sentences (JSONL with left_grasp, left_object, action, "
                                          "right_grasp, right_object beliefs) and print each one's most likely "
                                          "tree, its probability and its commands.")
    c.add_argument("file", help="visual-sentence JSONL file, or - for stdin")
    c.add_argument("--json", action="store_true", help='one {"tree", "probability", "commands"} object per line')
    c.add_argument("--k", type=int, default=1, help="also show the k best trees")
    c.add_argument("--grammar", help="a probabilistic MACFG file (default: the shipped pmacfg)")
    c.set_defaults(func=cmd_commands)
