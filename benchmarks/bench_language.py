"""Benchmarks of the language part: reasoner.wordnet against NLTK's WordNet reader, the LLR
against NLTK's likelihood ratio, and building the statistics from WordNet's glosses (cold,
then from the cache). Prints our time, the peer's time, the ratio and peak memory.

    .venv/bin/python benchmarks/bench_language.py
"""
from __future__ import annotations

import random
import shutil
import sys
import tempfile
import time
import tracemalloc
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from reasoner.wordnet import DEFAULT_ROOT, WordNet  # noqa: E402


def measure(fn, repeat: int = 1):
    """(best wall seconds over ``repeat`` runs, peak traced MiB of one extra run, result)."""
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    return best, peak, result


def row(name, ours, peer):
    (t1, m1, _), (t2, m2, _) = ours, peer
    print(f"{name:34s} ours {t1 * 1000:9.1f} ms  nltk {t2 * 1000:9.1f} ms  ratio {t1 / t2:6.2f}  "
          f"peak ours {m1:7.1f} MiB  nltk {m2:7.1f} MiB")


def nltk_reader(tmp: Path):
    import nltk
    from nltk.corpus.reader.wordnet import WordNetCorpusReader
    folder = tmp / "corpora" / "wordnet"
    folder.mkdir(parents=True)
    for path in Path(DEFAULT_ROOT).iterdir():
        if path.is_file() and (path.name.startswith(("index.", "data.")) or path.suffix == ".exc"):
            shutil.copy(path, folder / path.name)
    (folder / "lexnames").write_text((ROOT / "reasoner" / "wordnet_lexnames.tsv").read_text())
    nltk.data.path.insert(0, str(tmp))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return WordNetCorpusReader(str(folder), None)


def main() -> None:
    if not (Path(DEFAULT_ROOT) / "data.noun").is_file():
        print("WordNet not installed (Debian wordnet-base): nothing to benchmark")
        return
    tmp = Path(tempfile.mkdtemp(prefix="bench_language_"))
    holder = {}
    row("open + first lookup (cold)",
        measure(lambda: holder.__setitem__("ours", WordNet(DEFAULT_ROOT)) or holder["ours"].synsets("knife")),
        measure(lambda: holder.__setitem__("nltk", nltk_reader(tmp / str(time.perf_counter_ns()))) or holder["nltk"].synsets("knife")))
    ours, theirs = holder["ours"], holder["nltk"]
    words = sorted(ours.index)
    rng = random.Random(0)
    sample = rng.sample(words, 3000)
    inflected = [w + s for w in rng.sample([w for w in words if "_" not in w], 1500) for s in ("s", "ing")]
    row("synsets() x3000", measure(lambda: [ours.synsets(w) for w in sample], 3),
        measure(lambda: [theirs.synsets(w) for w in sample], 3))
    row("morphy() x3000 inflected", measure(lambda: [ours.morphy(w) for w in inflected], 3),
        measure(lambda: [theirs.morphy(w) for w in inflected], 3))
    names = [s.name for w in sample[:400] for s in ours.synsets(w, "n")[:1]]
    row("hypernym_paths() x~300", measure(lambda: [ours.hypernym_paths(ours.synset(n)) for n in names], 3),
        measure(lambda: [theirs.synset(n).hypernym_paths() for n in names], 3))
    pairs = list(zip(names, names[1:]))[:200]
    row("path_similarity() x200", measure(lambda: [ours.path_similarity(ours.synset(a), ours.synset(b)) for a, b in pairs]),
        measure(lambda: [theirs.synset(a).path_similarity(theirs.synset(b)) for a, b in pairs]))

    from nltk.metrics import BigramAssocMeasures
    from perception_plugins.language.stats import llr
    tables = [(rng.randint(1, 50), rng.randint(50, 500), rng.randint(50, 500), 100_000) for _ in range(20000)]
    row("LLR x20000 tables",
        measure(lambda: [llr(a, b - a, c - a, n - b - c + a) for a, b, c, n in tables], 3),
        measure(lambda: [BigramAssocMeasures.likelihood_ratio(a, (b, c), n) for a, b, c, n in tables], 3))

    from perception_plugins.language.stats import build_stats
    from perception_plugins.language.vocabulary import default_vocabulary
    cache = tmp / "cache"
    empty = tmp / "no-corpora"
    empty.mkdir()
    import os
    os.environ["MIRROR_LANGUAGE_CORPORA"] = str(empty)
    start = time.perf_counter()
    stats = build_stats(default_vocabulary(), cache=cache)
    cold = time.perf_counter() - start
    start = time.perf_counter()
    again = build_stats(default_vocabulary(), cache=cache)
    warm = time.perf_counter() - start
    import resource
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{'statistics from WordNet glosses':34s} cold {cold:7.2f} s ({stats.units} sentences)  "
          f"cached {warm * 1000:7.1f} ms (cached={again.cached})  peer: none  process max RSS {rss:.0f} MiB (includes the NLTK reader above)")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
