"""Issue 23: hand centres of the seen photograph sets (``benchmarks/realdata_hand_xy.tsv``) and the location score
that reads them (``benchmarks/hand_locations.py``): the committed file parses and lists each photograph with as many
centres as its label file's ``n_hands``; a found hand counts where a labelled centre is, not by the count. Needs neither
MediaPipe nor the photographs."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from perception_plugins.realhands.evaluate import read_manifest
from reasoner.errors import PerceptionError

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"
LABEL_FILES = {"h1": "realdata_heldout.tsv", "h2": "realdata_heldout2.tsv", "h3": "realdata_heldout3.tsv"}


@pytest.fixture
def locations(load_benchmark):
    return load_benchmark("hand_locations")


def test_the_committed_centres_list_every_counted_hand_of_their_photographs(locations):
    centres = locations.read_centres(locations.CENTRES)
    assert sum(len(v) for v in centres.values()) >= 200
    for name, file in LABEL_FILES.items():
        hands = {label.file: label.hands for label in read_manifest(ROOT, BENCH / file)}
        listed = {f: len(v) for (s, f), v in centres.items() if s == name}
        assert listed, name
        wrong = {f: (n, hands.get(f)) for f, n in listed.items() if hands.get(f) != n}
        assert not wrong, f"{name}: centres unlike n_hands: {wrong}"


def test_a_bad_centre_row_is_an_error_naming_its_line(locations, tmp_path):
    bad = tmp_path / "xy.tsv"
    bad.write_text("# c\nset\tfile\tx\ty\tnote\nh3\timages/a.jpg\t1\tten\t\n", encoding="utf-8")
    with pytest.raises(PerceptionError) as err:
        locations.read_centres(bad)
    assert err.value.line == 3 and "numeric" in str(err.value)
    bad.write_text("set\tfile\tx\ty\tnote\nh9\timages/a.jpg\t1\t2\t\n", encoding="utf-8")
    with pytest.raises(PerceptionError, match="set must be"):
        locations.read_centres(bad)


def test_a_hand_on_a_face_counts_for_the_count_match_but_not_by_location(locations, tmp_path, monkeypatch, capsys):
    # one photograph, two labelled hands: the detector found one of them and a face; the count match says 2 of 2
    class Label:
        file, source, hands = "images/p.jpg", "someone/repo", 2

    monkeypatch.setattr(locations, "set_items", lambda data, name: [(Label, tmp_path / Label.file)])
    xy = tmp_path / "xy.tsv"
    xy.write_text("set\tfile\tx\ty\tnote\nh3\timages/p.jpg\t100\t100\ta\nh3\timages/p.jpg\t300\t100\tb\n", encoding="utf-8")
    hand = {"box": [80, 80, 120, 120], "view": "full", "score": 0.9}
    face = {"box": [180, 10, 220, 50], "view": "tiles", "score": 0.9}
    records = tmp_path / "r.json"
    records.write_text(json.dumps({"h3:images/p.jpg": {"labelled": 2, "hands": [hand, face]}}), encoding="utf-8")
    sides = tmp_path / "sides.tsv"
    sides.write_text("file\tx\ty\tside\tconfidence\tnote\n", encoding="utf-8")
    monkeypatch.setattr(sys, "argv", ["hand_locations.py", "--records", str(records), "--centres", str(xy),
                                      "--sides", str(sides), "--sets", "h3"])
    assert locations.main() == 0
    row = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("h3   ALL")).split()
    # photos 1 of 1, hands 2, found 2, at a hand 1, false 1, recall 50 %, precision 50 % | count match 2/2 100 %, 0 false
    assert row[2:5] == ["1", "of", "1"] and row[5:10] == ["2", "2", "1", "1", "50.0%"] and row[10] == "50.0%"
    assert row[12] == "2/2" and row[-1] == "0"
