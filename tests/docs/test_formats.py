"""The examples of docs/formats.md read with the readers they document."""
import re
from pathlib import Path

from reasoner.macfg import OnlineParser
from reasoner.macfg.treebank import format_treebank, parse_treebank
from reasoner.streams import triplets_from_text

ROOT = Path(__file__).resolve().parents[2]
FORMATS = (ROOT / "docs" / "formats.md").read_text(encoding="utf-8")


def _section(title: str) -> str:
    m = re.search(rf"^## {re.escape(title)}.*?$(.*?)(?=^## |\Z)", FORMATS, re.DOTALL | re.MULTILINE)
    assert m, f"docs/formats.md has no section {title!r}"
    return m.group(1)


def _blocks(section: str) -> list[str]:
    return re.findall(r"```\n(.*?)```", section, re.DOTALL)


def test_tree_bank_example_parses_and_is_what_the_parser_builds():
    (example,) = _blocks(_section("Tree banks"))
    bank = parse_treebank(example, source="docs/formats.md")
    assert bank.names() == ["eggplant"]
    episode = bank["eggplant"]
    assert len(episode.entries) == 2
    assert parse_treebank(format_treebank(bank)) == bank          # read and written losslessly
    parser = OnlineParser()
    forests = parser.feed_all(triplets_from_text("LeftHand Grasp Knife\nRightHand Grasp Eggplant\n"))
    assert [e.forest for e in episode.entries] == forests         # the example is a real parser output
