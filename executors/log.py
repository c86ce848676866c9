"""The ``log`` executor: records a plan's commands with timing and reports each as done.

It performs no motion; it is the executor for dry runs and for checking what a plan would ask
of a robot. A command no executor can perform (an action without its ``(tool, patient)``:
``reasoner.plugins.command_problem``) is reported failed with that reason, as baxter does. Options: ``out`` (a file to append the log to, JSONL), ``stream`` (a text stream to
print to; default stdout), ``delay_s`` (pause per command, for pacing demos).
"""
from __future__ import annotations

import json
import sys
import time
from typing import Any

from reasoner.errors import ExecutionError
from reasoner.observations import CommandResult, ExecutionReport, Plan
from reasoner.plugins import command_problem


class LogExecutor:
    name = "log"
    api_version = 1

    def execute(self, plan: Plan, stream: Any = None, out: str | None = None, delay_s: float = 0.0,
                **options: Any) -> ExecutionReport:
        if options:
            raise ExecutionError(f"log executor: unknown options {', '.join(sorted(options))} (known: stream, out, delay_s)")
        stream = sys.stdout if stream is None else stream
        results, records = [], []
        t0 = time.perf_counter()
        for i, command in enumerate(plan.commands):
            start = time.perf_counter()
            if delay_s:
                time.sleep(float(delay_s))
            if stream is not False:
                print(f"[{start - t0:8.3f}s] {i + 1:3d}. {command}", file=stream)
            duration = time.perf_counter() - start
            problem = command_problem(command)   # what any executor refuses (baxter's check too)
            results.append(CommandResult(command=str(command), success=problem is None, reason=problem,
                                         duration_s=duration))
            records.append({"index": i, "command": str(command), "t_s": start - t0, "duration_s": duration,
                            **({"success": False, "reason": problem} if problem else {})})
        if out:
            from reasoner.fileio import atomic_write
            atomic_write(out, "".join(json.dumps(r) + "\n" for r in records))
        return ExecutionReport(executor=self.name, commands=tuple(results),
                               details={"source": plan.source, "commands": str(len(results))})
