"""The REPL tests' shared set-up: a fresh session on the MANIAC seed lexicon."""
from pathlib import Path

import pytest

from reasoner.repl import Session

SEED = Path(__file__).resolve().parents[2] / "corpora" / "maniac" / "seed.ccg"


@pytest.fixture
def session():
    """A REPL session started on ``corpora/maniac/seed.ccg`` (a new one for each test: commands change it)."""
    return Session.start(str(SEED))
