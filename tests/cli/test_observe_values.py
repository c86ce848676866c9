"""`mirror observe` checks what a plugin yields (issue 23, round 7 walkthrough): a plugin yielding
dicts was 'failed after 0 observations: AttributeError: 'dict' object has no attribute
'model_dump_json''; now the message says what it yielded and what a plugin yields."""
import json

from reasoner import plugins
from reasoner.cli import main
from reasoner.observations import Triplet


class _Dicts:
    name, api_version = "yields_dicts", 1

    def observe(self, source, **options):
        yield Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=0, end=0)
        yield {"subject": "Knife", "action": "Cut", "patient": "Tofu"}


def test_a_plugin_yielding_a_dict_is_told_what_a_plugin_yields(capsys):
    plugins.register(_Dicts, "perception")
    assert main(["observe", "yields_dicts", "x"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.strip().splitlines()[-1] == (
        "mirror: error: perception plugin 'yields_dicts' failed after 1 observations: it yielded a dict "
        "(observation 2), not an observation: a perception plugin yields Triplet, VisualSentence or Consequence "
        "values (mirror schema Triplet; reasoner.observations)")
    assert "AttributeError" not in err
    assert main(["observe", "yields_dicts", "x", "--partial"]) == 2
    out, _ = capsys.readouterr()
    assert [json.loads(line)["patient"] for line in out.splitlines()] == ["Knife"]
