"""Issue 23: the side labels of real photographs' hands (``benchmarks/realdata_sides.tsv``) and the side-accuracy
script that reads them (``benchmarks/hand_sides.py``): the committed file parses, names only labelled photographs,
and a found hand is scored against the label at it. Needs neither MediaPipe nor the photographs."""
from __future__ import annotations

from pathlib import Path

import pytest

from perception_plugins.realhands.evaluate import read_manifest
from reasoner.errors import PerceptionError

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"


@pytest.fixture
def sides(load_benchmark):
    return load_benchmark("hand_sides")


def _labelled_files() -> set[str]:
    files = {label.file for label in read_manifest(ROOT, BENCH / "realdata_extra.tsv")}
    files |= {label.file for label in read_manifest(ROOT, BENCH / "realdata_heldout.tsv")}
    files |= {label.file for label in read_manifest(ROOT, BENCH / "realdata_heldout2.tsv")}
    manifest = ROOT.parent / "shared" / "realdata" / "MANIFEST.tsv"
    if manifest.is_file():
        files |= {label.file for label in read_manifest(manifest.parent)}
    return files


def test_the_committed_side_labels_parse_and_name_labelled_photographs(sides):
    labels = sides.read_sides(sides.LABELS)
    assert sum(len(v) for v in labels.values()) >= 70
    assert {lab["side"] for v in labels.values() for lab in v} == {"LeftHand", "RightHand"}
    names = _labelled_files()
    extra_and_heldout = {f for f in names if f in labels}
    assert extra_and_heldout, "no side label names a labelled photograph"
    if (ROOT.parent / "shared" / "realdata" / "MANIFEST.tsv").is_file():
        assert set(labels) <= names


def test_a_bad_side_label_is_an_error_naming_its_line(sides, tmp_path):
    bad = tmp_path / "sides.tsv"
    bad.write_text("# comment\nfile\tx\ty\tside\tconfidence\tnote\nimages/a.jpg\t1\t2\tup\thigh\t\n", encoding="utf-8")
    with pytest.raises(PerceptionError) as err:
        sides.read_sides(bad)
    assert err.value.line == 3 and "side" in str(err.value)
    bad.write_text("file\tx\ty\tside\tconfidence\tnote\nimages/a.jpg\t1\t2\tleft\tsure\t\n", encoding="utf-8")
    with pytest.raises(PerceptionError, match="confidence"):
        sides.read_sides(bad)


def test_match_pairs_each_found_hand_with_the_nearest_label_at_it(sides):
    hands = [{"box": [0, 0, 40, 40], "side": "LeftHand"}, {"box": [100, 0, 140, 40], "side": "RightHand"},
             {"box": [300, 300, 320, 320], "side": "LeftHand"}]
    labels = [{"x": 118.0, "y": 22.0, "side": "RightHand"}, {"x": 25.0, "y": 15.0, "side": "RightHand"},
              {"x": 30.0, "y": 18.0, "side": "LeftHand"}]
    pairs = sides.match(hands, labels)
    # the first hand takes the nearer of the two labels at it, the third has none near it
    assert sorted((h["box"][0], lab["x"]) for h, lab in pairs) == [(0, 25.0), (100, 118.0)]
    # one label is taken once: a second hand at the same place gets the other label near it, or none
    twice = sides.match([hands[0], dict(hands[0])], labels[1:])
    assert sorted(lab["x"] for _, lab in twice) == [25.0, 30.0]
