"""Every source a hand reading's holding can come from has its words in `mirror hands`' text and its
mark in --draw's label (a source without them was a KeyError in the CLI)."""
from perception_plugins.realhands import HOLDING_FROM
from perception_plugins.realhands.cli import _FROM_MARK, _FROM_TEXT


def test_every_holding_source_has_text_and_mark():
    assert set(HOLDING_FROM) == set(_FROM_TEXT) == set(_FROM_MARK)
    assert len(set(_FROM_MARK.values())) == len(_FROM_MARK)
