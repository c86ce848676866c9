"""``mirror language ...`` and ``mirror describe``: registered through ``mirror.commands``.

Heavy imports (numpy, scikit-learn, matplotlib) happen inside the handlers, so building the
``mirror`` parser stays cheap.
"""
from __future__ import annotations

import argparse
import json
import sys

from .vocabulary import ACTIONS, LanguageError, canonical


def _actions(text: str | None) -> tuple[str, ...]:
    if text is None:
        return ACTIONS
    actions = tuple(dict.fromkeys(canonical(a) for a in text.split(",") if a.strip()))
    if not actions:
        raise LanguageError("--actions needs at least one action name")
    return actions


def _stats(args, objects=(), actions=ACTIONS):
    from .stats import stats_for
    return stats_for(objects, actions, args.corpus or ())


def _corpus_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--corpus", action="append", metavar="PATH",
                   help="add a plain-text corpus file or folder of *.txt (repeatable)")


def _cmd_actions(args) -> int:
    from .stats import rank_actions
    actions = _actions(args.actions)
    stats = _stats(args, (args.tool, args.object), actions)
    ranked = rank_actions(stats, args.tool, args.object, actions)
    if args.json:
        print(json.dumps({"tool": canonical(args.tool), "object": canonical(args.object),
                          "actions": [{"action": a, "p": round(p, 6)} for a, p in ranked]}))
    else:
        for a, p in ranked:
            print(f"{a:12s} {p:.4f}")
    return 0


def _cmd_build(args) -> int:
    import time
    from .stats import build_stats
    from .vocabulary import default_vocabulary
    start = time.perf_counter()
    stats = build_stats(default_vocabulary(), args.corpus or ())
    wall = time.perf_counter() - start
    info = {"units": stats.units, "key": stats.key, "cached": stats.cached, "seconds": round(wall, 3),
            "build_seconds": round(stats.seconds, 3), "sources": list(stats.sources)}
    print(json.dumps(info) if args.json else
          f"{stats.units} sentences from {len(stats.sources)} source(s); "
          f"{'read from cache' if stats.cached else 'built'} in {wall:.2f} s (key {stats.key[:12]})")
    return 0


def _read_pairs(path: str) -> list[tuple[str, str, str]]:
    from reasoner.fileio import read_text
    pairs = []
    for lineno, line in enumerate(read_text(path).splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) != 3:
            raise LanguageError("expected TOOL OBJECT ACTION", source=path, line=lineno)
        pairs.append(tuple(canonical(p) for p in parts))
    if not pairs:
        raise LanguageError("no pairs in file", source=path)
    return pairs


def _cmd_pairs(args) -> int:
    from .stats import rank_actions
    pairs = _read_pairs(args.file)
    actions = _actions(args.actions)
    stats = _stats(args, [t for t, _, _ in pairs] + [o for _, o, _ in pairs], actions)
    rows, right = [], 0
    for tool, obj, truth in pairs:
        ranked = rank_actions(stats, tool, obj, actions)
        ok = ranked[0][0] == truth
        right += ok
        rows.append({"tool": tool, "object": obj, "expected": truth, "top": ranked[0][0], "correct": ok,
                     "rank": [a for a, _ in ranked].index(truth) + 1 if truth in actions else None})
    if args.json:
        print(json.dumps({"correct": right, "total": len(pairs), "pairs": rows}))
    else:
        for r in rows:
            print(f"{'ok ' if r['correct'] else '-- '}{r['tool']:10s} {r['object']:12s} expected {r['expected']:9s} "
                  f"top {r['top']:9s} (rank {r['rank']})")
        print(f"{right}/{len(pairs)} rank the expected action first")
    return 0 if right == len(pairs) else 1


def _cmd_matrix(args) -> int:
    from .stats import verb_distribution
    from .vocabulary import OBJECTS
    actions = _actions(args.actions)
    stats = _stats(args, (), actions)
    matrix = [[verb_distribution(stats, o, actions)[a] for a in actions] for o in OBJECTS]
    if args.png:
        from .figures import heatmap
        heatmap(matrix, OBJECTS, actions, args.png, title="P(action | object), WordNet glosses"
                + (" + user corpus" if args.corpus else ""))
    if args.json:
        print(json.dumps({"objects": list(OBJECTS), "actions": list(actions), "p": matrix}))
    elif not args.png:
        print(" " * 13 + " ".join(f"{a[:6]:>6s}" for a in actions))
        for o, row in zip(OBJECTS, matrix):
            print(f"{o:12s} " + " ".join(f"{p:6.3f}" for p in row))
    return 0


def _em_inputs(args):
    from . import em as E
    from .stats import verb_distribution
    videos = E.read_features(args.features)
    actions = _actions(args.actions) if args.actions else tuple(sorted({v.action for v in videos if v.action}))
    if not actions:
        raise LanguageError("feature file has no action labels; give --actions", source=args.features)
    fs = E.as_arrays(videos, actions)
    stats = _stats(args, fs.tools, actions)
    PL = E.language_table(fs.tools, actions, lambda t: verb_distribution(stats, t, actions))
    return E, fs, PL, actions


def _cmd_em(args) -> int:
    E, fs, PL, actions = _em_inputs(args)
    if args.iterations < 1:
        raise LanguageError("--iterations must be at least 1")
    result = E.summary(fs, PL, actions, args.iterations, args.seed)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{result['videos']} videos, {len(actions)} actions, {len(fs.tools)} tools")
        print("iteration  EM-unsupervised" + ("  EM-semi-supervised" if "em_semi_supervised" in result else ""))
        for i, acc in enumerate(result["em_unsupervised"], 1):
            semi = result.get("em_semi_supervised")
            print(f"{i:9d}  {acc:15.3f}" + (f"  {semi[i - 1]:18.3f}" if semi else ""))
        print(f"k-means without language (best cluster matching): {result['kmeans']:.3f}")
        for key in ("svm_language", "svm_features_only", "nb_language"):
            if key in result:
                print(f"{key}: {result[key]:.3f}")
    return 0


def _cmd_classify(args) -> int:
    E, fs, PL, actions = _em_inputs(args)
    acc = E.supervised(fs, PL, args.model, not args.no_language, args.seed)
    print(json.dumps({"model": args.model, "language": not args.no_language, "accuracy": acc}) if args.json
          else f"{args.model} {'with' if not args.no_language else 'without'} language features: accuracy {acc:.3f}")
    return 0


def _cmd_generate(args) -> int:
    from . import em as E
    pairs = sorted({(t, a) for t, _, a in _read_pairs(args.pairs)})
    tools = sorted({t for t, _ in pairs})
    videos = E.generate(pairs, tools, args.per_pair, args.dim, args.spread, args.tool_confidence,
                        args.train_fraction, args.seed)
    E.write_features(args.out, videos)
    print(f"wrote {len(videos)} videos ({len(pairs)} tool-action pairs) to {args.out}")
    return 0


def _cmd_describe(args) -> int:
    from .describe import describe, read_scenes, rouge1
    scenes = read_scenes(args.input)
    objects = [k for s in scenes for b in (s.tool, s.patient) if b is not None for k in b.p]
    stats = _stats(args, objects, ACTIONS)
    refs = {}
    if args.references:
        from reasoner.fileio import read_text
        for line in read_text(args.references).splitlines():
            if line.strip() and not line.startswith("#") and "\t" in line:
                key, ref = line.split("\t", 1)
                refs[key] = ref
    out, scores = [], []
    for s in scenes:
        d = describe(s, stats, use_corpus=not args.no_corpus, threshold=args.threshold)
        row = d.to_json()
        if s.id in refs:
            row["rouge1"] = dict(zip(("precision", "recall", "f1"), rouge1(d.sentence, refs[s.id])))
            scores.append(row["rouge1"])
        out.append(row)
    mean = {k: sum(r[k] for r in scores) / len(scores) for k in ("precision", "recall", "f1")} if scores else None
    if args.json:
        print(json.dumps({"descriptions": out, "rouge1_mean": mean}))
    else:
        for row in out:
            tail = f"   [ROUGE-1 F {row['rouge1']['f1']:.2f}]" if "rouge1" in row else ""
            print(f"{row['id'] or '-'}: {row['sentence']}{tail}")
        if mean:
            print(f"mean ROUGE-1: P {mean['precision']:.3f} R {mean['recall']:.3f} F {mean['f1']:.3f} "
                  f"over {len(scores)} sentence(s)")
    return 0


def register_language(subparsers) -> None:
    """``mirror language {actions,build,pairs,matrix,em,classify,generate-features}``."""
    lang = subparsers.add_parser("language", help="language priors: corpus statistics, EM over tools and actions")
    sub = lang.add_subparsers(dest="language_command", metavar="SUBCOMMAND", parser_class=type(lang))
    lang.set_defaults(func=lambda a: (lang.print_help(sys.stderr), 2)[1])

    p = sub.add_parser("actions", help="candidate actions ranked by P(action | tool, object)")
    p.add_argument("tool")
    p.add_argument("object")
    p.add_argument("--actions", help="comma-separated candidates (default: the thesis's 10, §7.3.1)")
    p.add_argument("--json", action="store_true")
    _corpus_option(p)
    p.set_defaults(func=_cmd_actions)

    p = sub.add_parser("build", help="build (or read from cache) the statistics; print the time")
    p.add_argument("--json", action="store_true")
    _corpus_option(p)
    p.set_defaults(func=_cmd_build)

    p = sub.add_parser("pairs", help="how many TOOL OBJECT ACTION lines rank ACTION first")
    p.add_argument("file")
    p.add_argument("--actions")
    p.add_argument("--json", action="store_true")
    _corpus_option(p)
    p.set_defaults(func=_cmd_pairs)

    p = sub.add_parser("matrix", help="the 48 objects × actions P(action | object) matrix")
    p.add_argument("--png", help="write a heat map")
    p.add_argument("--actions")
    p.add_argument("--json", action="store_true")
    _corpus_option(p)
    p.set_defaults(func=_cmd_matrix)

    for name, func, helptext in (("em", _cmd_em, "EM joint tool-action model vs k-means on a feature file"),
                                 ("classify", _cmd_classify, "supervised [F; P_I; P_L] classifier on a feature file")):
        p = sub.add_parser(name, help=helptext)
        p.add_argument("features", help="JSON-lines feature file")
        p.add_argument("--actions")
        p.add_argument("--seed", type=int, default=0)
        p.add_argument("--json", action="store_true")
        _corpus_option(p)
        if name == "em":
            p.add_argument("--iterations", type=int, default=20)
        else:
            p.add_argument("--model", choices=("svm", "nb"), default="svm")
            p.add_argument("--no-language", action="store_true", help="features F alone")
        p.set_defaults(func=func)

    p = sub.add_parser("generate-features", help="synthetic feature file with known labels from TOOL OBJECT ACTION pairs")
    p.add_argument("pairs")
    p.add_argument("out")
    p.add_argument("--per-pair", type=int, default=8)
    p.add_argument("--dim", type=int, default=10)
    p.add_argument("--spread", type=float, default=1.0)
    p.add_argument("--tool-confidence", type=float, default=0.7)
    p.add_argument("--train-fraction", type=float, default=0.25)
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=_cmd_generate)


def register_describe(subparsers) -> None:
    """``mirror describe INPUT``: English sentences for visual sentences or action commands."""
    p = subparsers.add_parser("describe", help="describe visual sentences or commands in English (HMM + corpus)")
    p.add_argument("input", help="visual-sentence JSONL (optional 'scene' belief per line) or command lines")
    p.add_argument("--references", help="TSV of id<TAB>reference: also print ROUGE-1")
    p.add_argument("--no-corpus", action="store_true", help="uniform P(v|n), P(s|n,v), P(p|s) (the ablation)")
    p.add_argument("--threshold", type=float, default=0.25, help="object confidence below which it is left out")
    p.add_argument("--json", action="store_true")
    _corpus_option(p)
    p.set_defaults(func=_cmd_describe)
