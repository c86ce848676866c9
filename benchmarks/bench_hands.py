"""Benchmarks and evidence for the hands / grasp / objects / pipelines part (issue 9).

Prints, per stage: our time, the peer's time (where there is a peer: the HoG+BoW+SVM baseline
for the CNNs), their ratio, throughput and peak memory (ru_maxrss); and the accuracy figures the
issue asks for. ``--quick`` shrinks every size for a smoke run. Figures (confusion matrices)
go to ``bench-out/hands/``. Every number is measured in this run on this machine (CPU).
"""
from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def line(name: str, ours: float, peer: float | None = None, extra: str = "") -> None:
    ratio = f"{ours / peer:7.2f}" if peer else "      -"
    peer_s = f"{peer:9.3f}s" if peer else "        -"
    print(f"{name:<44} ours {ours:9.3f}s  peer {peer_s}  ratio {ratio}  peak {peak_mb():7.1f} MB  {extra}")


def bench_skeleton(q: bool) -> None:
    from reasoner.observations import SkeletonGrasp as S
    from perception_plugins.hands.events import grasp_events
    from perception_plugins.hands.poses import SKELETON_POSTURES, PoseNoise, generate_poses, generate_sequence
    from perception_plugins.hands.skeleton import arch_features, default_skeleton_model, fit_skeleton_classifier
    print("\n== skeleton grasp classifier (generated poses; train seed 0, test seed 99) ==")
    for dims, rot in ((3, 180.0), (2, 40.0)):
        noise = PoseNoise(max_rotation_deg=rot)
        kp, y = generate_poses(SKELETON_POSTURES, 100 if q else 400, seed=0, dims=dims, noise=noise)
        t = time.perf_counter()
        model = fit_skeleton_classifier(kp, y)
        fit_s = time.perf_counter() - t
        kt, yt = generate_poses(SKELETON_POSTURES, 100 if q else 500, seed=99, dims=dims, noise=noise)
        t = time.perf_counter()
        pred = model.predict(kt)
        pred_s = time.perf_counter() - t
        acc = np.mean([p == l for p, l in zip(pred, yt)])
        per = {g.value: np.mean([p == l for p, l in zip(pred, yt) if l == g]) for g in S}
        line(f"skeleton fit ({dims}-D, {len(kp)} poses)", fit_s)
        line(f"skeleton predict ({dims}-D, {len(kt)} poses)", pred_s, extra=f"{len(kt) / pred_s:,.0f} poses/s")
        print(f"   {dims}-D accuracy {acc:.1%}; per type " + ", ".join(f"{k} {v:.1%}" for k, v in per.items()))
    model = default_skeleton_model(3)
    errs, missed, extra, n_true = [], 0, 0, 0
    for seed in range(5 if q else 30):
        segs = [(S.REST, 20), (S.FIRM, 30), (S.REST, 15), (S.DELICATE, 25), (S.REST, 15), (S.EXTENSION, 20), (S.REST, 10)]
        seq = generate_sequence(segs, seed=seed)
        got = [(e.frame, e.kind) for e in grasp_events(model.predict(seq.keypoints), S.REST)]
        n_true += len(seq.events)
        used = set()
        for f, k in seq.events:
            cands = [(abs(g - f), i) for i, (g, kk) in enumerate(got) if kk == k and i not in used and abs(g - f) <= 10]
            if cands:
                d, i = min(cands)
                used.add(i)
                errs.append(d)
            else:
                missed += 1
        extra += len(got) - len(used)
    print(f"   events on generated sequences: {n_true} true, {missed} missed, {extra} spurious; "
          f"timing error mean {np.mean(errs):.2f} frames, median {np.median(errs):.0f}, max {np.max(errs)}")


def bench_trajectory(q: bool) -> None:
    from perception_plugins.hands.trajectory import fit_action_classifier, generated_action_set
    print("\n== trajectory action features (30-d) + RBF SVM (generated 3-D tracks) ==")
    x, y = generated_action_set(n_per_action=20 if q else 60, seed=0)
    t = time.perf_counter()
    clf = fit_action_classifier(x, y)
    line("action SVM fit", time.perf_counter() - t)
    xt, yt = generated_action_set(n_per_action=10 if q else 40, seed=1)
    pred = np.array(clf.predict(xt))
    yt = np.array(yt)
    print(f"   accuracy {np.mean(pred == yt):.1%}; per action " +
          ", ".join(f"{a} {np.mean(pred[yt == a] == a):.0%}" for a in clf.actions))


def bench_cnns(q: bool, out: Path) -> None:
    from perception_plugins.grasp.cnn import evaluate_cnn, evaluate_labels, plot_confusion, train_cnn
    from perception_plugins.grasp.hog_baseline import train_hog_bow_svm
    from perception_plugins.grasp.patches import (grasp_classes, object_classes, render_hand_patches,
                                                  render_object_patches)
    print("\n== CNNs vs HoG+BoW+SVM on the same rendered split (train seed 0, test seed 1) ==")
    specs = [("grasp7", "image7", 64, 40 if q else 250, 10 if q else 60, 2 if q else 8),
             ("grasp6", "robot6", 32, 40 if q else 300, 10 if q else 60, 2 if q else 12),
             ("object48", None, 32, 6 if q else 40, 2 if q else 10, 2 if q else 10)]
    for arch, tax, size, n_train, n_test, epochs in specs:
        if tax:
            x, y = render_hand_patches(tax, n_train, size=size, seed=0)
            xt, yt = render_hand_patches(tax, n_test, size=size, seed=1)
            classes = grasp_classes(tax)
        else:
            x, y = render_object_patches(n_train, seed=0)
            xt, yt = render_object_patches(n_test, seed=1)
            classes = object_classes()
        model = train_cnn(arch, x, y, classes=classes, epochs=epochs, batch_size=32, lr=0.03, seed=0)
        ev = evaluate_cnn(model, xt, yt)
        t = time.perf_counter()
        model.predict_proba(xt)
        infer = time.perf_counter() - t
        t = time.perf_counter()
        hog = train_hog_bow_svm(x, y)
        hog_s = time.perf_counter() - t
        hv = evaluate_labels(yt, hog.predict(xt), classes)
        line(f"{arch} train ({len(x)} patches, {epochs} epochs) vs HoG", model.train_seconds, hog_s)
        line(f"{arch} CPU inference ({len(xt)} patches)", infer, extra=f"{len(xt) / infer:,.0f} patches/s")
        print(f"   {arch}: CNN accuracy {ev.accuracy:.1%} (macro P {ev.macro_precision:.1%} / R {ev.macro_recall:.1%})"
              f"  vs HoG+BoW+SVM {hv.accuracy:.1%} (macro P {hv.macro_precision:.1%} / R {hv.macro_recall:.1%})")
        if len(classes) <= 12:
            for c, a, b in zip(classes, ev.recall, hv.recall):
                print(f"      {c:<22} recall CNN {a:5.1%}  HoG {b:5.1%}")
        plot_confusion(ev, out / f"confusion_{arch}.png", f"{arch} CNN, accuracy {ev.accuracy:.1%}")
        plot_confusion(hv, out / f"confusion_{arch}_hog.png", f"{arch} HoG+BoW+SVM, accuracy {hv.accuracy:.1%}")


def bench_intention_segmentation(q: bool) -> None:
    from sklearn.model_selection import cross_val_score
    from sklearn.svm import LinearSVC
    from perception_plugins.grasp.beliefs import generated_intention_set
    from perception_plugins.grasp.segmentation import generated_label_sequences, grasp_boundaries, score_boundaries
    print("\n== intention (14-d beliefs → linear SVM, 200 generated pairs, 5-fold) ==")
    for hard in (False, True):
        left, right, y = generated_intention_set(200, seed=0, hard=hard)
        acc = cross_val_score(LinearSVC(random_state=0), np.concatenate([left, right], 1), y, cv=5).mean()
        print(f"   {'hard labels' if hard else 'beliefs    '}: {acc:.1%}")
    print("\n== grasp-evolution segmentation (generated label sequences, ±10-frame rule) ==")
    for flip in (0.1, 0.2, 0.3):
        for window in (1, 5, 9, 15):
            tp = det = tru = 0
            t = time.perf_counter()
            for seed in range(10 if q else 50):
                left, right, truth = generated_label_sequences(seed=seed, flip=flip)
                s = score_boundaries(grasp_boundaries(left, right, window), truth)
                tp, det, tru = tp + s.true_positives, det + s.detections, tru + s.truths
            print(f"   flip {flip:.1f} δ={window:<2}: precision {tp / max(det, 1):5.1%}  recall {tp / tru:5.1%}"
                  f"  ({tp}/{det} detections, {tp}/{tru} key frames; {time.perf_counter() - t:.2f}s)")


def bench_pipelines(q: bool) -> None:
    from reasoner.observations import Hand
    from perception_plugins.hands.video_hands import track_hands
    from perception_plugins.objects.colour_knn import object_map
    from perception_plugins.pipelines.assembly import score_triplets, with_destructive_partners
    from perception_plugins.pipelines.lab import analyse
    from perception_plugins.pipelines.training import default_lab_models
    from perception_plugins.pipelines.web import default_object_model, sentence_of_frames
    from perception_plugins.synth import render_scene
    print("\n== lab pipeline on generated kitchen episodes (seeds 0..; models trained on seeds ≥ 1000) ==")
    t = time.perf_counter()
    models = default_lab_models(0, n_scene_seeds=1 if q else 3, epochs=2 if q else 8, cache=".mirror-cache")
    line("lab models (render+train, or load cached CNN)", time.perf_counter() - t,
         extra=f"grasp CNN training {models.grasp.train_seconds:.1f}s")
    import tempfile
    from perception_plugins.pipelines.lab import LabPipeline
    from perception_plugins.synth import render_kitchen_episode
    from perception_plugins.video import open_video
    plugin = LabPipeline()
    tot = {"off": [0, 0, 0], "on": [0, 0, 0]}
    per_action: dict = {}
    times = {"hand tracking": 0.0, "object map": 0.0, "lab, consequences off": 0.0, "lab, consequences on": 0.0}
    n_frames = 0
    videos = 2 if q else 10
    tmp = Path(tempfile.mkdtemp(prefix="bench-hands-"))
    for seed in range(videos):
        path = tmp / f"kitchen{seed}.avi"
        r_truth = render_kitchen_episode(path, seed=seed, frames=120)
        frames = [f.image for f in open_video(path)]
        n_frames += len(frames)
        t = time.perf_counter()
        track_hands(frames)
        times["hand tracking"] += time.perf_counter() - t
        t = time.perf_counter()
        for f in frames:
            object_map(f, models.objects)
        times["object map"] += time.perf_counter() - t
        truth = with_destructive_partners(r_truth.triplets)
        for mode in ("off", "on"):
            t = time.perf_counter()
            out = list(plugin.observe(str(path), models=models, consequences=mode))
            times[f"lab, consequences {mode}"] += time.perf_counter() - t
            s = score_triplets(out, truth)
            tot[mode] = [tot[mode][0] + s.correct, tot[mode][1] + s.detected, tot[mode][2] + s.truth]
            if mode == "on":
                for tr in truth:
                    a = per_action.setdefault(tr.action, [0, 0])
                    a[0] += score_triplets(out, [tr]).correct
                    a[1] += 1
            print(f"   seed {seed} consequences {mode:<3}: {s.correct} correct / {s.detected} detected / {s.truth} true: "
                  + "; ".join(f"{x} [{x.start}]" for x in out))
    for k, v in times.items():
        line(f"stage {k} ({n_frames} frames)", v, extra=f"{n_frames / v:,.1f} frames/s")
    for mode, (c, d, n) in tot.items():
        print(f"   TRIPLETS (consequences {mode}): precision {c / max(d, 1):.1%} ({c}/{d}), recall {c / n:.1%} ({c}/{n})"
              f" over {videos} videos (thesis, lab RGBD data: 85.3% / 90.6%)")
    print("   recall per true action (consequences on): " + ", ".join(f"{a} {c}/{n}" for a, (c, n) in per_action.items()))

    print("\n== web pipeline: one visual sentence per kitchen clip ==")
    t = time.perf_counter()
    objects = default_object_model(0, n_per_class=10 if q else 60, epochs=2 if q else 6, cache=".mirror-cache")
    line("object CNN (train or load cached)", time.perf_counter() - t)
    hits = {"left_grasp": 0, "right_grasp": 0, "left_object": 0, "right_object": 0, "action": 0}
    t = time.perf_counter()
    n = 2 if q else 5
    for seed in range(n):
        r = render_scene("kitchen", seed=seed, frames=60)
        vs = sentence_of_frames(list(r.frames), models.grasp, objects)
        hits["left_grasp"] += vs.left_grasp.argmax() == "power_small"
        hits["right_grasp"] += vs.right_grasp.argmax() == "precision_small"
        hits["left_object"] += vs.left_object.argmax() == "knife"
        hits["right_object"] += vs.right_object.argmax() == "cucumber"
        hits["action"] += vs.action.argmax() == "Cut"
        print(f"   seed {seed}: {vs}  (action from {vs.id})")
    line(f"web sentences ({n} clips × 60 frames)", time.perf_counter() - t)
    print("   correct argmax: " + ", ".join(f"{k} {v}/{n}" for k, v in hits.items()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="tiny sizes (smoke run)")
    ap.add_argument("--only", choices=["skeleton", "trajectory", "cnn", "intention", "pipelines"], action="append")
    args = ap.parse_args(argv)
    out = Path("bench-out/hands")
    out.mkdir(parents=True, exist_ok=True)
    parts = args.only or ["skeleton", "trajectory", "cnn", "intention", "pipelines"]
    t0 = time.perf_counter()
    if "skeleton" in parts:
        bench_skeleton(args.quick)
    if "trajectory" in parts:
        bench_trajectory(args.quick)
    if "cnn" in parts:
        bench_cnns(args.quick, out)
    if "intention" in parts:
        bench_intention_segmentation(args.quick)
    if "pipelines" in parts:
        bench_pipelines(args.quick)
    print(f"\ntotal {time.perf_counter() - t0:.1f}s; figures in {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
