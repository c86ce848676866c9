import pytest

from reasoner.errors import MirrorError, ParseError, ValidationError
from reasoner.streams import read_plan, read_triplets, read_visual_sentences, triplets_from_text


def test_three_triplet_formats_agree(tmp_path):
    (tmp_path / "a.txt").write_text("# comment\nLeftHand Grasp Knife\nKnife Cut Eggplant\n")
    (tmp_path / "a.jsonl").write_text('{"subject":"LeftHand","action":"Grasp","patient":"Knife","start":0,"end":0}\n'
                                      '{"subject":"Knife","action":"Cut","patient":"Eggplant","start":1,"end":1}\n')
    (tmp_path / "a.csv").write_text("subject,action,patient,start,end\nLeftHand,Grasp,Knife,0,0\nKnife,Cut,Eggplant,1,1\n")
    a, b, c = (read_triplets(tmp_path / n) for n in ("a.txt", "a.jsonl", "a.csv"))
    assert a == b == c and str(a[1]) == "Knife Cut Eggplant"


@pytest.mark.parametrize("text, where", [
    ("LeftHand Grasp Knife\nLeftHand Grasp\n", ":2:"),
    ("LeftHand Grasp Knife\nFootHand Grasp Knife\n", ":2"),
    ('{"subject":"LeftHand","action":"Grasp","patient":"Knife"}\n{"subject":"LeftHand","act', ":2:"),
    ('{"subject":"LeftHand","action":"Grasp"}\n', ":1"),
])
def test_malformed_lines_name_file_and_line(tmp_path, text, where):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(MirrorError) as info:
        read_triplets(path)
    assert f"{path}{where}" in str(info.value)


def test_visual_sentences_and_bad_beliefs(tmp_path):
    good = '{"left_grasp":{"PoS":0.7,"PrS":0.3},"left_object":{"knife":1},"action":{"cut":2,"stir":2},"right_grasp":{"PrS":1},"right_object":{"tofu":1}}\n'
    path = tmp_path / "v.jsonl"
    path.write_text(good)
    (v,) = read_visual_sentences(path)
    assert v.action["cut"] == 0.5
    path.write_text(good + good.replace('"cut":2', '"cut":-2'))
    with pytest.raises(ValidationError, match=r"v.jsonl:2: .*negative"):
        read_visual_sentences(path)


def test_binary_and_missing_files(tmp_path):
    (tmp_path / "b.txt").write_bytes(b"\x00\x01\x02")
    with pytest.raises(MirrorError, match="binary"):
        read_triplets(tmp_path / "b.txt")
    with pytest.raises(MirrorError, match="no such file"):
        read_triplets(tmp_path / "none.txt")


def test_plan_files(tmp_path):
    (tmp_path / "p.json").write_text('{"commands": ["Grasp_PoS(LeftHand, Knife)", "Cut(Knife, Tofu)"], "source": "planned"}')
    assert str(read_plan(tmp_path / "p.json")) == "Grasp_PoS(LeftHand, Knife); Cut(Knife, Tofu)"
    (tmp_path / "q.json").write_text('{"commands": ["Grasp_PoS(LeftHand, Knife)", "Grasp_Zz(LeftHand, Knife)"]}')
    with pytest.raises(MirrorError, match="command 1"):
        read_plan(tmp_path / "q.json")
