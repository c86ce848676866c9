"""Working test plugins: a perception plugin that counts down, an executor that fails on demand."""
from reasoner.observations import CommandResult, ExecutionReport, Triplet


class Countdown:
    """Yields n triplets ``LeftHand Grasp object_<i>``; with ``fail_at`` it raises mid-stream."""
    name = "countdown"
    api_version = 1

    def observe(self, source, n=3, fail_at=None, **options):
        for i in range(int(n)):
            if fail_at is not None and i == int(fail_at):
                raise RuntimeError(f"sensor unplugged at observation {i}")
            yield Triplet(subject="LeftHand", action="Grasp", patient=f"object_{i:03d}", start=i, end=i)


class OldApi(Countdown):
    name = "countdown_oldapi"
    api_version = 0


class FlakyExecutor:
    """Succeeds on every command except those whose action is ``fail_on``; later ones are refused."""
    name = "flaky"
    api_version = 1

    def execute(self, plan, fail_on="Cut", **options):
        results, failed = [], False
        for c in plan.commands:
            if failed:
                results.append(CommandResult(command=str(c), success=False, reason="not run: an earlier command failed"))
            elif c.action == fail_on:
                failed = True
                results.append(CommandResult(command=str(c), success=False, reason=f"{fail_on} is not supported"))
            else:
                results.append(CommandResult(command=str(c), success=True))
        return ExecutionReport(executor=self.name, commands=tuple(results))
