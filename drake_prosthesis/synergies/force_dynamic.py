"""Dynamic force synergies: the LSTM autoencoder of thesis 4.3.2 (Fig. 4.11, Eq. 4.2, Eq. 4.3).

A whole temporal force pattern f_g(t) (normalised by the maximum training force) runs through
an encoder of two LSTM layers (18 and 13 units); two parallel fully connected heads give the mean
E(s) and log-variance var_log(s) of an 8-D synergy at every time step; a sample
s(t) = E + eps * exp(0.5 var_log) (Eq. 4.2) runs through a decoder of two LSTM layers (13 and 18
units) whose output is the reproduced pattern. Training minimises the time-weighted contrastive
loss of Eq. 4.3 with the encoder run threefold (the pattern, one of the same grasp type, one of a
different type), first on the reproduction term only (pre-training), then on the full loss.

Runs on the CPU by default and on a CUDA GPU when one is present (``device="auto"``).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import torch
from torch import nn

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.force import N_PADS, check_forces

MODEL_FORMAT = "drake_prosthesis.dynamic_force_synergies/1"
CHECKPOINT_NAME = "dynamic_checkpoint.pt"


@dataclass
class DynamicForceSynergyConfig:
    """Hyper-parameters of the dynamic force synergies; defaults are the thesis' (4.3.2)."""

    n_synergies: int = 8
    """Dimension of the dynamic synergy space."""
    encoder_widths: tuple[int, ...] = (18, 13)
    """Units of the encoder LSTM layers."""
    decoder_widths: tuple[int, ...] = (13, 18)
    """Units of the decoder LSTM layers; the last must be 18 (one per pad)."""
    alpha: float = 1.0
    """Weight of the reproduction term of Eq. 4.3."""
    beta: float = 0.05
    """Weight of the same-type synergy distance."""
    gamma: float = 0.005
    """Weight of the different-type separation term."""
    margin: float = 0.15
    """Desired different-type synergy distance d."""
    separation: str = "hinge"
    """'hinge': gamma * max(0, d - t*MSE) (bounded below); 'linear': gamma * (d - t*MSE) as
    Eq. 4.3 is printed (unbounded below, pushes types apart without limit)."""
    learning_rate: float = 1e-3
    """Adam learning rate."""
    grad_clip_norm: float = 0.5
    """Gradient norm clipping."""
    pretrain_epochs: int = 1500
    """Epochs on the reproduction loss only (thesis: 1500)."""
    train_epochs: int = 1500
    """Epochs on the full loss after pre-training (thesis: 1500)."""
    batch_size: int = 32
    """Demonstrations per optimiser step."""
    val_fraction: float = 0.1
    """Share of demonstrations held out for validation."""
    test_fraction: float = 0.1
    """Share of demonstrations held out for testing."""
    seed: int = 0
    """Seed of the split, initial weights, sampling and pair choice."""

    def __post_init__(self) -> None:
        self.encoder_widths = tuple(int(w) for w in self.encoder_widths)
        self.decoder_widths = tuple(int(w) for w in self.decoder_widths)
        if self.decoder_widths[-1] != N_PADS:
            raise UserError(f"the last decoder layer must have {N_PADS} units (one per pad)")
        if self.separation not in ("hinge", "linear"):
            raise UserError(f"separation must be 'hinge' or 'linear', got {self.separation!r}")
        if self.pretrain_epochs < 0 or self.train_epochs < 0:
            raise UserError("epoch counts must be >= 0")
        if not 0 <= self.val_fraction < 1 or not 0 <= self.test_fraction < 1 or (
            self.val_fraction + self.test_fraction >= 1
        ):
            raise UserError("val_fraction and test_fraction must be in [0, 1) and sum below 1")


# ----------------------------------------------------------------------------------------------
# network


class ForceLSTMAutoencoder(nn.Module):
    """LSTM autoencoder of thesis Fig. 4.11. All tensors are batch-first: (B, T, features)."""

    def __init__(
        self,
        n_pads: int = N_PADS,
        n_synergies: int = 8,
        encoder_widths: Sequence[int] = (18, 13),
        decoder_widths: Sequence[int] = (13, 18),
    ):
        super().__init__()
        widths = [n_pads, *encoder_widths]
        self.encoder = nn.ModuleList(
            nn.LSTM(a, b, batch_first=True) for a, b in zip(widths[:-1], widths[1:])
        )
        self.fc_mean = nn.Linear(widths[-1], n_synergies)
        self.fc_logvar = nn.Linear(widths[-1], n_synergies)
        dwidths = [n_synergies, *decoder_widths]
        self.decoder = nn.ModuleList(
            nn.LSTM(a, b, batch_first=True) for a, b in zip(dwidths[:-1], dwidths[1:])
        )

    @staticmethod
    def _run(layers: nn.ModuleList, x: torch.Tensor) -> torch.Tensor:
        for layer in layers:
            x, _ = layer(x)
        return x

    def encode(self, f: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, T, 18) normalised forces -> mean, log-variance, each (B, T, n_synergies)."""
        h = self._run(self.encoder, f)
        return self.fc_mean(h), self.fc_logvar(h)

    @staticmethod
    def sample(
        mean: torch.Tensor, logvar: torch.Tensor, generator: torch.Generator | None = None
    ) -> torch.Tensor:
        """Eq. 4.2: s = E(s) + eps * exp(0.5 var_log(s)), eps ~ N(0, 1)."""
        eps = torch.randn(mean.shape, generator=generator, device=mean.device, dtype=mean.dtype)
        return mean + eps * torch.exp(0.5 * logvar)

    def decode(self, s: torch.Tensor) -> torch.Tensor:
        """(B, T, n_synergies) -> (B, T, 18) reproduced normalised forces."""
        return self._run(self.decoder, s)

    def forward(self, f: torch.Tensor, sample: bool = True, generator=None):
        """Returns (f_hat, s, mean, logvar); ``sample=False`` decodes the mean."""
        mean, logvar = self.encode(f)
        s = self.sample(mean, logvar, generator) if sample else mean
        return self.decode(s), s, mean, logvar


def time_weighted_contrastive_loss(
    f: torch.Tensor,
    f_hat: torch.Tensor,
    s_g: torch.Tensor,
    s_same: torch.Tensor,
    s_diff: torch.Tensor | None,
    t: torch.Tensor,
    alpha: float = 1.0,
    beta: float = 0.05,
    gamma: float = 0.005,
    margin: float = 0.15,
    separation: str = "hinge",
) -> dict[str, torch.Tensor]:
    """Eq. 4.3: alpha MSE(f, f_hat) + beta t MSE(s_g, s_g~) + gamma (d - t MSE(s_g, s_h)).

    MSE over synergy dimensions is taken per time step, weighted by the relative grasp time t,
    then averaged over time and batch.

    Parameters
    ----------
    f, f_hat : (B, T, 18) normalised forces and their reproduction.
    s_g, s_same, s_diff : (B, T, k) synergy samples of the pattern, a same-type reference and a
        different-type reference (``s_diff=None``: no other type, the term is 0).
    t : (T,) relative grasp time in [0, 1].

    Returns
    -------
    dict with 'total', 'reproduction', 'same', 'different' (the weighted terms, scalars).
    """
    rep = torch.mean((f - f_hat) ** 2)
    same = torch.mean(t * torch.mean((s_g - s_same) ** 2, dim=-1))
    if s_diff is None:
        diff = torch.zeros((), device=f.device)
    else:
        gap = margin - t * torch.mean((s_g - s_diff) ** 2, dim=-1)
        diff = torch.mean(torch.relu(gap) if separation == "hinge" else gap)
    terms = {"reproduction": alpha * rep, "same": beta * same, "different": gamma * diff}
    terms["total"] = terms["reproduction"] + terms["same"] + terms["different"]
    return terms


# ----------------------------------------------------------------------------------------------
# estimator


def _without_epochs(config: dict) -> dict:
    return {k: v for k, v in config.items() if k not in ("pretrain_epochs", "train_epochs")}


def resolve_device(device: str = "auto") -> torch.device:
    """'auto' -> CUDA when available, else CPU; otherwise the named device."""
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(device)


def data_hash(x: np.ndarray, labels: Sequence[str]) -> str:
    """SHA-256 (first 16 hex digits) of the training forces (float32) and labels."""
    h = hashlib.sha256(np.ascontiguousarray(x, dtype=np.float32).tobytes())
    h.update("\0".join(map(str, labels)).encode())
    return h.hexdigest()[:16]


def split_indices(
    labels: Sequence[str], val_fraction: float, test_fraction: float, seed: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Train / validation / test indices, stratified by grasp type where each type allows it.

    Within each type a share of the demonstrations goes to validation and test (types with
    fewer than 3 demonstrations stay in training).
    """
    labels = np.asarray(labels, dtype=object)
    rng = np.random.default_rng(seed)
    tr, va, te = [], [], []
    for g in dict.fromkeys(labels.tolist()):
        idx = rng.permutation(np.flatnonzero(labels == g))
        n = idx.size
        n_te = int(round(test_fraction * n)) if n >= 3 else 0
        n_va = int(round(val_fraction * n)) if n >= 3 else 0
        if n >= 3 and test_fraction > 0:
            n_te = max(n_te, 1)
        if n >= 3 and val_fraction > 0:
            n_va = max(n_va, 1)
        te.extend(idx[:n_te])
        va.extend(idx[n_te:n_te + n_va])
        tr.extend(idx[n_te + n_va:])
    return np.sort(tr), np.sort(va), np.sort(te)


@dataclass
class TrainingHistory:
    """Per-epoch losses (normalised force units)."""

    epoch: list[int] = field(default_factory=list)
    phase: list[str] = field(default_factory=list)
    train_total: list[float] = field(default_factory=list)
    train_reproduction: list[float] = field(default_factory=list)
    val_reproduction: list[float] = field(default_factory=list)
    seconds: list[float] = field(default_factory=list)


class DynamicForceSynergies:
    """Dynamic force synergy space learned by the LSTM autoencoder (thesis 4.3.2).

    Parameters
    ----------
    config : hyper-parameters (defaults: the thesis').
    device : 'auto' (CUDA when present, else CPU), 'cpu' or 'cuda'.

    Attributes
    ----------
    model_ : trained :class:`ForceLSTMAutoencoder`.
    force_scale_n_ : maximum training force, N (inputs are divided by it).
    grasp_types_ : grasp types seen in training.
    split_ : dict 'train' / 'val' / 'test' -> indices into the fitted data.
    history_ : :class:`TrainingHistory`.
    type_mean_ , type_std_ : dict type -> (T, k) mean and spread of the encoded mean trajectories
        of that type's training demonstrations (used by :meth:`generate`).
    data_hash_ : hash of the fitted data.
    """

    def __init__(self, config: DynamicForceSynergyConfig | None = None, device: str = "auto"):
        self.config = config or DynamicForceSynergyConfig()
        self.device = device

    # -- training --------------------------------------------------------------------------------
    def fit(
        self,
        sequences: np.ndarray,
        grasp_types: Sequence[str],
        checkpoint_dir: str | Path | None = None,
        checkpoint_every: int = 25,
        progress: bool = False,
        callback: Callable[[int, dict], None] | None = None,
    ) -> "DynamicForceSynergies":
        """Pre-train then train on (n, T, 18) N sequences; resumes from ``checkpoint_dir``.

        Parameters
        ----------
        sequences : (n, T, 18) N, on a common relative-time grid (see
            :func:`drake_prosthesis.synergies.force.relative_time_sequences`).
        grasp_types : (n,) labels.
        checkpoint_dir : folder for ``dynamic_checkpoint.pt``; if it holds a checkpoint of the
            same data and hyper-parameters, training continues from it.
        checkpoint_every : epochs between checkpoints (one is always written at the end).
        progress : show a tqdm progress bar.
        callback : called as ``callback(epoch, losses)`` after every epoch.
        """
        cfg = self.config
        x = check_forces(sequences, "sequences", ndim=3)
        labels = np.asarray([str(g) for g in grasp_types], dtype=object)
        if labels.shape != (x.shape[0],):
            raise UserError(f"need one grasp type per sequence ({x.shape[0]}), got {labels.size}")
        if x.shape[0] < 2 or x.shape[1] < 2:
            raise UserError(f"need at least 2 sequences of at least 2 samples, got {x.shape}")
        if np.any(x < 0):
            raise UserError("sequences contain negative normal forces")
        dev = resolve_device(self.device)
        self.device_ = str(dev)
        self.data_hash_ = data_hash(x, labels)
        self.grasp_types_ = list(dict.fromkeys(labels.tolist()))
        tr, va, te = split_indices(labels, cfg.val_fraction, cfg.test_fraction, cfg.seed)
        self.split_ = {"train": tr, "val": va, "test": te}
        self.force_scale_n_ = float(x[tr].max()) if x[tr].max() > 0 else 1.0
        self.n_time_ = x.shape[1]

        torch.manual_seed(cfg.seed)
        self.model_ = ForceLSTMAutoencoder(
            N_PADS, cfg.n_synergies, cfg.encoder_widths, cfg.decoder_widths
        ).to(dev)
        opt = torch.optim.Adam(self.model_.parameters(), lr=cfg.learning_rate)
        gen = torch.Generator(device=dev).manual_seed(cfg.seed)
        rng = np.random.default_rng(cfg.seed + 1)
        self.history_ = TrainingHistory()
        start_epoch = 0

        ckpt_path = Path(checkpoint_dir) / CHECKPOINT_NAME if checkpoint_dir else None
        if ckpt_path is not None and ckpt_path.exists():
            start_epoch, rng = self._resume(ckpt_path, opt, gen)

        xt = torch.as_tensor(x / self.force_scale_n_, dtype=torch.float32, device=dev)
        t = torch.linspace(0.0, 1.0, x.shape[1], device=dev)
        tr_labels = labels[tr]
        by_type = {g: tr[tr_labels == g] for g in dict.fromkeys(tr_labels.tolist())}
        total_epochs = cfg.pretrain_epochs + cfg.train_epochs

        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=total_epochs, initial=start_epoch, desc="dynamic force synergies",
                       unit="epoch")
        for epoch in range(start_epoch, total_epochs):
            t0 = time.perf_counter()
            phase = "pretrain" if epoch < cfg.pretrain_epochs else "train"
            self.model_.train()
            order = rng.permutation(tr)
            sums = {"total": 0.0, "reproduction": 0.0}
            for b in range(0, order.size, cfg.batch_size):
                idx = order[b:b + cfg.batch_size]
                f = xt[idx]
                f_hat, s_g, _, _ = self.model_(f, sample=True, generator=gen)
                if phase == "pretrain":
                    rep = cfg.alpha * torch.mean((f - f_hat) ** 2)
                    loss, terms = rep, {"reproduction": rep}
                else:
                    same_idx, diff_idx = self._pairs(idx, labels, by_type, rng)
                    m_s, lv_s = self.model_.encode(xt[same_idx])
                    s_same = self.model_.sample(m_s, lv_s, gen)
                    s_diff = None
                    if diff_idx is not None:
                        m_d, lv_d = self.model_.encode(xt[diff_idx])
                        s_diff = self.model_.sample(m_d, lv_d, gen)
                    terms = time_weighted_contrastive_loss(
                        f, f_hat, s_g, s_same, s_diff, t, cfg.alpha, cfg.beta, cfg.gamma,
                        cfg.margin, cfg.separation,
                    )
                    loss = terms["total"]
                if not torch.isfinite(loss):
                    raise RuntimeError(f"loss became {loss.item()} at epoch {epoch}")
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(self.model_.parameters(), cfg.grad_clip_norm)
                opt.step()
                sums["total"] += float(loss.detach()) * idx.size
                sums["reproduction"] += float(terms["reproduction"].detach()) * idx.size
            val = self._reproduction_mse(xt, va) if va.size else float("nan")
            h = self.history_
            h.epoch.append(epoch)
            h.phase.append(phase)
            h.train_total.append(sums["total"] / tr.size)
            h.train_reproduction.append(sums["reproduction"] / tr.size)
            h.val_reproduction.append(val)
            h.seconds.append(time.perf_counter() - t0)
            if callback is not None:
                callback(epoch, {"phase": phase, "train_total": h.train_total[-1],
                                 "val_reproduction": val})
            if bar is not None:
                bar.update(1)
                bar.set_postfix(phase=phase, loss=f"{h.train_total[-1]:.4g}", val=f"{val:.4g}")
            done = epoch + 1
            if ckpt_path is not None and (done % checkpoint_every == 0 or done == total_epochs):
                self._checkpoint(ckpt_path, opt, gen, rng, done)
        if bar is not None:
            bar.close()
        self._fit_type_statistics(xt, labels)
        return self

    @staticmethod
    def _pairs(idx, labels, by_type, rng):
        same, diff = [], []
        types = list(by_type)
        for i in idx:
            g = labels[i]
            pool = by_type[g]
            others = pool[pool != i]
            same.append(rng.choice(others) if others.size else i)
            other_types = [h for h in types if h != g]
            if other_types:
                diff.append(rng.choice(by_type[other_types[rng.integers(len(other_types))]]))
        return np.asarray(same), (np.asarray(diff) if len(diff) == len(idx) else None)

    @torch.no_grad()
    def _reproduction_mse(self, xt: torch.Tensor, idx: np.ndarray) -> float:
        self.model_.eval()
        f = xt[idx]
        f_hat, *_ = self.model_(f, sample=False)
        return float(torch.mean((f - f_hat) ** 2))

    @torch.no_grad()
    def _fit_type_statistics(self, xt: torch.Tensor, labels: np.ndarray) -> None:
        self.model_.eval()
        tr = self.split_["train"]
        mean, _ = self.model_.encode(xt[tr])
        mean = mean.cpu().numpy()
        self.type_mean_, self.type_std_ = {}, {}
        for g in self.grasp_types_:
            m = mean[labels[tr] == g]
            if m.size == 0:
                continue
            self.type_mean_[g] = m.mean(axis=0)
            self.type_std_[g] = m.std(axis=0)

    # -- checkpoints -----------------------------------------------------------------------------
    def _checkpoint(self, path: Path, opt, gen, rng, epoch: int) -> None:
        """Write the training state; only the epoch counts may change before resuming."""
        path.parent.mkdir(parents=True, exist_ok=True)
        state = {
            "format": MODEL_FORMAT,
            "epoch": epoch,
            "data_hash": self.data_hash_,
            "config": json.dumps(asdict(self.config)),
            "model": self.model_.state_dict(),
            "optimizer": opt.state_dict(),
            "torch_rng": gen.get_state(),
            "numpy_rng": json.dumps(rng.bit_generator.state),
            "history": json.dumps(asdict(self.history_)),
        }
        tmp = path.with_suffix(".tmp")
        torch.save(state, tmp)
        os.replace(tmp, path)  # atomic: an interrupted write never leaves a broken checkpoint

    def _resume(self, path: Path, opt, gen):
        try:
            state = torch.load(path, map_location=self.model_.fc_mean.weight.device,
                               weights_only=True)
        except Exception as err:  # noqa: BLE001 - any unreadable file is a user-facing error
            raise UserError(f"{path}: unreadable checkpoint ({err}); delete it to start over")
        if state.get("data_hash") != self.data_hash_ or _without_epochs(
            json.loads(state.get("config", "{}"))
        ) != _without_epochs(json.loads(json.dumps(asdict(self.config)))):
            raise UserError(
                f"{path} was written for other data or hyper-parameters; "
                "delete it or choose another output folder"
            )
        total = self.config.pretrain_epochs + self.config.train_epochs
        if int(state["epoch"]) > total:
            raise UserError(
                f"{path} holds {state['epoch']} trained epochs, more than the {total} asked for"
            )
        self.model_.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        gen.set_state(state["torch_rng"].cpu())  # generator states are CPU byte tensors
        rng = np.random.default_rng()
        rng.bit_generator.state = json.loads(state["numpy_rng"])
        self.history_ = TrainingHistory(**json.loads(state["history"]))
        self.resumed_from_epoch_ = int(state["epoch"])
        return int(state["epoch"]), rng

    # -- use -------------------------------------------------------------------------------------
    def _check_fitted(self) -> None:
        if not hasattr(self, "model_"):
            raise UserError("DynamicForceSynergies is not fitted; call fit() or load()")

    def _tensor(self, sequences) -> torch.Tensor:
        x = check_forces(sequences, "sequences", ndim=3)
        dev = self.model_.fc_mean.weight.device
        return torch.as_tensor(x / self.force_scale_n_, dtype=torch.float32, device=dev)

    @torch.no_grad()
    def encode(self, sequences: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n, T, 18) N -> synergy mean and log-variance trajectories, each (n, T, k)."""
        self._check_fitted()
        self.model_.eval()
        m, lv = self.model_.encode(self._tensor(sequences))
        return m.cpu().numpy(), lv.cpu().numpy()

    @torch.no_grad()
    def decode(self, synergies: np.ndarray) -> np.ndarray:
        """(n, T, k) synergy trajectories -> (n, T, 18) N force patterns."""
        self._check_fitted()
        s = np.asarray(synergies, dtype=float)
        k = self.config.n_synergies
        if s.ndim != 3 or s.shape[-1] != k:
            raise UserError(f"synergies must have shape (n, T, {k}), got {s.shape}")
        if not np.all(np.isfinite(s)):
            raise UserError("synergies contain NaN or infinite values")
        self.model_.eval()
        dev = self.model_.fc_mean.weight.device
        f = self.model_.decode(torch.as_tensor(s, dtype=torch.float32, device=dev))
        return f.cpu().numpy() * self.force_scale_n_

    def reproduce(self, sequences: np.ndarray) -> np.ndarray:
        """Encode (mean, no sampling) and decode: (n, T, 18) N -> (n, T, 18) N."""
        return self.decode(self.encode(sequences)[0])

    def generate(
        self, grasp_type: str, n_samples: int = 1, variation: float = 1.0, seed: int = 0
    ) -> np.ndarray:
        """New temporal force patterns of a grasp type from the dynamic synergy space (4.3.3).

        A synergy trajectory is placed in the type's region of the space: the mean encoded
        trajectory of its training demonstrations plus ``z * variation * std`` with one
        z ~ N(0, I_k) per sample; the decoder turns it into forces (clipped at 0 N).

        Returns
        -------
        (n_samples, T, 18) N.
        """
        self._check_fitted()
        if grasp_type not in self.type_mean_:
            raise UserError(
                f"unknown grasp type {grasp_type!r}; known: {', '.join(self.type_mean_)}"
            )
        rng = np.random.default_rng(seed)
        m, sd = self.type_mean_[grasp_type], self.type_std_[grasp_type]
        z = rng.standard_normal((n_samples, 1, m.shape[-1]))
        return np.maximum(self.decode(m[None] + z * float(variation) * sd[None]), 0.0)

    # -- persistence -----------------------------------------------------------------------------
    def save(self, path: str | Path, metadata: dict | None = None) -> None:
        """Write weights and metadata (format, package version, data hash, hyper-parameters)."""
        self._check_fitted()
        from drake_prosthesis import __version__

        meta = {
            "format": MODEL_FORMAT,
            "package_version": __version__,
            "torch_version": torch.__version__,
            "data_hash": self.data_hash_,
            "hyper_parameters": asdict(self.config),
            "grasp_types": self.grasp_types_,
            "force_scale_n": self.force_scale_n_,
            "n_time": self.n_time_,
            "split_sizes": {k: int(v.size) for k, v in self.split_.items()},
            "epochs_trained": len(self.history_.epoch),
            **(metadata or {}),
        }
        state = {
            "metadata": json.dumps(meta),
            "model": {k: v.cpu() for k, v in self.model_.state_dict().items()},
            "split": {k: torch.as_tensor(v) for k, v in self.split_.items()},
            "type_mean": {g: torch.as_tensor(v) for g, v in self.type_mean_.items()},
            "type_std": {g: torch.as_tensor(v) for g, v in self.type_std_.items()},
            "history": json.dumps(asdict(self.history_)),
        }
        torch.save(state, path)

    @classmethod
    def load(cls, path: str | Path, device: str = "auto") -> "DynamicForceSynergies":
        """Load a model written by :meth:`save` onto ``device``."""
        try:
            state = torch.load(path, map_location="cpu", weights_only=True)
            meta = json.loads(state["metadata"])
        except Exception as err:  # noqa: BLE001
            raise UserError(f"{path}: not a dynamic force synergy model ({err})") from err
        if meta.get("format") != MODEL_FORMAT:
            raise UserError(f"{path}: format {meta.get('format')!r}, expected {MODEL_FORMAT!r}")
        hp = meta["hyper_parameters"]
        self = cls(DynamicForceSynergyConfig(**hp), device=device)
        dev = resolve_device(device)
        self.model_ = ForceLSTMAutoencoder(
            N_PADS, hp["n_synergies"], hp["encoder_widths"], hp["decoder_widths"]
        )
        self.model_.load_state_dict(state["model"])
        self.model_.to(dev)
        self.device_ = str(dev)
        self.metadata_ = meta
        self.data_hash_ = meta["data_hash"]
        self.grasp_types_ = list(meta["grasp_types"])
        self.force_scale_n_ = float(meta["force_scale_n"])
        self.n_time_ = int(meta["n_time"])
        self.split_ = {k: v.numpy() for k, v in state["split"].items()}
        self.type_mean_ = {g: v.numpy() for g, v in state["type_mean"].items()}
        self.type_std_ = {g: v.numpy() for g, v in state["type_std"].items()}
        self.history_ = TrainingHistory(**json.loads(state["history"]))
        return self
