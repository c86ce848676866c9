"""Shared fixtures: the WordNet reader, and NLTK's reader on a private copy as the oracle."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from reasoner.wordnet import DEFAULT_ROOT, WordNet

WORDNET_PRESENT = (Path(DEFAULT_ROOT) / "data.noun").is_file()
needs_wordnet = pytest.mark.skipif(not WORDNET_PRESENT,
                                   reason="WordNet (Debian wordnet-base) is not installed in /usr/share/wordnet")


@pytest.fixture(scope="session")
def wn() -> WordNet:
    if not WORDNET_PRESENT:
        pytest.skip("WordNet (Debian wordnet-base) is not installed in /usr/share/wordnet")
    return WordNet(DEFAULT_ROOT)


@pytest.fixture(scope="session")
def nltk_wn(tmp_path_factory):
    """NLTK's WordNetCorpusReader over a copy of the Debian files plus a lexnames file."""
    if not WORDNET_PRESENT:
        pytest.skip("WordNet (Debian wordnet-base) is not installed in /usr/share/wordnet")
    reader_mod = pytest.importorskip("nltk.corpus.reader.wordnet")
    import nltk
    data_root = tmp_path_factory.mktemp("nltk_data")
    folder = data_root / "corpora" / "wordnet"
    folder.mkdir(parents=True)
    nltk.data.path.insert(0, str(data_root))
    for path in Path(DEFAULT_ROOT).iterdir():
        if path.is_file() and (path.name.startswith(("index.", "data.")) or path.suffix == ".exc"):
            shutil.copy(path, folder / path.name)
    lexnames = Path(__file__).parents[2] / "reasoner" / "wordnet_lexnames.tsv"
    (folder / "lexnames").write_text(lexnames.read_text(encoding="utf-8"), encoding="utf-8")
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return reader_mod.WordNetCorpusReader(str(folder), None)
