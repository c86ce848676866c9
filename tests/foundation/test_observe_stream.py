"""``mirror observe --stream``: observations printed as the plugin yields them (issue 23 §5)."""
from pathlib import Path

import pytest

from reasoner import cli_core
from reasoner.cli import main
from reasoner.errors import PerceptionError
from reasoner.observations import Triplet

BREAD = str(Path(__file__).resolve().parents[2] / "corpora" / "sequences" / "bread.txt")


def test_stream_prints_the_same_lines(capsys):
    assert main(["observe", "replay", BREAD]) == 0
    whole = capsys.readouterr().out
    assert main(["observe", "replay", BREAD, "--stream"]) == 0
    assert capsys.readouterr().out == whole and whole.count("\n") > 3


class _Failing:
    """A plugin that yields two observations and then finds bad input."""

    def observe(self, source, **options):
        yield Triplet(subject="LeftHand", action="Grasp", patient="Bread", start=0, end=0)
        yield Triplet(subject="Knife", action="Cut", patient="Bread", start=1, end=1)
        raise PerceptionError("frame 2 cannot be read", source=str(source))


def test_stream_keeps_what_was_printed_and_says_so(monkeypatch, capsys):
    monkeypatch.setattr(cli_core.registry, "get_perception", lambda name: _Failing())
    with pytest.raises(PerceptionError):
        cli_core.cmd_observe(type("A", (), {"plugin": "x", "option": [], "source": "v.mp4", "stream": True,
                                            "partial": False})())
    out, err = capsys.readouterr()
    assert out.count("\n") == 2 and '"Cut"' in out
    assert "2 observations were printed before the error" in err
    with pytest.raises(PerceptionError):
        cli_core.cmd_observe(type("A", (), {"plugin": "x", "option": [], "source": "v.mp4", "stream": False,
                                            "partial": False})())
    assert capsys.readouterr().out == ""  # without --stream nothing reaches stdout on an error


class _Tty:
    """A stream that says it is a terminal and records what is written."""

    def __init__(self):
        self.text = ""

    def isatty(self):
        return True

    def write(self, s):
        self.text += s

    def flush(self):
        pass


def test_a_terminal_gets_the_stream_as_found(monkeypatch):
    monkeypatch.setattr(cli_core.registry, "get_perception", lambda name: _Failing())
    out, err = _Tty(), _Tty()
    monkeypatch.setattr(cli_core.sys, "stdout", out)
    monkeypatch.setattr(cli_core.sys, "stderr", err)
    with pytest.raises(PerceptionError):
        cli_core.cmd_observe(type("A", (), {"plugin": "x", "option": [], "source": "v.mp4", "stream": False,
                                            "partial": False})())
    assert out.text.count("\n") == 2                  # streamed without --stream: stdout is a terminal
    assert "\r\x1b[K" in err.text and "2 observations were printed before the error" in err.text
