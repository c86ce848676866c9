"""reasoner.wordnet's lookup by binary search of the sorted index files (used until the whole
index is read) gives the offsets the whole index gives, for every part of speech."""
from __future__ import annotations

import itertools

import pytest

from reasoner.wordnet import ADJ_SAT, WordNet, WordNetError

try:
    WordNet()
except WordNetError:
    pytest.skip("WordNet (wordnet-base) is not installed", allow_module_level=True)


def test_binary_search_equals_the_whole_index():
    lazy, full = WordNet(), WordNet()
    table = full.index
    checked = 0
    for lemma, entry in itertools.islice(sorted(table.items()), 0, None, 41):
        for pos, offsets in entry.items():
            assert lazy._offsets(lemma, pos) == offsets, (lemma, pos)
            checked += 1
    assert checked > 3000
    for lemma in ("'hood", "0", "knife", "zymurgy", "zzz_not_a_word", "a", "good"):
        for pos in ("n", "v", "a", ADJ_SAT, "r"):
            assert lazy._offsets(lemma, pos) == table.get(lemma, {}).get(pos, ()), (lemma, pos)
    assert lazy._index is None      # the lookups never read the whole index


def test_lazy_reader_answers_like_the_full_one():
    lazy, full = WordNet(), WordNet()
    assert full.index   # read the whole index
    for word in ("knife", "knives", "slicing", "mugs", "cream cheese", "better", "xyzzy"):
        assert [s.name for s in lazy.synsets(word)] == [s.name for s in full.synsets(word)]
    assert lazy.synset("edge_tool.n.01") == full.synset("edge_tool.n.01")
