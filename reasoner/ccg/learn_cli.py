"""``mirror learn``: learn a weighted lexicon from annotated JSONL (SPEC §4, "Learning")."""
from __future__ import annotations

import sys
import time



def register(subparsers) -> None:
    p = subparsers.add_parser(
        "learn", help="learn a weighted CCG lexicon from (tokens, meaning) pairs",
        description="GENLEX by inverse-λ, then SGD on the conditional log-likelihood. Progress "
                    "per epoch goes to stderr; the lexicon is written atomically, with the "
                    "directive 'generalize wordnet' (unless --no-generalize) so that 'mirror "
                    "parse', 'mirror evaluate', the REPL and Mind.observe generalise to unseen "
                    "verbs.")
    p.add_argument("train", help="training JSONL (tokens, semantics, id, source)")
    p.add_argument("--seed-lexicon", required=True, help="the syntax-only seed (.ccg)")
    p.add_argument("-o", "--output", required=True, help="where to write the learned lexicon")
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--seed", type=int, default=0, help="shuffling seed")
    p.add_argument("--rate", type=float, default=1.0, help="initial learning rate")
    p.add_argument("--decay", type=float, default=0.5, help="rate_t = rate / (1 + decay t)")
    p.add_argument("--l2", type=float, default=0.001)
    p.add_argument("--prune-margin", type=float, default=2.0,
                   help="after each epoch drop entries this far below their word's best")
    p.add_argument("--workers", type=int, default=1, help="processes for GENLEX parsing")
    p.add_argument("--update", choices=("sgd", "perceptron"), default="sgd",
                   help="sgd (default): GENLEX over the exact chart, then SGD on the "
                        "log-likelihood; perceptron: the on-line learner over a beam chart "
                        "(GENLEX per example, averaged perceptron; the GeoQuery learner)")
    p.add_argument("--no-generalize", action="store_true",
                   help="do not write 'generalize wordnet' into the learned lexicon (by default "
                        "parsing with it gives an unseen verb the entry of its nearest known "
                        "WordNet relative)")
    p.set_defaults(func=cmd_learn)


def cmd_learn(args) -> int:
    from ..fileio import check_writable
    from .learner import LearnConfig, nothing_learned, train
    from .lexicon import Lexicon
    from .training import read_examples
    check_writable(args.output)   # an unwritable path fails now, not after training
    examples = read_examples(args.train)
    seed = Lexicon.load(args.seed_lexicon)
    cfg = LearnConfig(epochs=args.epochs, rate=args.rate, decay=args.decay, l2=args.l2,
                      seed=args.seed, prune_margin=args.prune_margin, workers=args.workers,
                      generalize=None if args.no_generalize else "wordnet", update=args.update)
    t0 = time.perf_counter()

    def progress(st):
        bar = "#" * st.epoch + "." * (cfg.epochs - st.epoch)
        ll = "" if st.log_likelihood != st.log_likelihood else f"log-likelihood {st.log_likelihood:.4f}  "
        print(f"[{bar}] epoch {st.epoch}/{cfg.epochs}  {ll}"
              f"accuracy {100 * st.accuracy:.1f}%  rate {st.rate:.3f}  "
              f"({time.perf_counter() - t0:.1f} s)", file=sys.stderr, flush=True)

    result = train(examples, seed, cfg, progress=progress)
    result.lexicon.save(args.output)
    n_learned = len(result.lexicon.entries) - len(seed.entries)
    print(f"learned {n_learned} entries ({result.proposed} proposed by GENLEX, {result.pruned} "
          f"pruned) from {len(examples)} examples -> {args.output}")
    best: dict = {}
    seed_words = {e.word for e in seed.entries}
    for e in result.lexicon.entries:
        if e.word not in seed_words and (e.word not in best or e.weight > best[e.word].weight):
            best[e.word] = e
    for w in sorted(best):
        print(f"  best {best[w]}")
    for c in result.contradictions:
        print(f"contradictory annotations for '{' '.join(c.tokens)}' (kept as weighted ambiguity):")
        for m, n, pr in c.meanings:
            print(f"    {m}   ({n} example{'s' if n != 1 else ''}, P={pr:.3f})")
    if result.underivable:
        print(f"underivable annotations: {len(result.underivable)}")
        for u in result.underivable:
            print(f"  {u.id} {' '.join(u.tokens)} => {u.semantics}: {u.reason}")
    # every example underivable: train warned (on stderr); the written lexicon is the seed's
    return 1 if nothing_learned(result, len(examples)) else 0
