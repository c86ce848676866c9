"""Issue 23 "the first hour", task F items 17 and 19: what a newcomer met in the CLI."""
from __future__ import annotations

import json

from tests.foundation.test_first_hour import run

TRIPLET = {"type": "triplet", "subject": "LeftHand", "action": "Grasp", "patient": "Knife"}
CONSEQUENCE = {"type": "consequence", "kind": "DIVIDE", "objects": ["cucumber"], "start": 3, "end": 5, "score": 0.9}


def test_replay_reads_a_mixed_stream_whatever_its_first_record(capsys, tmp_path):
    untyped = {k: v for k, v in TRIPLET.items() if k != "type"}
    for name, records in (("t_first", [TRIPLET, CONSEQUENCE]), ("c_first", [CONSEQUENCE, TRIPLET]),
                          ("untyped_first", [untyped, CONSEQUENCE])):
        path = tmp_path / f"{name}.jsonl"
        path.write_text("".join(json.dumps(r) + "\n" for r in records))
        code, out, err = run(capsys, "observe", "replay", str(path))
        assert code == 0, (name, err)
        kinds = [json.loads(line).get("type") for line in out.splitlines()]
        assert sorted(kinds) == ["consequence", "triplet"], (name, out)
    # asked for triplets, a consequence is still refused at its line
    code, out, err = run(capsys, "observe", "replay", str(tmp_path / "t_first.jsonl"), "-o", "format=jsonl")
    assert code == 2 and out == "" and "t_first.jsonl:2" in err


def test_unknown_plugin_gets_did_you_mean(capsys, tmp_path):
    code, out, err = run(capsys, "observe", "consequnces", str(tmp_path / "x.avi"))
    assert code == 2 and out == ""
    assert "no perception plugin named 'consequnces' (did you mean 'consequences'?); available:" in err


def test_the_same_distribution_found_twice_is_no_duplicate(monkeypatch):
    from importlib import metadata

    from reasoner import plugins
    real = metadata.entry_points

    def twice(group):   # the installed metadata and a stale mirror.egg-info, both on sys.path
        eps = list(real(group=group))
        return eps + [ep for ep in eps if ep.dist is not None and ep.dist.name == "mirror"]

    monkeypatch.setattr(plugins.metadata, "entry_points", twice)
    import warnings
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        infos = plugins.Registry().infos()
    messages = [str(w.message) for w in caught]
    # the test package's own 'replay' is still a duplicate, and its warning names which one is skipped
    assert any("mirror-testplugin:mirror_testplugin.good:Countdown is a duplicate of "
               "mirror:perception_plugins.replay:ReplayPlugin" in m for m in messages), messages
    assert not any(m.count("mirror:perception_plugins") == 2 for m in messages), messages
    assert [i.origin for i in infos if i.name == "replay" and i.status == "skipped"] == [
        "mirror-testplugin:mirror_testplugin.good:Countdown"]


def test_register_under_an_installed_name_warns():
    import warnings

    import pytest

    from reasoner import plugins

    class Lab:
        name, api_version = "lab", 1

        def observe(self, source, **options):
            yield from ()

    reg = plugins.Registry()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg.infos()   # the test package's duplicates warn on discovery
    with pytest.warns(RuntimeWarning, match=r"perception plugin 'lab' added by register\(\) replaces the installed "
                                            r"one \(mirror:perception_plugins.pipelines.lab:LabPipeline\)"):
        reg.register(Lab, "perception")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        reg.register(Lab, "perception")   # replacing one's own registration again is not news


def test_synth_refuses_an_unknown_video_suffix_and_suggests_a_kind(capsys, tmp_path):
    code, out, err = run(capsys, "synth", "kitchen", str(tmp_path / "k.mp5"))
    assert code == 2 and out == ""
    assert "k.mp5: unknown video suffix .mp5 (.avi, .mp4, .mkv; a path without a suffix is a folder" in err
    assert list(tmp_path.iterdir()) == []   # nothing written (it was a folder of 120 PNGs)
    code, out, err = run(capsys, "synth", "kitchn", str(tmp_path / "k.avi"))
    assert code == 2 and "unknown scene kind 'kitchn'; did you mean 'kitchen'?" in err
    assert list(tmp_path.iterdir()) == []


def test_hands_help_says_mediapipe_only_sides_are_mediapipes(capsys):
    code, out, _ = run(capsys, "hands", "--help")
    assert code == 0
    text = " ".join(out.split())
    assert "no body pose either, so each hand's side is MediaPipe's handedness alone" in text


def test_a_plugin_that_fails_to_import_is_said_once(capsys):
    import warnings

    from reasoner import plugins
    reg = plugins.Registry()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg.infos()   # the test package's duplicates warn on discovery
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # no warning repeating what the error says
        try:
            reg.get("perception", "countdown_broken")
        except plugins.PluginError as exc:
            message = str(exc)
    assert message.startswith("no perception plugin named 'countdown_broken' (it was skipped: failed to import: "
                              "ImportError: this plugin needs the 'frobnicate' package")
    assert "did you mean" not in message   # the name is right; the plugin is broken
    assert [i.name for i in reg.infos() if i.status == "skipped" and i.name == "countdown_broken"] == ["countdown_broken"]
