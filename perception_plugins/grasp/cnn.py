"""The CNNs of SPEC §8 in torch, with seeded SGD training (decaying rate), CPU inference,
evaluation per class, confusion-matrix plots and atomic save/load.

Architectures:
- ``grasp7``  (thesis 2.3.2): 64×64 grey hand patch; conv 32@5×5 + max-pool, conv 32@5×5 +
  avg-pool, conv 64@5×5 + avg-pool, one fully connected layer with 7 outputs.
- ``grasp6``  (thesis 7.3.1): 32×32 grey, mean-subtracted; conv 32-32-64 @5×5 (max, avg, avg
  pooling), FC 64, FC 6.
- ``object48`` (thesis 7.3.1): as ``grasp6`` on 32×32 RGB, FC 48.
Convolutions are padded by 2 (size kept) and pools halve the size (2×2, stride 2), ReLU after
each convolution and the hidden FC layer; softmax cross-entropy loss.
"""
from __future__ import annotations

import io
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

from reasoner.errors import PerceptionError
from reasoner.fileio import atomic_write

ARCHS = {
    "grasp7": {"size": 64, "channels": 1, "hidden": None},
    "grasp6": {"size": 32, "channels": 1, "hidden": 64},
    "object48": {"size": 32, "channels": 3, "hidden": 64},
}


def build_network(arch: str, n_classes: int) -> nn.Module:
    """The torch module of ``arch`` with ``n_classes`` outputs (logits)."""
    if arch not in ARCHS:
        raise PerceptionError(f"unknown CNN architecture {arch!r} (known: {', '.join(ARCHS)})")
    spec = ARCHS[arch]
    c, s = spec["channels"], spec["size"]
    layers = [nn.Conv2d(c, 32, 5, padding=2), nn.MaxPool2d(2), nn.ReLU(),
              nn.Conv2d(32, 32, 5, padding=2), nn.ReLU(), nn.AvgPool2d(2),
              nn.Conv2d(32, 64, 5, padding=2), nn.ReLU(), nn.AvgPool2d(2), nn.Flatten()]
    flat = 64 * (s // 8) ** 2
    if spec["hidden"]:
        layers += [nn.Linear(flat, spec["hidden"]), nn.ReLU(), nn.Linear(spec["hidden"], n_classes)]
    else:
        layers += [nn.Linear(flat, n_classes)]
    return nn.Sequential(*layers)


def as_batch(images, arch: str) -> np.ndarray:
    """Check and convert images to float32 (N, C, S, S) in [0, 1]: grey archs take (N, S, S),
    colour archs (N, S, S, 3) in BGR order (OpenCV's)."""
    spec = ARCHS[arch]
    arr = np.asarray(images)
    s, c = spec["size"], spec["channels"]
    want = (s, s) if c == 1 else (s, s, 3)
    if arr.ndim == len(want):
        arr = arr[None]
    if arr.ndim != len(want) + 1 or arr.shape[1:] != want:
        raise PerceptionError(f"{arch}: images must have shape (N, {', '.join(map(str, want))}), got {arr.shape}")
    x = arr.astype(np.float32) / (255.0 if arr.dtype == np.uint8 else 1.0)
    return x[:, None] if c == 1 else x.transpose(0, 3, 1, 2)


@dataclass(frozen=True, eq=False)
class TrainedCNN:
    """A trained network with its classes and the training mean image (subtracted on input)."""
    arch: str
    classes: tuple[str, ...]
    mean: np.ndarray                     # (C, S, S) float32
    scale: float                         # training pixel std (inputs are (x - mean) / scale)
    state: dict = field(repr=False)
    history: tuple = ()                  # per epoch: (loss, learning rate)
    train_seconds: float = 0.0

    def network(self) -> nn.Module:
        net = build_network(self.arch, len(self.classes))
        net.load_state_dict(self.state)
        return net.eval()

    def _eval_network(self) -> nn.Module:
        """``network()`` built once and kept for inference (the lab classifies a batch of hand
        patches every 8 frames; building it cost about as much as a third of a batch). Not
        pickled (``__getstate__``); never trained: the weights stay ``state``'s."""
        net = self.__dict__.get("_net")
        if net is None:
            net = self.network()
            object.__setattr__(self, "_net", net)
        return net

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "_net"}

    def predict_proba(self, images, batch: int = 256) -> np.ndarray:
        """(N, classes) softmax outputs, on CPU."""
        x = (as_batch(images, self.arch) - self.mean[None]) / self.scale
        net = self._eval_network()
        out = []
        with torch.no_grad():
            for i in range(0, len(x), batch):
                out.append(torch.softmax(net(torch.from_numpy(x[i:i + batch])), dim=1).numpy())
        return np.concatenate(out) if out else np.zeros((0, len(self.classes)), np.float32)

    def predict(self, images) -> list[str]:
        return [self.classes[i] for i in self.predict_proba(images).argmax(axis=1)]

    def save(self, path) -> Path:
        """Write weights + metadata atomically (a torch file loadable with ``weights_only``)."""
        buf = io.BytesIO()
        torch.save({"format": "mirror-cnn-1", "arch": self.arch, "classes": list(self.classes),
                    "mean": torch.from_numpy(self.mean), "scale": self.scale, "state": self.state,
                    "history": [list(h) for h in self.history], "train_seconds": self.train_seconds}, buf)
        return atomic_write(path, buf.getvalue())


def load_cnn(path) -> TrainedCNN:
    """Read a network written by ``TrainedCNN.save``."""
    try:
        d = torch.load(Path(path), map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise PerceptionError("no such file", source=str(path)) from None
    except Exception as exc:  # torch raises many types for a corrupt file
        raise PerceptionError(f"not a saved mirror CNN: {exc}", source=str(path)) from None
    if not isinstance(d, dict) or d.get("format") != "mirror-cnn-1" or d.get("arch") not in ARCHS:
        raise PerceptionError("not a saved mirror CNN (format mirror-cnn-1)", source=str(path))
    model = TrainedCNN(d["arch"], tuple(d["classes"]), d["mean"].numpy(), float(d["scale"]), d["state"],
                       tuple(tuple(h) for h in d["history"]), float(d["train_seconds"]))
    model.network()  # fails here on a state that does not fit the architecture
    return model


def train_cnn(arch: str, images, labels, classes=None, *, epochs: int = 10, batch_size: int = 64,
              lr: float = 0.01, momentum: float = 0.9, weight_decay: float = 5e-4, lr_decay: float = 0.9,
              seed: int = 0, num_threads: int = 1, balance: bool = False) -> TrainedCNN:
    """SGD with momentum; the rate is multiplied by ``lr_decay`` after each epoch. Seeded: the
    same inputs and seed give the same weights (on one machine and thread count). ``balance``
    weights the loss by inverse class frequency (for skewed data such as video frames)."""
    x = as_batch(images, arch)
    labels = [str(l) for l in labels]
    if len(labels) != len(x):
        raise PerceptionError(f"{arch}: {len(x)} images but {len(labels)} labels")
    classes = tuple(classes) if classes is not None else tuple(sorted(set(labels)))
    unknown = sorted(set(labels) - set(classes))
    if unknown:
        raise PerceptionError(f"{arch}: labels not among the classes: {', '.join(unknown[:5])}")
    if len(x) == 0:
        raise PerceptionError(f"{arch}: no training images")
    y = torch.tensor([classes.index(l) for l in labels])
    mean = x.mean(axis=0)
    scale = float(max((x - mean[None]).std(), 1e-6))
    xt = torch.from_numpy((x - mean[None]) / scale)
    torch.manual_seed(seed)
    net = build_network(arch, len(classes))
    opt = torch.optim.SGD(net.parameters(), lr=lr, momentum=momentum, weight_decay=weight_decay)
    sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=lr_decay)
    gen = torch.Generator().manual_seed(seed)
    weight = None
    if balance:
        counts = torch.bincount(y, minlength=len(classes)).float()
        weight = torch.where(counts > 0, counts.sum() / (len(classes) * counts.clamp(min=1)), torch.zeros(()))
    loss_fn = nn.CrossEntropyLoss(weight=weight)
    t0 = time.perf_counter()
    net.train()
    threads = torch.get_num_threads()
    torch.set_num_threads(num_threads)   # small convolutions: one thread is fastest on a shared CPU
    try:
        history = _epochs(net, opt, sched, loss_fn, xt, y, epochs, batch_size, gen)
    finally:
        torch.set_num_threads(threads)
    seconds = time.perf_counter() - t0
    state = {k: v.detach().clone() for k, v in net.state_dict().items()}
    return TrainedCNN(arch, classes, mean.astype(np.float32), scale, state, tuple(history), seconds)


def _epochs(net, opt, sched, loss_fn, xt, y, epochs, batch_size, gen) -> list:
    history = []
    for _ in range(epochs):
        order = torch.randperm(len(xt), generator=gen)
        total = 0.0
        for i in range(0, len(order), batch_size):
            idx = order[i:i + batch_size]
            opt.zero_grad()
            loss = loss_fn(net(xt[idx]), y[idx])
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(idx)
        history.append((total / len(xt), opt.param_groups[0]["lr"]))
        sched.step()
    return history


# ------------------------------------------------------------------ evaluation

@dataclass(frozen=True)
class Evaluation:
    """Accuracy, per-class precision/recall/support and the confusion matrix (rows = truth)."""
    classes: tuple[str, ...]
    accuracy: float
    precision: tuple[float, ...]
    recall: tuple[float, ...]
    support: tuple[int, ...]
    confusion: tuple[tuple[int, ...], ...]

    def per_class(self) -> dict[str, dict]:
        return {c: {"precision": p, "recall": r, "support": s}
                for c, p, r, s in zip(self.classes, self.precision, self.recall, self.support)}

    @property
    def macro_precision(self) -> float:
        return float(np.mean(self.precision))

    @property
    def macro_recall(self) -> float:
        return float(np.mean(self.recall))


def evaluate_labels(truth, predicted, classes) -> Evaluation:
    """Per-class scores of predicted vs true labels (precision of a never-predicted class is 0)."""
    classes = tuple(classes)
    index = {c: i for i, c in enumerate(classes)}
    cm = np.zeros((len(classes), len(classes)), int)
    for t, p in zip(truth, predicted):
        cm[index[str(t)], index[str(p)]] += 1
    tp = np.diag(cm).astype(float)
    prec = np.divide(tp, cm.sum(axis=0), out=np.zeros_like(tp), where=cm.sum(axis=0) > 0)
    rec = np.divide(tp, cm.sum(axis=1), out=np.zeros_like(tp), where=cm.sum(axis=1) > 0)
    acc = float(tp.sum() / cm.sum()) if cm.sum() else 0.0
    return Evaluation(classes, acc, tuple(map(float, prec)), tuple(map(float, rec)),
                      tuple(int(v) for v in cm.sum(axis=1)), tuple(tuple(int(v) for v in row) for row in cm))


def evaluate_cnn(model: TrainedCNN, images, labels) -> Evaluation:
    return evaluate_labels(labels, model.predict(images), model.classes)


def plot_confusion(evaluation: Evaluation, path, title: str = "") -> Path:
    """Write the row-normalised confusion matrix as a PNG (atomically)."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    cm = np.asarray(evaluation.confusion, float)
    norm = cm / np.maximum(cm.sum(axis=1, keepdims=True), 1)
    n = len(evaluation.classes)
    fig = Figure(figsize=(1.0 + 0.55 * n, 0.8 + 0.5 * n))
    ax = fig.add_subplot(1, 1, 1)
    ax.imshow(norm, cmap="Blues", vmin=0, vmax=1)
    ax.set_xticks(range(n), evaluation.classes, rotation=60, ha="right", fontsize=7)
    ax.set_yticks(range(n), evaluation.classes, fontsize=7)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    if n <= 12:
        for i in range(n):
            for j in range(n):
                ax.text(j, i, f"{norm[i, j]:.2f}", ha="center", va="center", fontsize=6,
                        color="white" if norm[i, j] > 0.5 else "black")
    ax.set_title(title or f"accuracy {evaluation.accuracy:.1%}", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return atomic_write(path, buf.getvalue())
