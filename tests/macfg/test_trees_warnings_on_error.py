"""mirror trees: the warnings that explain an error are printed before it (issue 23, F item 10a),
and the lenient error lines name the file."""
from __future__ import annotations

from reasoner.cli import main

STREAM = ("LeftHand Grasp Knife\nRightHand Grasp Carrot\nKnife Julienne Carrot\n"
          "Knife FinishedJulienne Carrot\nRightHand Ungrasp Carrot\n")
WARNED = ("mirror: warning: action 'Julienne' is not in the look-up table; treated as constructive\n"
          "mirror: warning: action 'FinishedJulienne' is not in the look-up table; treated as constructive\n")


def test_warnings_come_before_the_error(tmp_path, capsys):
    path = tmp_path / "tr.txt"
    path.write_text(STREAM)
    for extra in ([], ["--follow"]):
        assert main(["trees", str(path), *extra]) == 2
        err = capsys.readouterr().err
        assert err.startswith(WARNED), err
        assert err[len(WARNED):].startswith(f"mirror: error: {path}: observation 3 (Knife FinishedJulienne Carrot): "
                                            "'Knife' and 'Carrot' are already in one tree")


def test_lenient_errors_name_the_file(tmp_path, capsys):
    path = tmp_path / "tr.txt"
    path.write_text(STREAM)
    for extra in ([], ["--follow"]):
        assert main(["trees", str(path), "--lenient", *extra]) == 1
        err = capsys.readouterr().err
        assert f"mirror: error (lenient, skipped): {path}: observation 3 (Knife FinishedJulienne Carrot)" in err
        assert WARNED.splitlines()[0] in err
