import pytest

from reasoner.ccg.training import parse_examples, read_examples
from reasoner.errors import ValidationError


def test_reads_both_corpora(train_examples):
    from tests.ccg.learning.conftest import CORPUS
    assert len(train_examples) == 120
    chains = read_examples(CORPUS / "test_chains.jsonl")
    assert len(chains) == 90 and chains[0].id == "chain-01.1" and chains[0].chain == "chain-01"


@pytest.mark.parametrize("line, msg", [
    ('{"tokens": ["a"], "semantics": "p(a"}', "does not parse"),
    ('{"tokens": ["a"], "semantics": "p(a) & p"}', "type-check"),
    ('{"tokens": [], "semantics": "p(a)"}', "tokens"),
    ('{"tokens": ["a b"], "semantics": "p(a)"}', "bad token"),
    ('{"tokens": ["a"]}', "semantics"),
    ('[1, 2]', "JSON object"),
    ('{"tokens": ["a"], "semantics": "p(a)"', "bad JSON"),
])
def test_bad_lines_have_file_and_line(line, msg):
    text = '{"tokens": ["a"], "semantics": "p(a)", "id": "ok"}\n\n' + line + "\n"
    with pytest.raises(ValidationError) as e:
        parse_examples(text, "data.jsonl")
    assert e.value.source == "data.jsonl" and e.value.line == 3
    assert msg in str(e.value)


def test_repeated_id():
    text = '{"tokens": ["a"], "semantics": "p(a)", "id": "x"}\n' * 2
    with pytest.raises(ValidationError, match="repeated"):
        parse_examples(text, "d.jsonl")
