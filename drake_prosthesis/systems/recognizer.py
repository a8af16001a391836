"""Object recognition from the palm camera: one interface, two implementations.

In the thesis the object is recognised by a neural network running inside the prosthesis
(Hundhausen et al. 2019); recognition is not the thesis' contribution, and its study excluded
time spent correcting wrong classifications (thesis 5.4.2). We therefore offer:

* :class:`ConfusionMatrixRecognizer`: a *model* of a classifier for studies. It reads the true
  object from the render's label image and draws the answer from a configurable confusion
  matrix (or a single accuracy), with a confidence score; seeded per capture.
* :class:`CnnRecognizer`: a small torch CNN (:class:`PalmCnn`) trained on rendered palm-camera
  views of the object set from varied top / side approach poses. Weights ship in
  ``drake_prosthesis/data/recognizer/``; retrain with
  ``python -m drake_prosthesis.systems.recognizer --out DIR``. Its accuracy is on *synthetic*
  renders of our simple object models, not on real camera images.

Both answer ``UNKNOWN`` (-1) when their confidence is below ``min_confidence``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem
from pydrake.systems.sensors import ImageLabel16I, ImageRgba8U

from drake_prosthesis.resources import data_dir

UNKNOWN = -1
FORMAT_VERSION = 1

#: The recognizer's default object set: the objects of the thesis' user study and novel objects
#: that we model (thesis 5.4.2, 3.1.4).
DEFAULT_CLASSES = ("tomato_soup_can", "potted_meat_can", "mustard_bottle", "banana", "lemon", "apple",
                   "mug", "cola_bottle", "fizzy_tablets", "water_glass", "rusk", "wood_block")


def shipped_weights_path() -> Path:
    """Path of the shipped CNN weights."""
    return data_dir() / "recognizer" / "palm_cnn.pt"


@dataclass
class RecognizerParams:
    """Parameters shared by the recognizers.

    Attributes
    ----------
    min_confidence : float
        Below this the answer is ``UNKNOWN``.
    latency_s : float
        Time from capture to result (embedded inference), s.
    poll_rate_hz : float
        How often the capture counter is checked, Hz.
    """

    min_confidence: float = 0.5
    latency_s: float = 0.2
    poll_rate_hz: float = 30.0


class ObjectRecognizer(LeafSystem):
    """Interface: classify each new palm-camera capture.

    Subclasses implement :meth:`classify`. When ``capture_count`` increases the capture is
    classified; the result appears ``latency_s`` later.

    Ports
    -----
    input ``color_image`` (abstract ``ImageRgba8U``), ``label_image`` (abstract ``ImageLabel16I``),
        ``capture_count`` (1,): from :class:`~drake_prosthesis.systems.camera.PalmCamera`.
    output ``object_class`` (1,): index into ``class_names``, or ``UNKNOWN`` (-1).
    output ``confidence`` (1,): in [0, 1].
    output ``recognition_count`` (1,): results published so far (react to increments).
    """

    def __init__(self, class_names: Sequence[str], params: RecognizerParams | None = None):
        super().__init__()
        self.class_names = list(class_names)
        self.params = p = params or RecognizerParams()
        self._color = self.DeclareAbstractInputPort("color_image", Value[ImageRgba8U]())
        self._label = self.DeclareAbstractInputPort("label_image", Value[ImageLabel16I]())
        self._count = self.DeclareVectorInputPort("capture_count", 1)
        # [class, confidence, count] published; [seen capture, due time, pending class, pending conf]
        self._out = self.DeclareDiscreteState([UNKNOWN, 0.0, 0.0])
        self._mem = self.DeclareDiscreteState([0.0, -1.0, UNKNOWN, 0.0])
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / p.poll_rate_hz, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._out)}
        for name, i in (("object_class", 0), ("confidence", 1), ("recognition_count", 2)):
            self.DeclareVectorOutputPort(name, 1, self._make_calc(i), prerequisites_of_calc=ticket)

    def _make_calc(self, i):
        def calc(context, output):
            output.SetAtIndex(0, context.get_discrete_state(self._out).value()[i])
        return calc

    def classify(self, color: np.ndarray, label: np.ndarray, capture_index: int) -> tuple[int, float]:
        """Class index (or ``UNKNOWN``) and confidence of one capture.

        Parameters
        ----------
        color : ndarray, shape (H, W, 3), uint8
        label : ndarray, shape (H, W), int
            Render labels (only models of a classifier may look at these).
        capture_index : int
            1 for the first capture, for seeding.
        """
        raise NotImplementedError

    def _decide(self, cls: int, conf: float) -> tuple[int, float]:
        return (cls if conf >= self.params.min_confidence else UNKNOWN), float(conf)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        t = context.get_time()
        out = context.get_discrete_state(self._out).value().copy()
        mem = context.get_discrete_state(self._mem).value().copy()
        n = float(self._count.Eval(context)[0])
        if n > mem[0]:
            color = np.asarray(self._color.Eval(context).data)[:, :, :3]
            label = np.asarray(self._label.Eval(context).data)[:, :, 0]
            cls, conf = self._decide(*self.classify(color, label, int(n)))
            mem[:] = [n, t + self.params.latency_s, cls, conf]
        if mem[1] >= 0 and t >= mem[1] - 1e-9:
            out[:] = [mem[2], mem[3], out[2] + 1]
            mem[1] = -1.0
        discrete_state.set_value(self._out, out)
        discrete_state.set_value(self._mem, mem)


# ---------------------------------------------------------------------------------------------
def measured_confusion(class_names: Sequence[str], path: str | Path | None = None) -> np.ndarray:
    """The shipped CNN's held-out confusion matrix over ``class_names`` (rows: the object shown,
    normalised to probabilities), for :class:`ConfusionMatrixRecognizer`.

    A class the CNN was not trained on gets the CNN's mean held-out accuracy on the diagonal and
    the rest spread evenly (an assumption: no measurement exists for it). UserError if the
    weights' metadata carries no confusion matrix.
    """
    from drake_prosthesis.errors import UserError

    meta_path = Path(path) if path is not None else shipped_weights_path().with_suffix(".json")
    meta = json.loads(meta_path.read_text())
    if "held_out_confusion" not in meta:
        raise UserError(f"{meta_path}: no held_out_confusion (retrain with train_palm_cnn)")
    counts = np.asarray(meta["held_out_confusion"], dtype=float)
    cnn_names = list(meta["class_names"])
    acc = float(np.trace(counts) / counts.sum())
    K = len(class_names)
    C = np.zeros((K, K))
    idx = {n: i for i, n in enumerate(class_names)}
    for i, name in enumerate(class_names):
        if name in cnn_names:
            row = counts[cnn_names.index(name)]
            for j, other in enumerate(cnn_names):
                if other in idx:
                    C[i, idx[other]] += row[j]
            if C[i].sum() == 0:
                C[i, i] = 1.0
        else:
            C[i] = (1 - acc) / max(K - 1, 1)
            C[i, i] = acc
    return C / C.sum(axis=1, keepdims=True)


class ConfusionMatrixRecognizer(ObjectRecognizer):
    """A model of a classifier: truth from the label image, answer from a confusion matrix.

    Parameters
    ----------
    class_names : sequence of str
    label_to_class : dict of int -> str
        Render label -> class name (e.g. :func:`~drake_prosthesis.systems.camera.object_labels`);
        labels not listed (table, hand) are ignored.
    confusion : ndarray, shape (K, K), or float
        Row i: probabilities of each answer when the object is class i (rows are normalised).
        A float ``a`` means accuracy ``a`` with errors spread evenly over the other classes.
    min_object_pixels : int
        Fewer object pixels than this: nothing to recognise (``UNKNOWN``, confidence 0).
    confidence_correct, confidence_wrong : tuple of float
        Beta(a, b) distributions of the confidence of right and wrong answers.
    seed : int
    """

    def __init__(self, class_names, label_to_class: dict, confusion=0.9, params: RecognizerParams | None = None,
                 min_object_pixels: int = 20, confidence_correct=(8.0, 2.0), confidence_wrong=(4.0, 4.0),
                 seed: int = 0):
        super().__init__(class_names, params)
        K = len(self.class_names)
        if np.isscalar(confusion):
            a = float(confusion)
            if not 0 <= a <= 1:
                raise ValueError(f"accuracy must be in [0, 1], got {a}")
            C = np.full((K, K), (1 - a) / max(K - 1, 1))
            np.fill_diagonal(C, a)
        else:
            C = np.asarray(confusion, float)
            if C.shape != (K, K) or np.any(C < 0) or np.any(C.sum(axis=1) <= 0):
                raise ValueError(f"confusion must be a non-negative ({K}, {K}) matrix with non-zero rows, got shape {C.shape}")
        self.confusion = C / C.sum(axis=1, keepdims=True)
        unknown = set(label_to_class.values()) - set(self.class_names)
        if unknown:
            raise ValueError(f"label_to_class names classes not in class_names: {sorted(unknown)}")
        self._label_class = {int(k): self.class_names.index(v) for k, v in label_to_class.items()}
        self.min_object_pixels = int(min_object_pixels)
        self._beta = (confidence_correct, confidence_wrong)
        self.seed = int(seed)

    def true_class(self, label: np.ndarray) -> int:
        """The class covering most pixels of a label image, or ``UNKNOWN``."""
        values, counts = np.unique(np.asarray(label).ravel(), return_counts=True)
        best, best_n = UNKNOWN, 0
        tally: dict[int, int] = {}
        for v, n in zip(values, counts):
            c = self._label_class.get(int(v))
            if c is not None:
                tally[c] = tally.get(c, 0) + int(n)
        for c, n in tally.items():
            if n > best_n:
                best, best_n = c, n
        return best if best_n >= self.min_object_pixels else UNKNOWN

    def classify(self, color, label, capture_index):
        truth = self.true_class(label)
        if truth == UNKNOWN:
            return UNKNOWN, 0.0
        rng = np.random.Generator(np.random.Philox(key=[self.seed, 0x524543], counter=[capture_index, 0, 0, 0]))
        pred = int(rng.choice(len(self.class_names), p=self.confusion[truth]))
        a, b = self._beta[0] if pred == truth else self._beta[1]
        return pred, float(rng.beta(a, b))


# ---------------------------------------------------------------------------------------------
def _torch():
    import torch
    return torch


def build_palm_cnn(n_classes: int, width: int = 16):
    """The small CNN: 3 conv blocks (stride-2 pooling) + global average pool + linear.

    Input (N, 3, 64, 64) float in [0, 1]; output logits (N, n_classes). About 25 k parameters.
    """
    torch = _torch()
    nn = torch.nn
    w = width
    return nn.Sequential(
        nn.Conv2d(3, w, 3, padding=1), nn.BatchNorm2d(w), nn.ReLU(), nn.MaxPool2d(2),
        nn.Conv2d(w, 2 * w, 3, padding=1), nn.BatchNorm2d(2 * w), nn.ReLU(), nn.MaxPool2d(2),
        nn.Conv2d(2 * w, 2 * w, 3, padding=1), nn.BatchNorm2d(2 * w), nn.ReLU(), nn.MaxPool2d(2),
        nn.Conv2d(2 * w, 4 * w, 3, padding=1), nn.ReLU(), nn.AdaptiveAvgPool2d(1), nn.Flatten(),
        nn.Linear(4 * w, n_classes),
    )


def _to_tensor(images: np.ndarray):
    torch = _torch()
    x = torch.from_numpy(np.ascontiguousarray(images)).float() / 255.0
    return x.permute(0, 3, 1, 2)


@dataclass
class PalmCnnModel:
    """A trained :func:`build_palm_cnn` with its metadata."""

    net: object
    class_names: list
    metadata: dict = field(default_factory=dict)

    def predict_proba(self, images: np.ndarray) -> np.ndarray:
        """Class probabilities, shape (N, K), of colour images (N, H, W, 3) uint8."""
        torch = _torch()
        self.net.eval()
        with torch.no_grad():
            return torch.softmax(self.net(_to_tensor(images)), dim=1).numpy()

    def save(self, path: str | Path) -> None:
        """Write the weights and metadata (version, data hash, hyper-parameters, accuracy)."""
        torch = _torch()
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        torch.save({"state_dict": self.net.state_dict(), "class_names": self.class_names,
                    "metadata": self.metadata}, str(path))

    @classmethod
    def load(cls, path: str | Path | None = None) -> "PalmCnnModel":
        """Load weights written by :meth:`save` (default: the shipped ones)."""
        torch = _torch()
        path = Path(path) if path is not None else shipped_weights_path()
        if not path.exists():
            raise FileNotFoundError(f"no recognizer weights at {path}; train them with "
                                    "`python -m drake_prosthesis.systems.recognizer --out DIR`")
        blob = torch.load(str(path), map_location="cpu", weights_only=False)
        meta = blob.get("metadata", {})
        if meta.get("format_version") != FORMAT_VERSION:
            raise ValueError(f"{path}: recognizer format {meta.get('format_version')} != {FORMAT_VERSION}")
        net = build_palm_cnn(len(blob["class_names"]), meta.get("hyper_parameters", {}).get("width", 16))
        net.load_state_dict(blob["state_dict"])
        net.eval()
        return cls(net, list(blob["class_names"]), meta)


class CnnRecognizer(ObjectRecognizer):
    """The CNN recognizer: softmax of :class:`PalmCnnModel` on the colour image.

    Parameters
    ----------
    model : PalmCnnModel, optional
        Default: the shipped weights.
    """

    def __init__(self, model: PalmCnnModel | None = None, params: RecognizerParams | None = None):
        model = model or PalmCnnModel.load()
        super().__init__(model.class_names, params)
        self.model = model
        torch = _torch()
        torch.set_num_threads(1)

    def classify(self, color, label, capture_index):
        p = self.model.predict_proba(np.asarray(color)[None])[0]
        k = int(np.argmax(p))
        return k, float(p[k])


# ---------------------------------------------------------------------------------------------
def render_dataset(class_names: Sequence[str], n_per_class: int, seed: int, camera_params=None,
                   progress: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Rendered palm-camera views: images (N, H, W, 3) uint8 and labels (N,) class indices."""
    from tqdm import tqdm

    from drake_prosthesis.systems.camera import ViewRenderer

    vr = ViewRenderer(list(class_names), camera_params)
    rng = np.random.default_rng(seed)
    X, y = [], []
    jobs = [(k, n) for k, n in enumerate(class_names) for _ in range(n_per_class)]
    for k, n in tqdm(jobs, desc=f"rendering views (seed {seed})", disable=not progress):
        img, _ = vr.render(vr.random_view(n, rng))
        X.append(img)
        y.append(k)
    return np.stack(X), np.array(y)


def train_palm_cnn(class_names: Sequence[str] = DEFAULT_CLASSES, n_train_per_class: int = 80,
                   n_test_per_class: int = 25, epochs: int = 40, width: int = 16, lr: float = 3e-3,
                   seed: int = 0, out: str | Path | None = None, progress: bool = True) -> PalmCnnModel:
    """Render views, train the CNN, report held-out accuracy, save if ``out`` is given.

    Training views use seed ``seed``, held-out views seed ``seed + 1000`` (other poses).
    """
    torch = _torch()
    from tqdm import tqdm

    torch.set_num_threads(1)
    torch.manual_seed(seed)
    Xtr, ytr = render_dataset(class_names, n_train_per_class, seed, progress=progress)
    Xte, yte = render_dataset(class_names, n_test_per_class, seed + 1000, progress=progress)
    net = build_palm_cnn(len(class_names), width)
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, epochs)
    xt, yt = _to_tensor(Xtr), torch.from_numpy(ytr).long()
    g = torch.Generator().manual_seed(seed)
    for _ in tqdm(range(epochs), desc="training", disable=not progress):
        net.train()
        perm = torch.randperm(len(xt), generator=g)
        for i in range(0, len(xt), 32):
            idx = perm[i:i + 32]
            xb = xt[idx]
            # Augment: brightness / contrast jitter and horizontal flips.
            xb = (xb * (0.8 + 0.4 * torch.rand(len(xb), 1, 1, 1, generator=g))).clamp(0, 1)
            flip = torch.rand(len(xb), generator=g) < 0.5
            xb[flip] = xb[flip].flip(3)
            loss = torch.nn.functional.cross_entropy(net(xb), yt[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
        sched.step()
    model = PalmCnnModel(net, list(class_names))
    pred = np.argmax(model.predict_proba(Xte), axis=1)
    acc = float(np.mean(pred == yte))
    K = len(class_names)
    confusion = np.zeros((K, K), dtype=int)
    np.add.at(confusion, (yte, pred), 1)
    h = hashlib.sha256(Xtr.tobytes() + ytr.tobytes()).hexdigest()[:16]
    model.metadata = {"format_version": FORMAT_VERSION, "package": "drake_prosthesis",
                      "training_data_sha256_16": h, "held_out_accuracy": acc,
                      "hyper_parameters": dict(n_train_per_class=n_train_per_class, n_test_per_class=n_test_per_class,
                                               epochs=epochs, width=width, lr=lr, seed=seed),
                      "data": "synthetic renders of drake_prosthesis object models (not real images)",
                      "held_out_confusion": confusion.tolist(),
                      "held_out_confusion_note": "rows: the object shown, columns: the class answered; counts of "
                                                 "the held-out renders (n_test_per_class per class, seed + 1000), "
                                                 "class_names order"}
    if out is not None:
        out = Path(out)
        model.save(out / "palm_cnn.pt")
        (out / "palm_cnn.json").write_text(json.dumps({**model.metadata, "class_names": list(class_names)}, indent=2))
    return model


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m drake_prosthesis.systems.recognizer",
                                 description="Train the palm-camera CNN on rendered views (synthetic).")
    ap.add_argument("--out", required=True, help="folder for palm_cnn.pt and palm_cnn.json")
    ap.add_argument("--train-per-class", type=int, default=80)
    ap.add_argument("--test-per-class", type=int, default=25)
    ap.add_argument("--epochs", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    m = train_palm_cnn(n_train_per_class=a.train_per_class, n_test_per_class=a.test_per_class,
                       epochs=a.epochs, seed=a.seed, out=a.out)
    print(f"held-out accuracy (synthetic renders, {len(m.class_names)} classes): "
          f"{m.metadata['held_out_accuracy']:.3f}; saved to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
