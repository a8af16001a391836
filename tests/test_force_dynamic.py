"""LSTM autoencoder of the dynamic force synergies (thesis 4.3.2, Fig. 4.11, Eq. 4.2, Eq. 4.3)."""

import numpy as np
import pytest
import torch
from test_force_toydata import make_sequences

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.force_dynamic import (
    CHECKPOINT_NAME,
    DynamicForceSynergies,
    DynamicForceSynergyConfig,
    ForceLSTMAutoencoder,
    split_indices,
    time_weighted_contrastive_loss,
)

torch.set_num_threads(1)


def tiny_config(**kw):
    base = dict(pretrain_epochs=4, train_epochs=4, batch_size=16, seed=0)
    base.update(kw)
    return DynamicForceSynergyConfig(**base)


@pytest.fixture(scope="module")
def data():
    return make_sequences(n_per_type=6, n_time=12)


def test_network_structure_and_shapes():
    net = ForceLSTMAutoencoder()
    assert [l.hidden_size for l in net.encoder] == [18, 13]
    assert [l.hidden_size for l in net.decoder] == [13, 18]
    assert net.fc_mean.out_features == net.fc_logvar.out_features == 8
    f = torch.rand(3, 10, 18)
    f_hat, s, mean, logvar = net(f)
    assert f_hat.shape == (3, 10, 18)
    assert s.shape == mean.shape == logvar.shape == (3, 10, 8)
    # mean decoding is deterministic, sampling is not
    a, *_ = net(f, sample=False)
    b, *_ = net(f, sample=False)
    assert torch.equal(a, b)


def test_sampling_follows_eq_4_2():
    mean = torch.full((20000, 1, 2), 0.5)
    logvar = torch.log(torch.tensor([0.25, 4.0])).expand(20000, 1, 2)
    g = torch.Generator().manual_seed(0)
    s = ForceLSTMAutoencoder.sample(mean, logvar, g)
    assert s.mean(dim=(0, 1)).numpy() == pytest.approx([0.5, 0.5], abs=0.05)
    assert s.std(dim=(0, 1)).numpy() == pytest.approx([0.5, 2.0], rel=0.03)
    g = torch.Generator().manual_seed(3)
    eps = torch.randn(mean.shape, generator=g)
    s2 = ForceLSTMAutoencoder.sample(mean, logvar, torch.Generator().manual_seed(3))
    assert torch.allclose(s2, mean + eps * torch.exp(0.5 * logvar))


def test_each_loss_term_against_its_definition():
    g = torch.Generator().manual_seed(0)
    B, T, K = 2, 5, 8
    f, f_hat = torch.rand(B, T, 18, generator=g), torch.rand(B, T, 18, generator=g)
    s_g, s_same, s_diff = (torch.rand(B, T, K, generator=g) for _ in range(3))
    t = torch.linspace(0, 1, T)
    out = time_weighted_contrastive_loss(f, f_hat, s_g, s_same, s_diff, t)
    rep = ((f - f_hat) ** 2).mean()
    same = np.mean([t[j] * ((s_g[b, j] - s_same[b, j]) ** 2).mean()
                    for b in range(B) for j in range(T)])
    gaps = [0.15 - t[j] * ((s_g[b, j] - s_diff[b, j]) ** 2).mean()
            for b in range(B) for j in range(T)]
    assert out["reproduction"].item() == pytest.approx(1.0 * rep.item(), rel=1e-6)
    assert out["same"].item() == pytest.approx(0.05 * same, rel=1e-5)
    assert out["different"].item() == pytest.approx(
        0.005 * np.mean([max(0.0, float(x)) for x in gaps]), rel=1e-5)
    lin = time_weighted_contrastive_loss(f, f_hat, s_g, s_same, s_diff, t, separation="linear")
    assert lin["different"].item() == pytest.approx(0.005 * float(np.mean(gaps)), rel=1e-5)
    assert out["total"].item() == pytest.approx(
        sum(out[k].item() for k in ("reproduction", "same", "different")), rel=1e-6)
    # the time weight: at t = 0 neither contrastive term sees the synergies
    t0 = torch.zeros(T)
    z = time_weighted_contrastive_loss(f, f_hat, s_g, s_same, s_diff, t0)
    assert z["same"].item() == 0.0 and z["different"].item() == pytest.approx(0.005 * 0.15)


def test_thesis_defaults():
    c = DynamicForceSynergyConfig()
    assert (c.alpha, c.beta, c.gamma, c.margin) == (1.0, 0.05, 0.005, 0.15)
    assert (c.learning_rate, c.grad_clip_norm) == (1e-3, 0.5)
    assert (c.pretrain_epochs, c.train_epochs) == (1500, 1500)
    assert c.n_synergies == 8


def test_split_is_disjoint_and_stratified():
    labels = ["a"] * 20 + ["b"] * 10 + ["c"] * 2
    tr, va, te = split_indices(labels, 0.1, 0.1, seed=0)
    allidx = np.concatenate([tr, va, te])
    assert np.array_equal(np.sort(allidx), np.arange(32))
    lab = np.asarray(labels)
    assert set(lab[te]) == {"a", "b"} and set(lab[va]) == {"a", "b"}
    assert (lab[tr] == "c").sum() == 2


def test_short_training_lowers_the_loss(data):
    x, y = data
    model = DynamicForceSynergies(
        tiny_config(pretrain_epochs=30, train_epochs=5, batch_size=4), device="cpu")
    model.fit(x, y)
    h = model.history_
    assert len(h.epoch) == 35 and h.phase[0] == "pretrain" and h.phase[-1] == "train"
    pre = [v for v, p in zip(h.train_reproduction, h.phase) if p == "pretrain"]
    assert pre[-1] < 0.6 * pre[0]
    assert h.val_reproduction[29] < 0.6 * h.val_reproduction[0]
    rec = model.reproduce(x)
    assert rec.shape == x.shape
    g = model.generate("tripod", n_samples=2)
    assert g.shape == (2, 12, 18) and np.all(g >= 0)


def test_save_load_keeps_outputs_and_metadata(data, tmp_path):
    x, y = data
    model = DynamicForceSynergies(tiny_config(), device="cpu").fit(x, y)
    path = tmp_path / "dyn.pt"
    model.save(path, metadata={"data": "toy"})
    back = DynamicForceSynergies.load(path, device="cpu")
    meta = back.metadata_
    assert meta["data"] == "toy" and meta["data_hash"] == model.data_hash_
    assert meta["hyper_parameters"]["beta"] == 0.05 and "package_version" in meta
    assert np.allclose(back.reproduce(x), model.reproduce(x), atol=1e-6)
    assert np.allclose(back.generate("lateral", seed=2), model.generate("lateral", seed=2))
    assert np.array_equal(back.split_["test"], model.split_["test"])


def test_resume_continues_where_training_stopped(data, tmp_path):
    x, y = data
    cfg = tiny_config(pretrain_epochs=3, train_epochs=3)
    full = DynamicForceSynergies(cfg, device="cpu").fit(x, y, checkpoint_dir=tmp_path / "a",
                                                        checkpoint_every=2)
    # interrupted after epoch 4: emulate by stopping the callback
    class Stop(Exception):
        pass

    def stop_after_4(epoch, _):
        if epoch == 3:
            raise Stop

    part = DynamicForceSynergies(cfg, device="cpu")
    with pytest.raises(Stop):
        part.fit(x, y, checkpoint_dir=tmp_path / "b", checkpoint_every=2, callback=stop_after_4)
    assert (tmp_path / "b" / CHECKPOINT_NAME).exists()
    resumed = DynamicForceSynergies(cfg, device="cpu").fit(x, y, checkpoint_dir=tmp_path / "b")
    assert resumed.resumed_from_epoch_ == 2
    assert resumed.history_.epoch == list(range(6))
    # same seeds, same data: the resumed run ends exactly where the uninterrupted one did
    assert np.allclose(resumed.history_.train_total, full.history_.train_total, rtol=1e-5)
    assert np.allclose(resumed.reproduce(x), full.reproduce(x), atol=1e-5)


def test_resume_extends_training_with_more_epochs(data, tmp_path):
    x, y = data
    DynamicForceSynergies(tiny_config(pretrain_epochs=2, train_epochs=1), device="cpu").fit(
        x, y, checkpoint_dir=tmp_path)
    more = DynamicForceSynergies(tiny_config(pretrain_epochs=2, train_epochs=3), device="cpu")
    more.fit(x, y, checkpoint_dir=tmp_path)
    assert more.resumed_from_epoch_ == 3 and len(more.history_.epoch) == 5
    with pytest.raises(UserError, match="more than the 2 asked for"):
        DynamicForceSynergies(tiny_config(pretrain_epochs=1, train_epochs=1), device="cpu").fit(
            x, y, checkpoint_dir=tmp_path)


def test_resume_refuses_other_data(data, tmp_path):
    x, y = data
    DynamicForceSynergies(tiny_config(pretrain_epochs=1, train_epochs=0), device="cpu").fit(
        x, y, checkpoint_dir=tmp_path)
    with pytest.raises(UserError, match="other data or hyper-parameters"):
        DynamicForceSynergies(tiny_config(pretrain_epochs=1, train_epochs=0),
                              device="cpu").fit(x * 2, y, checkpoint_dir=tmp_path)


def test_clear_errors(data, tmp_path):
    x, y = data
    m = DynamicForceSynergies(tiny_config(), device="cpu")
    with pytest.raises(UserError, match="3 dimensions"):
        m.fit(x[0], y)
    with pytest.raises(UserError, match="18 pad forces"):
        m.fit(x[..., :17], y)
    bad = x.copy()
    bad[1, 2, 3] = np.inf
    with pytest.raises(UserError, match="NaN or infinite"):
        m.fit(bad, y)
    with pytest.raises(UserError, match="negative"):
        m.fit(-x, y)
    with pytest.raises(UserError, match="not fitted"):
        m.reproduce(x)
    with pytest.raises(UserError, match="last decoder layer"):
        DynamicForceSynergyConfig(decoder_widths=(13, 10))
    (tmp_path / "x.pt").write_bytes(b"junk")
    with pytest.raises(UserError, match="not a dynamic force synergy model"):
        DynamicForceSynergies.load(tmp_path / "x.pt")
