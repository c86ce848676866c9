"""``make demo``: from nothing to a robot imitating a goal, with a story per stage and a report.

1. generate a kitchen video with hands (the synthetic scene generator, seeded);
2. perceive it: the ``lab`` pipeline (hands, grasps, objects, actions → triplets) and the
   ``consequences`` plugin (object-centric events, overlay frames);
3. parse the triplets into MACFG trees and CCG meanings;
4. deduce the final state with the axioms, hidden facts with their reasons;
5. state the goal the person reached and plan it for the robot with *different objects*
   (imitating the goal, not the movement);
6. execute the plan on the simulated Baxter;
and write ``demo-out/index.html`` (offline) with every stage.

Plugins are reached through the registry and the ``mirror.generators`` entry points, as any
other host would; the reasoner imports no plugin code.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from importlib import metadata
from pathlib import Path

from . import plugins
from . import report as rp
from .errors import MirrorError, PluginError
from .observations import Consequence, Triplet

ROOT = Path(__file__).resolve().parent.parent
# what the person had in the scene, and what the robot has instead (imitating the goal)
SCENE_FACTS = ("on_top(cucumber,board)",)
SUBSTITUTE = {"cucumber": "tomato", "board": "plate"}


class Story:
    """Prints one line per stage (and the details under it) unless quiet."""

    def __init__(self, quiet: bool):
        self.quiet, self.t0, self.n = quiet, time.perf_counter(), 0

    def stage(self, text: str) -> None:
        self.n += 1
        if not self.quiet:
            print(f"[{self.n}/6 {time.perf_counter() - self.t0:6.1f}s] {text}", flush=True)

    def say(self, text: str) -> None:
        if not self.quiet:
            print(f"             {text}", flush=True)


def generator(name: str):
    """A scene generator registered under ``mirror.generators``."""
    eps = {ep.name: ep for ep in metadata.entry_points(group="mirror.generators")}
    if name not in eps:
        raise PluginError(f"no scene generator {name!r} (install mirror[perception]); known: {', '.join(sorted(eps)) or 'none'}")
    return eps[name].load()


def with_partners(truth: list[Triplet]) -> list[Triplet]:
    """The ground truth plus each tool action's destructive partner at its end frame (the
    generator lists ``Knife Cut Cucumber``; the on-line parser also needs ``FinishedCut``)."""
    from .macfg import default_action_table
    table, out = default_action_table(), []
    for t in truth:
        out.append(t)
        partner = table.destructive_of(t.action) if not t.subject_is_hand else None
        if partner:
            end = t.end if t.end is not None else t.start
            out.append(t.model_copy(update={"action": partner, "start": end, "end": end}))
    return out


def triplet_scores(found: list[Triplet], truth: list[Triplet], tolerance: int = 15) -> tuple[int, int, int]:
    """(correct, found, true): a found triplet is correct when a true one has the same words and
    either both are instants within ``tolerance`` frames or their frame spans overlap (each true
    triplet matched once)."""
    def close(t: Triplet, u: Triplet) -> bool:
        ts, te = t.start or 0, t.end if t.end is not None else (t.start or 0)
        us, ue = u.start or 0, u.end if u.end is not None else (u.start or 0)
        if ts == te and us == ue:
            return abs(ts - us) <= tolerance
        return ts <= ue and us <= te

    unused = list(truth)
    correct = 0
    for t in found:
        for u in unused:
            if (t.subject, t.action, t.patient) == (u.subject, u.action, u.patient) and close(t, u):
                unused.remove(u)
                correct += 1
                break
    return correct, len(found), len(truth)


EXACT_M = 1e-9  # an end-effector error below this is floating-point noise of the simulation


def error_text(position_error_m: float | None) -> str:
    """The end-effector error as the report shows it: "exact in simulation" for rounding noise."""
    if position_error_m is None:
        return ""
    if position_error_m < EXACT_M:
        return f"exact in simulation ({position_error_m:.0e} m: floating-point rounding)"
    return f"{position_error_m:.2e}"


def plan_tree_steps(commands, forests) -> list[tuple[str, list]]:
    """The plan as the tree sequence a person doing it would produce: (the observed triplet, the
    forest after it) per step, so every command (``Cut(knife, tomato)``) is drawn, not only the
    final forest (where the hands have let go and the trees have fallen apart)."""
    from .macfg import triplets_from_commands
    triplets = triplets_from_commands(commands)
    return [(str(t), [tree.strip_ids() for tree in f]) for t, f in zip(triplets, forests)]


def during(event, triplets) -> list[str]:
    """The tool actions (subject not a hand) whose frames overlap ``event``'s: what it happened
    during (the consequences plugin names its segments o1, o2, ...; the lab pipeline names the
    objects it recognised)."""
    es, ee = event.start or 0, event.end if event.end is not None else (event.start or 0)
    out = []
    for t in triplets:
        ts, te = t.start or 0, t.end if t.end is not None else (t.start or 0)
        if not t.subject_is_hand and ts <= ee and es <= te:
            out.append(str(t))
    return out


def event_text(event, triplets) -> str:
    """A consequence event with the tool action it happened during: ``DIVIDE(o4, o5) during Knife Cut
    Cucumber``."""
    context = during(event, triplets)
    return str(event) + (f" during {'; '.join(context)}" if context else "")


def _let_go(forest) -> bool:
    """Whether a final forest is the objects as separate leaves (the hands have let go)."""
    return len(forest) > 0 and all(t.is_preterminal for t in forest)


def _lower(word: str) -> str:
    return word[:1].lower() + word[1:]


def run(out: Path, seed: int = 3, quiet: bool = False) -> int:
    from .mind import Mind
    story = Story(quiet)
    out.mkdir(parents=True, exist_ok=True)
    cache = ROOT / ".mirror-cache"
    video = out / "kitchen.avi"
    timings = {}

    # 1. generate ------------------------------------------------------------------------
    story.stage("generate: a kitchen video with two hands, a knife and a cucumber")
    t = time.perf_counter()
    truth = generator("kitchen")(video, seed=seed)
    timings["generate"] = time.perf_counter() - t
    story.say(f"{video.name}: {truth.frames} frames {truth.size[0]}x{truth.size[1]} at {truth.fps:g} fps, seed {seed}; "
              f"ground truth: {len(truth.triplets)} triplets, {len(truth.events)} consequence events")

    # 2. perceive ------------------------------------------------------------------------
    story.stage("perceive: the 'lab' pipeline (hands → grasps → objects → actions) and 'consequences'")
    t = time.perf_counter()
    mind = Mind()
    episode = mind.observe(video, plugin="lab", init=SCENE_FACTS, cache=str(cache))
    frames_dir = out / "frames"
    # debug_dir only adds the overlays: the events are those of `mirror observe consequences VIDEO`
    events = sorted((c for c in plugins.get_perception("consequences").observe(str(video), debug_dir=str(frames_dir))
                     if isinstance(c, Consequence)), key=lambda c: (c.start or 0, c.end or 0))
    timings["perceive"] = time.perf_counter() - t
    correct, found, true = triplet_scores(list(episode.triplets), with_partners(list(truth.triplets)))
    for trip in episode.triplets:
        story.say(f"frame {trip.start:3d}–{trip.end:3d}  {trip}")
    story.say(f"triplets vs ground truth: {correct}/{found} correct (precision {correct / max(found, 1):.0%}), "
              f"{correct}/{true} found (recall {correct / max(true, 1):.0%}); {len(events)} consequence events")

    # 3. trees and meanings ------------------------------------------------------------------
    story.stage("parse: MACFG trees over time and CCG meanings of the actions")
    for trip, meaning in zip(episode.triplets, episode.semantics):
        if meaning is not None:
            story.say(f"{trip}  ⇒  {meaning}")
    last = episode.forests[-1] if episode.forests else None
    story.say(f"final forest: {last if last is not None else '(empty)'}"
              + (" (the hands have let go: every object is a tree of its own)"
                 if last is not None and _let_go(last) else ""))

    # 4. deduce --------------------------------------------------------------------------
    story.stage("deduce: the final state under the axioms (scene knowledge: " + ", ".join(SCENE_FACTS) + ")")
    final = episode.final
    for fact in final.facts:
        story.say(str(fact))

    # 5. plan ----------------------------------------------------------------------------
    patient = next((_lower(t.patient) for t, m in zip(episode.triplets, episode.semantics) if m is not None), "cucumber")
    reached = [f for f in final.all if patient in f and not f.startswith(("holding(", "moved("))]
    goal_facts = []
    for f in reached:
        for a, b in SUBSTITUTE.items():
            f = f.replace(a, b)
        goal_facts.append(f)
    if not goal_facts:
        raise MirrorError("the person reached no goal the demo can imitate (perception found no action with effects)")
    goal = " & ".join(sorted(goal_facts))
    story.stage(f"plan: the person reached {' & '.join(sorted(reached))}; the robot, with other objects: {goal}")
    t = time.perf_counter()
    objects = sorted({"knife"} | {w for f in goal_facts for w in f.replace("(", ",").replace(")", "").split(",")[1:]})
    outcome = mind.plan(goal, objects=objects, time_limit=60)
    timings["plan"] = time.perf_counter() - t
    for i, c in enumerate(outcome.plan.commands, 1):
        story.say(f"{i}. {c}")

    # 6. execute -------------------------------------------------------------------------
    story.stage("execute: the plan on the simulated Baxter")
    t = time.perf_counter()
    robot_dir = out / "robot"
    try:
        report = mind.execute(outcome, executor="baxter", out=str(robot_dir))
    except PluginError as exc:
        raise PluginError(f"{exc.message} (the demo needs mirror[baxter])") from None
    timings["execute"] = time.perf_counter() - t
    for c in report.commands:
        story.say(f"{'ok  ' if c.success else 'FAIL'} {c.command}  {c.duration_s:.1f}s simulated"
                  + (f"  ({c.reason})" if c.reason else ""))

    page = write_demo_report(out, truth, episode, events, frames_dir, goal, reached, outcome, report, robot_dir,
                             (correct, found, true), timings)
    story.say(f"report: {page}")
    if not quiet:
        print(f"done in {time.perf_counter() - story.t0:.1f} s: {'all commands succeeded' if report.success else 'a command failed'}")
    return 0 if report.success else 1


def write_demo_report(out, truth, episode, events, frames_dir, goal, reached, outcome, report, robot_dir,
                      scores, timings) -> Path:
    sections = []
    # key frames: one per triplet, plus the frame of each consequence event
    keys = sorted({t.start for t in episode.triplets if t.start is not None} |
                  {e.start for e in events if e.start is not None})
    figs = []
    for f in keys:
        path = frames_dir / f"frame_{f:05d}.png"
        if path.exists():
            what = ([str(t) for t in episode.triplets if t.start == f]
                    + [event_text(e, episode.triplets) for e in events if e.start == f])
            figs.append(rp.image(path, out, f"frame {f}: " + "; ".join(what), width=240))
    timeline_png = next(iter(sorted(frames_dir.glob("*timeline*.png"))), None) if frames_dir.exists() else None
    body = f'<div class="frames">{"".join(figs)}</div>'
    body += f"<p>Overlays: tracked segments, sample points and fixations drawn by the consequences plugin. Video: <code>{rp.esc(Path(truth.video or 'kitchen.avi').name)}</code>.</p>"
    sections.append(rp.Section("frames", "Key frames", body))

    rows = [("triplets (lab)", [(t.start or 0, t.end or t.start or 0, f"{t.subject} {t.action} {t.patient}") for t in episode.triplets]),
            ("consequences", [(e.start or 0, e.end or e.start or 0, event_text(e, episode.triplets)) for e in events]),
            ("ground truth", [(t.start or 0, t.end or t.start or 0, str(t)) for t in with_partners(list(truth.triplets))])]
    correct, found, true = scores
    body = rp.timeline_svg(rows, truth.frames)
    body += f"<p>Triplets against the generator's ground truth (±15 frames): {correct} of {found} correct, {correct} of {true} found.</p>"
    body += (f"<p>Consequence events: {len(events)} detected, {len(truth.events)} in the ground truth. The "
             f"consequences plugin works on tracked segments of its own (named o1, o2, … by the tracker, not by "
             f"the objects the lab pipeline recognised); each event is shown with the tool action it happened "
             f"during. It reports every change it measures — a segment split or merged by the tracker, a hand "
             f"moving an object — so it can find more events than the scene's scripted consequences"
             f"{'' if len(events) <= len(truth.events) else ' (here ' + str(len(events) - len(truth.events)) + ' more)'}.</p>")
    if timeline_png is not None:
        body += rp.image(timeline_png, out, "measures of the consequence detector over time")
    sections.append(rp.Section("timeline", "Timeline of grasps, actions and consequences", body))

    steps = "".join(f'<div class="step"><p>after observation {i}: <code>{rp.esc(t)}</code></p>{rp.forest_svg(list(f))}</div>'
                    for i, (t, f) in enumerate(zip(episode.triplets, episode.forests), 1))
    steps += ("<p>When the last <code>Ungrasp</code> lets go, the trees fall apart: the final forest is the "
              "objects as separate leaves (nothing is held, nothing is being acted on).</p>")
    sections.append(rp.Section("trees", "MACFG tree sequence", steps))

    meanings = [(str(t), str(m)) for t, m in zip(episode.triplets, episode.semantics) if m is not None]
    sections.append(rp.Section("semantics", "Meanings (CCG, typed λ-calculus)", rp.table(["triplet", "meaning"], meanings)))

    facts = [(rp.raw(f'<span class="{f.kind}">{rp.esc(f.fact)}</span>'), f.kind,
              f"{f.axiom}: {', '.join(f.because)}" if f.kind == "hidden" else (f"step {f.step}" if f.step is not None else "scene"))
             for f in episode.final.facts]
    body = rp.table(["fact", "kind", "reason"], facts)
    body += f"<p>Scene knowledge given to the reasoner: <code>{rp.esc(', '.join(SCENE_FACTS))}</code>.</p>"
    sections.append(rp.Section("deduction", "Final state and hidden consequences", body))

    body = (f"<p>The person reached <code>{rp.esc(' & '.join(sorted(reached)))}</code>. The robot imitates the goal with "
            f"other objects: <code>{rp.esc(goal)}</code> ({outcome.steps} steps, optimal: {outcome.optimal}).</p>")
    body += "<ol>" + "".join(f"<li><code>{rp.esc(c)}</code></li>" for c in outcome.plan.commands) + "</ol>"
    if outcome.forests:
        last = outcome.forests[-1]
        body += ("<p>The plan as the trees a person performing it would produce, step by step (a tool action "
                 "is followed by its end, e.g. <code>FinishedCut</code>, which splits its tree again"
                 + ("; at the end the hands have let go, so the final forest is the objects as separate leaves"
                    if _let_go(last) else "") + "):</p>")
        body += "".join(f'<div class="step"><p>{i}. <code>{rp.esc(t)}</code></p>{rp.forest_svg(f)}</div>'
                        for i, (t, f) in enumerate(plan_tree_steps(outcome.plan.commands, outcome.forests), 1))
    sections.append(rp.Section("plan", "Plan for the robot", body))

    rows = [(c.command, "ok" if c.success else "failed", f"{c.duration_s:.1f}", error_text(c.position_error_m),
             c.reason or "") for c in report.commands]
    body = rp.table(["command", "result", "simulated s", "end-effector error (m)", "reason"], rows)
    for name, caption in (("joints.png", "joint angles over time"), ("paths.png", "end-effector paths over the table, from above")):
        if (robot_dir / name).exists():
            body += rp.image(robot_dir / name, out, caption, width=520)
    sections.append(rp.Section("robot", "Execution on the simulated Baxter", body))

    sections.append(rp.Section("timings", "Timings (this run)", rp.table(["stage", "seconds"], [(k, f"{v:.1f}") for k, v in timings.items()])))
    intro = ("A synthetic kitchen video was perceived, parsed into action trees and meanings, reasoned about, "
             "and its goal planned and executed by a simulated Baxter with other objects. Every figure on this page "
             "was computed in this run.")
    return rp.write_report(out / "index.html", "mirror: from watching to doing", intro, sections)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="mirror demo", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="demo-out")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    try:
        return run(Path(args.out), seed=args.seed, quiet=args.quiet)
    except MirrorError as exc:
        print(f"mirror demo: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
