from pathlib import Path

import pytest

from reasoner.ccg import Lexicon
from reasoner.ccg.training import read_examples

ROOT = Path(__file__).resolve().parents[3]
CORPUS = ROOT / "corpora" / "maniac"


@pytest.fixture(scope="session")
def seed():
    return Lexicon.load(CORPUS / "seed-syntax.ccg")


@pytest.fixture(scope="session")
def train_examples():
    return read_examples(CORPUS / "train.jsonl")


@pytest.fixture(scope="session")
def small(train_examples):
    """Two versions of each of the eight actions (16 examples), the second with other objects
    than the first (with one shared object, an object-specific entry would tie)."""
    out, first = [], {}
    for ex in train_examples:
        s, a, p = ex.tokens
        if a not in first:
            first[a] = (s, p)
            out.append(ex)
        elif first[a] is not None and s not in first[a] and p not in first[a]:
            first[a] = None
            out.append(ex)
    return tuple(out)


def wordnet_or_skip():
    from reasoner.wordnet import open_wordnet, WordNetError
    try:
        return open_wordnet()
    except (WordNetError, OSError) as exc:
        pytest.skip(f"WordNet database not installed ({exc}); scripts/setup-system.sh installs it")
