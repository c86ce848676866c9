"""An indented JSONL line's error names the column in the line as written, and its caret sits
under the bad character there (the record is read stripped): observation streams
(``streams._jsonl_records``: visual sentences, triplets, mixed observations) and CCG training
examples (``ccg.training.parse_examples``)."""
from __future__ import annotations

import pytest

from reasoner.ccg.training import parse_examples
from reasoner.errors import MirrorError
from reasoner.streams import iter_visual_sentences, triplets_from_text


@pytest.mark.parametrize("indent", ["", "   ", "\t", " \t\u3000"])
def test_stream_caret_under_the_bad_character(indent):
    line = indent + '{"left_grasp": x}'
    for read in (lambda t: list(iter_visual_sentences(t, "s.jsonl")),
                 lambda t: triplets_from_text(t, "s.jsonl", fmt="jsonl")):
        with pytest.raises(MirrorError) as info:
            read("\n" + line + "\n")
        err = info.value
        assert (err.line, err.column) == (2, line.index("x") + 1)
        shown = str(err).splitlines()
        assert shown[0].startswith(f"s.jsonl:2:{line.index('x') + 1}: not valid JSON")
        assert shown[1] == "  " + line and shown[2].index("^") == 2 + line.index("x")


@pytest.mark.parametrize("indent", ["", "    ", "\t"])
def test_training_examples_name_the_column_as_written(indent):
    line = indent + '{"tokens": x}'
    with pytest.raises(MirrorError) as info:
        parse_examples(line + "\n", "t.jsonl")
    assert (info.value.line, info.value.column) == (1, line.index("x") + 1)
