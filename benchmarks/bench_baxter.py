"""Baxter executor benchmark: FK agreement with the DH table, batched IK on random reachable
poses (ours: pytorch-kinematics PseudoInverseIK; peer: ikpy's scipy solver), and the twelve
command triples of SPEC §3's kind in simulation with their plots.

    python benchmarks/bench_baxter.py [--n 1000] [--batch 100] [--peer-n 50] [--out DIR] [--quick]
                                      [--sections fk,ik,triples]

Prints our time, the peer's time, the ratio and the peak memory (ru_maxrss).
"""
from __future__ import annotations

import argparse
import json
import resource
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from executors.baxter.scene import spec_triples  # noqa: E402

TRIPLES = spec_triples()


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def peer_chain(side: str):
    from ikpy.chain import Chain
    from executors.baxter.model import URDF_PATH
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = ["base"] if side == "left" else ["base", "right_torso_arm_mount", "right_arm_mount", "right_s0"]
        return Chain.from_urdf_file(str(URDF_PATH), base_elements=base,
                                    active_links_mask=[False, False] + [True] * 7 + [False, False])


def bench_fk(robot, n: int) -> None:
    from executors.baxter.model import dh_forward
    print("== FK: URDF (pytorch-kinematics) vs the standard DH table of BAXTER.md")
    rng = np.random.default_rng(0)
    for side in ("left", "right"):
        arm = robot.arm(side)
        q = rng.uniform(arm.low, arm.high, size=(n, 7))
        t = time.perf_counter()
        hand = arm.link_poses(q)[f"{side}_hand"]
        ours = time.perf_counter() - t
        t = time.perf_counter()
        dh = dh_forward(side, q)
        peer = time.perf_counter() - t
        err = np.linalg.norm(hand[:, :3, 3] - dh[:, :3, 3], axis=1)
        print(f"  {side}: {n} random joint vectors, max position error {err.max():.2e} m "
              f"(mean {err.mean():.2e}); ours {ours:.3f} s batched, numpy DH loop {peer:.3f} s, ratio {ours / peer:.2f}")


def bench_ik(robot, n: int, batch: int, peer_n: int, retries: int) -> dict:
    from executors.baxter import ik
    from executors.baxter.model import NEUTRAL
    print(f"== IK: {n} random reachable poses per arm (FK of uniform joint vectors), batches of {batch}, "
          f"{retries} starts, tolerance {ik.POS_TOL} m / {ik.ROT_TOL} rad")
    out = {}
    for side in ("left", "right"):
        arm = robot.arm(side)
        rng = np.random.default_rng(1 if side == "left" else 2)
        q = rng.uniform(arm.low, arm.high, size=(n, 7))
        targets = arm.fk(q)
        oks, pos, rot, times = [], [], [], []
        for s in range(0, n, batch):
            t = time.perf_counter()
            res = ik.solve(arm, targets[s:s + batch], None, retries=retries, continuous=False, rng=s)
            times.append(time.perf_counter() - t)
            oks.append(res.ok)
            pos.append(res.pos_err)
            rot.append(res.rot_err)
        ok, pos, rot = np.concatenate(oks), np.concatenate(pos), np.concatenate(rot)
        per_pose = sum(times) / n
        print(f"  {side}: success {ok.mean() * 100:.1f}% ({ok.sum()}/{n}); solved poses: position error "
              f"median {np.median(pos[ok]):.2e} m, 95th {np.percentile(pos[ok], 95):.2e} m; rotation error "
              f"median {np.median(rot[ok]):.2e} rad, 95th {np.percentile(rot[ok], 95):.2e} rad; "
              f"{np.mean(times):.2f} s per batch of {batch} (min {min(times):.2f}, max {max(times):.2f})")
        out[side] = {"success": float(ok.mean()), "pos_median": float(np.median(pos[ok])),
                     "pos_p95": float(np.percentile(pos[ok], 95)), "rot_median": float(np.median(rot[ok])),
                     "rot_p95": float(np.percentile(rot[ok], 95)), "s_per_batch": float(np.mean(times))}
        try:
            chain = peer_chain(side)
        except ImportError:
            print("  peer: ikpy is not installed (pip install ikpy); skipped")
            continue
        k = min(peer_n, n)
        t = time.perf_counter()
        peer_ok = 0
        start = np.r_[0.0, 0.0, NEUTRAL, 0.0, 0.0]
        for i in range(k):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sol = chain.inverse_kinematics_frame(targets[i], initial_position=start, orientation_mode="all")
            T = chain.forward_kinematics(sol)
            rel = targets[i, :3, :3].T @ T[:3, :3]
            r = np.arccos(np.clip((np.trace(rel) - 1) / 2, -1, 1))
            inside = np.all((sol[2:9] >= arm.low - 1e-9) & (sol[2:9] <= arm.high + 1e-9))
            peer_ok += bool(np.linalg.norm(T[:3, 3] - targets[i, :3, 3]) <= ik.POS_TOL and r <= ik.ROT_TOL and inside)
        peer_time = (time.perf_counter() - t) / k
        print(f"  peer ikpy 4 (scipy, one pose at a time, from neutral): success {peer_ok / k * 100:.1f}% "
              f"on the first {k}; {peer_time * 1e3:.1f} ms per pose vs ours {per_pose * 1e3:.1f} ms per pose "
              f"(batched); ratio ours/peer {per_pose / peer_time:.2f}")
    return out


def bench_triples(out: Path | None) -> list:
    from executors.baxter import BaxterExecutor
    from reasoner.observations import Plan
    print("== the twelve command triples on the default kitchen (simulation, each on a fresh scene)")
    rows = []
    t_all = time.perf_counter()
    for i, text in enumerate(TRIPLES, 1):
        t = time.perf_counter()
        folder = None if out is None else out / f"triple_{i:02d}"
        report = BaxterExecutor().execute(Plan.parse(text), out=None if folder is None else str(folder))
        wall = time.perf_counter() - t
        marks = " ".join(("ok" if c.success else "FAIL") for c in report.commands)
        print(f"  {i:2d}. {text}\n      {marks}  sim time {sum(c.duration_s for c in report.commands):.1f} s, "
              f"planning wall {wall:.1f} s, max error {max((c.position_error_m or 0) for c in report.commands):.1e} m, "
              f"{report.details.get('consequences', '')}")
        for c in report.commands:
            if not c.success:
                print(f"      {c.command}: {c.reason}")
        rows.append({"triple": text, "commands": [c.model_dump() for c in report.commands]})
    total = sum(len(r["commands"]) for r in rows)
    good = sum(c["success"] for r in rows for c in r["commands"])
    print(f"  {good}/{total} commands succeeded; {time.perf_counter() - t_all:.1f} s wall in all")
    if out is not None:
        (out / "triples.json").write_text(json.dumps(rows, indent=1))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--batch", type=int, default=100)
    ap.add_argument("--retries", type=int, default=10)
    ap.add_argument("--peer-n", type=int, default=50)
    ap.add_argument("--fk-n", type=int, default=10000)
    ap.add_argument("--out", type=Path, default=None, help="folder for the triples' logs and plots")
    ap.add_argument("--quick", action="store_true", help="small sizes (make bench)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--sections", default="fk,ik,triples", help="comma-separated: fk, ik, triples")
    args = ap.parse_args(argv)
    import torch
    torch.set_num_threads(args.threads)
    if args.quick:
        args.n, args.peer_n, args.fk_n = 200, 10, 2000
    from executors.baxter.model import load_robot
    robot = load_robot()
    sections = set(args.sections.split(","))
    if "fk" in sections:
        bench_fk(robot, args.fk_n)
    if "ik" in sections:
        bench_ik(robot, args.n, args.batch, args.peer_n, args.retries)
    if "triples" in sections:
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
        bench_triples(args.out)
    print(f"peak memory (max RSS): {peak_mb():.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
