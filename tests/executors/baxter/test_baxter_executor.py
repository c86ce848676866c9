"""The registered ``baxter`` executor and ``mirror execute baxter``: options, files, exit codes."""
import json

import pytest

from executors.baxter import BaxterExecutor
from reasoner.cli import main
from reasoner.errors import ExecutionError
from reasoner.observations import Plan
from reasoner.plugins import get_executor

SPEC_EXAMPLE = "Grasp_PoS(LeftHand, Knife); Grasp_PrS(RightHand, Tofu); Cut(Knife, Tofu)"


def test_registered_as_baxter():
    ex = get_executor("baxter")
    assert ex.name == "baxter" and ex.api_version == 1


def test_cli_json_report_and_files(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["execute", "baxter", "--commands", SPEC_EXAMPLE, "--out", str(out), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert rc == 0 and report["success"] is True
    assert [c["command"] for c in report["commands"]] == SPEC_EXAMPLE.split("; ")
    assert all(c["success"] and c["position_error_m"] < 1e-3 and c["duration_s"] > 0 for c in report["commands"])
    assert report["details"]["consequences"] == "DIVIDE(Tofu)"
    log = json.loads((out / "trajectory.json").read_text())
    assert len(log["commands"]) == 3 and len(log["commands"][2]["q"][0]) == 7
    assert len(log["commands"][2]["t"]) == len(log["commands"][2]["q"])
    assert log["final"]["held"] == {"left": "Knife", "right": "Tofu"}
    for name in ("joints.png", "paths.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "arms.gif").exists()   # only on request (gif=true; see the slow test)


def test_cli_failed_command_exits_1(capsys):
    rc = main(["execute", "baxter", "--commands", "Grasp_PoS(LH, Knife); Grasp_PoS(LH, Tofu)", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert rc == 1 and report["success"] is False
    assert report["commands"][1]["success"] is False and "already holds Knife" in report["commands"][1]["reason"]


def test_cli_bad_input_exits_2(tmp_path, capsys):
    bad = tmp_path / "scene.json"
    bad.write_text('{"table": {"center": [0.7, 0], "size": [0.8, 1.6], "top": -0.2}, "objects": [{"name": "Cup"}]}')
    assert main(["execute", "baxter", "--commands", "Grasp_PoS(LH, Cup)", "--scene", str(bad)]) == 2
    err = capsys.readouterr()
    assert "object 'Cup': missing 'size'" in err.err and err.out == ""
    bad.write_text('{"table": ')
    assert main(["execute", "baxter", "--commands", "Grasp_PoS(LH, Cup)", "--scene", str(bad)]) == 2
    assert "not valid JSON" in capsys.readouterr().err
    assert main(["execute", "baxter", "--commands", "Grasp_PoS(LH, Cup)", "--option", "speed=fast"]) == 2
    assert main(["execute", "baxter", "--commands", "Grasp_PoS(LH, Cup)", "--option", "colour=red"]) == 2
    assert main(["execute", "baxter", "--commands", "Grasp_PoS(ThirdHand, Cup)"]) == 2


def test_option_parsing():
    plan = Plan.parse("Grasp_PoS(LH, Knife)")
    with pytest.raises(ExecutionError, match="unknown effector"):
        BaxterExecutor().execute(plan, grippers="left=magnet")
    with pytest.raises(ExecutionError, match="backend=ros only"):
        BaxterExecutor().execute(plan, realtime="false")
    with pytest.raises(ExecutionError, match="unknown backend"):
        BaxterExecutor().execute(plan, backend="gazebo")
    report = BaxterExecutor().execute(plan, grippers="left=parallel", mirror="false")
    assert not report.success and "no vacuum gripper" in report.commands[0].reason
    assert BaxterExecutor().execute(plan, mirror="true").success   # the right arm takes it


def test_plan_file(tmp_path, capsys):
    path = tmp_path / "plan.json"
    path.write_text(Plan.parse(SPEC_EXAMPLE).model_dump_json())
    assert main(["execute", "baxter", str(path)]) == 0
    assert "success: 3/3 commands" in capsys.readouterr().out
