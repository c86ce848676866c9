"""``mirror batch observe|learn`` and ``mirror query treebank``."""
from __future__ import annotations

import json
import sys

from ..errors import ValidationError


def _options(pairs) -> dict:
    out = {}
    for p in pairs or ():
        k, sep, v = p.partition("=")
        if not sep or not k:
            raise ValidationError(f"--option wants key=value, got {p!r}")
        out[k] = v
    return out


def _observe(args) -> int:
    from .observe import run_batch
    say = None if (args.quiet or args.batch_quiet) else (lambda m: print(m, file=sys.stderr, flush=True))
    report = run_batch(args.plugin, args.sources, args.out, backend=args.backend, address=args.address,
                       deduce=args.deduce, retries=args.retries, workers=args.workers,
                       options=_options(args.option), progress=say,
                       treebank=None if args.no_treebank else (args.treebank or str(args.out) + "/treebank.sqlite"))
    summary = {"out": str(report.out), "backend": report.backend, "done": report.count("done"),
               "skipped": report.count("skipped"), "failed": [{"sources": list(o.sources), "error": o.error,
                                                               "attempts": o.attempts} for o in report.failed],
               "seconds": round(report.seconds, 3)}
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{summary['done']} observed, {summary['skipped']} already done, {len(report.failed)} failed "
              f"in {summary['seconds']} s ({report.backend}) -> {report.out}")
        for f in summary["failed"]:
            print(f"failed: {f['sources'][0]}: {f['error']} ({f['attempts']} attempts)")
    return 1 if report.failed else 0


def _learn(args) -> int:
    from .learn import learn_batch
    say = None if (args.quiet or args.batch_quiet) else (lambda m: print(m, file=sys.stderr, flush=True))
    result, seconds = learn_batch(args.examples, args.seed_lexicon, args.output, backend=args.backend,
                                  address=args.address, epochs=args.epochs, seed=args.seed,
                                  workers=args.workers, progress=say)
    info = {"output": args.output, "backend": args.backend, "entries": len(result.lexicon.entries),
            "epochs": [{"epoch": s.epoch, "log_likelihood": s.log_likelihood, "accuracy": s.accuracy,
                        "seconds": round(t, 3)} for s, t in zip(result.epochs, seconds)]}
    print(json.dumps(info) if args.json else
          f"learned {info['entries']} entries in {len(result.epochs)} epochs ({args.backend}) -> {args.output}")
    return 0


def _query(args) -> int:
    from .treebank_db import open_treebank
    with open_treebank(args.db, create=False) as db:   # a missing file is an error, not a new bank
        answer = db.query(args.question, limit=args.limit or None)
    print(json.dumps(answer.to_json()) if args.json else str(answer))
    return 0 if answer.rows else 1


def _store(args) -> int:
    from .observe import read_index
    from .treebank_db import open_treebank
    index = read_index(args.out)   # checked before the bank is opened (or created)
    with open_treebank(args.db) as db:
        n = db.add_directory(args.out, index)
        total = db.count()
    print(f"{n} episodes added ({total} in the tree bank)")
    return 0


def register(subparsers) -> None:
    batch = subparsers.add_parser("batch", help="observe or learn over many clips (local processes or Ray)")
    sub = batch.add_subparsers(dest="batch_command", metavar="ACTION", required=True)

    def common(p):
        p.add_argument("--backend", choices=("local", "ray"), default="local")
        p.add_argument("--address", help="Ray cluster address (ray backend; default: start a local one)")
        p.add_argument("--workers", type=int, help="processes / CPUs (default: all cores)")
        p.add_argument("--json", action="store_true")
        p.add_argument("--quiet", dest="batch_quiet", action="store_true", help="no progress on stderr")

    o = sub.add_parser("observe", help="one task per clip: results/<hash>.json + index.json, resumable")
    o.add_argument("plugin")
    o.add_argument("sources", nargs="+")
    o.add_argument("--out", required=True)
    o.add_argument("--deduce", action="store_true", help="also parse, interpret and deduce each clip")
    o.add_argument("--retries", type=int, default=2, help="retries of a failed clip (default 2)")
    o.add_argument("--option", action="append", metavar="KEY=VALUE", help="plugin option")
    o.add_argument("--treebank", help="SQLite path or PostgreSQL DSN (default OUT/treebank.sqlite)")
    o.add_argument("--no-treebank", action="store_true")
    common(o)
    o.set_defaults(func=_observe)

    s = sub.add_parser("store", help="store a batch output directory into a tree bank")
    s.add_argument("out")
    s.add_argument("--db", required=True, help="SQLite path or PostgreSQL DSN")
    s.set_defaults(func=_store)

    le = sub.add_parser("learn", help="learn a lexicon with each epoch's parsing spread over workers")
    le.add_argument("examples")
    le.add_argument("--seed-lexicon", default=None, help="syntax-only seed (default corpora/maniac/seed-syntax.ccg)")
    le.add_argument("--output", "-o", required=True)
    le.add_argument("--epochs", type=int, default=10)
    le.add_argument("--seed", type=int, default=0)
    common(le)
    le.set_defaults(func=_learn)

    q = subparsers.add_parser("query", help="query a store (tree bank)")
    qs = q.add_subparsers(dest="query_target", metavar="STORE", required=True)
    t = qs.add_parser("treebank", help='e.g. "exists x. divided(x)", "which episodes contain Cut", '
                                       '"what action usually follows Grasp of a knife"')
    t.add_argument("question")
    t.add_argument("--db", required=True, help="SQLite path or PostgreSQL DSN")
    t.add_argument("--limit", type=int, default=100, help="rows at most (0: all)")
    t.add_argument("--json", action="store_true")
    t.set_defaults(func=_query)
