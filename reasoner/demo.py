"""``make demo``: the richest pipeline the project has, run end to end with a story per stage.

Stages are added as the parts land; each stage prints what it did.
"""
from __future__ import annotations

import sys
from pathlib import Path

from . import plugins
from .observations import Command, Plan

ROOT = Path(__file__).resolve().parent.parent
STREAM = ROOT / "corpora" / "sequences" / "demo_replay.txt"


def _commands_from_triplets(triplets) -> Plan:
    """Observed triplets read as robot commands (grasps default to power-small)."""
    commands = []
    for t in triplets:
        if t.action in ("Grasp", "Ungrasp") and t.subject_is_hand:
            text = f"Grasp_PoS({t.subject}, {t.patient})" if t.action == "Grasp" else f"Ungrasp({t.subject}, {t.patient})"
            commands.append(Command.parse(text))
        elif not t.action.startswith("Finished"):
            commands.append(Command(action=t.action, args=(t.subject, t.patient)))
    return Plan(commands=tuple(commands), source="observed")


def main() -> int:
    print(f"[1/2] perceive: replaying {STREAM.relative_to(ROOT)} with the 'replay' plugin")
    triplets = list(plugins.get_perception("replay").observe(STREAM))
    for t in triplets:
        print(f"      {t}")
    plan = _commands_from_triplets(triplets)
    print(f"[2/2] execute: {len(plan.commands)} commands on the 'log' executor")
    report = plugins.get_executor("log").execute(plan)
    print(f"      {'success' if report.success else 'failed'}: "
          f"{sum(c.success for c in report.commands)}/{len(report.commands)} commands done")
    return 0 if report.success else 1


if __name__ == "__main__":
    sys.exit(main())
