"""Palm camera and object recognizers (confusion-matrix model and CNN) on held-out views."""

import numpy as np
import pytest
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_prosthesis.systems.camera import ViewRenderer, add_palm_camera, object_labels
from drake_prosthesis.systems.recognizer import (DEFAULT_CLASSES, UNKNOWN, CnnRecognizer,
                                                 ConfusionMatrixRecognizer, PalmCnnModel, RecognizerParams)
from drake_prosthesis.testing import add_forearm_rig

HELD_OUT_SEED = 4242  # training used seeds 0 and 1000


@pytest.fixture(scope="module")
def views():
    vr = ViewRenderer(list(DEFAULT_CLASSES))
    rng = np.random.default_rng(HELD_OUT_SEED)
    colors, labels, truth = [], [], []
    for k, n in enumerate(DEFAULT_CLASSES):
        for _ in range(4):
            c, l = vr.render(vr.random_view(n, rng))
            colors.append(c)
            labels.append(l)
            truth.append(k)
    return vr, np.stack(colors), np.stack(labels), np.array(truth)


def test_confusion_model_truth_and_accuracy(views):
    vr, colors, labels, truth = views
    perfect = ConfusionMatrixRecognizer(DEFAULT_CLASSES, vr.labels, confusion=1.0)
    assert [perfect.true_class(l) for l in labels] == truth.tolist()
    model = ConfusionMatrixRecognizer(DEFAULT_CLASSES, vr.labels, confusion=0.8, seed=3)
    answers = [model.classify(colors[i % len(truth)], labels[i % len(truth)], i + 1) for i in range(600)]
    correct = np.array([a[0] == truth[i % len(truth)] for i, a in enumerate(answers)])
    assert correct.mean() == pytest.approx(0.8, abs=0.05)
    conf = np.array([a[1] for a in answers])
    assert conf[correct].mean() > conf[~correct].mean() + 0.2
    # Same seed and capture index: same answer.
    assert model.classify(colors[0], labels[0], 7) == model.classify(colors[0], labels[0], 7)


def test_confusion_matrix_rows_are_followed(views):
    vr, colors, labels, truth = views
    K = len(DEFAULT_CLASSES)
    C = np.eye(K)
    C[4] = 0.0
    C[4, 3] = 1.0  # lemons always taken for bananas
    model = ConfusionMatrixRecognizer(DEFAULT_CLASSES, vr.labels, confusion=C)
    lemon = np.flatnonzero(truth == 4)[0]
    assert model.classify(colors[lemon], labels[lemon], 1)[0] == 3
    with pytest.raises(ValueError, match="confusion"):
        ConfusionMatrixRecognizer(DEFAULT_CLASSES, vr.labels, confusion=np.eye(3))


def test_nothing_in_view_or_low_confidence_is_unknown(views):
    vr, colors, labels, truth = views
    model = ConfusionMatrixRecognizer(DEFAULT_CLASSES, vr.labels)
    assert model.classify(colors[0], np.zeros_like(labels[0]), 1) == (UNKNOWN, 0.0)
    assert model._decide(2, 0.3) == (UNKNOWN, 0.3)


def test_cnn_held_out_accuracy(views):
    vr, colors, labels, truth = views
    model = PalmCnnModel.load()
    assert model.class_names == list(DEFAULT_CLASSES)
    assert model.metadata["held_out_accuracy"] > 0.9
    assert "synthetic" in model.metadata["data"]
    acc = np.mean(np.argmax(model.predict_proba(colors), axis=1) == truth)
    assert acc >= 0.85, f"CNN accuracy on held-out renders {acc:.2f}"
    rec = CnnRecognizer(model)
    hits = [rec.classify(colors[i], labels[i], i + 1)[0] == truth[i] for i in range(0, len(truth), 4)]
    assert np.mean(hits) >= 0.8


def test_camera_captures_on_request_and_recognizer_reports_after_latency():
    b = DiagramBuilder()
    rig = add_forearm_rig(b, objects={"wood_block": (Box(0.085, 0.085, 0.2), RigidTransform([0, 0, 0.1]))})
    pose = np.array([0.0, 0.0, 0.45, 0.0, 0.0, np.pi])
    src = b.AddSystem(ConstantVectorSource(np.concatenate([pose, np.zeros(6)])))
    b.Connect(src.get_output_port(), rig.desired_state_input_port)
    cam = add_palm_camera(b, rig.plant, rig.scene_graph, rig.plant.GetFrameByName("palm_camera", rig.prosthesis))
    request = b.AddSystem(ConstantVectorSource([0.0]))
    b.Connect(request.get_output_port(), cam.GetInputPort("capture_request"))
    rec = b.AddSystem(ConfusionMatrixRecognizer(DEFAULT_CLASSES, object_labels(rig.plant, rig.objects), confusion=1.0,
                                                params=RecognizerParams(latency_s=0.2)))
    for port in ("color_image", "label_image", "capture_count"):
        b.Connect(cam.GetOutputPort(port), rec.GetInputPort(port))
    diagram = b.Build()
    sim = Simulator(diagram)
    root = sim.get_mutable_context()
    rig.set_mount_pose(rig.plant.GetMyMutableContextFromRoot(root), pose)
    sim.AdvanceTo(0.3)
    cam_ctx, rec_ctx = cam.GetMyContextFromRoot(root), rec.GetMyContextFromRoot(root)
    assert cam.GetOutputPort("capture_count").Eval(cam_ctx)[0] == 0      # no request, no render
    request.get_mutable_source_value(request.GetMyMutableContextFromRoot(root)).SetFromVector([1.0])
    sim.AdvanceTo(0.4)
    assert cam.GetOutputPort("capture_count").Eval(cam_ctx)[0] == 1
    t_cap = cam.GetOutputPort("capture_time").Eval(cam_ctx)[0]
    assert rec.GetOutputPort("recognition_count").Eval(rec_ctx)[0] == 0  # still thinking
    sim.AdvanceTo(t_cap + 0.25)
    assert rec.GetOutputPort("recognition_count").Eval(rec_ctx)[0] == 1
    assert rec.GetOutputPort("object_class").Eval(rec_ctx)[0] == DEFAULT_CLASSES.index("wood_block")
    image = cam.GetOutputPort("color_image").Eval(cam_ctx).data
    assert image.shape[:2] == (64, 64) and image[:, :, :3].std() > 5   # a real render, not blank


def test_measured_confusion_is_the_shipped_cnns_held_out_matrix():
    import json

    from drake_prosthesis.systems.recognizer import measured_confusion, shipped_weights_path

    meta = json.loads(shipped_weights_path().with_suffix(".json").read_text())
    C = measured_confusion(DEFAULT_CLASSES)
    assert np.allclose(C.sum(axis=1), 1.0)
    counts = np.asarray(meta["held_out_confusion"], float)
    assert np.trace(counts) / counts.sum() == pytest.approx(meta["held_out_accuracy"])  # the same renders
    assert np.isclose(np.mean(np.diag(C)), meta["held_out_accuracy"])
    # an object the CNN was not trained on: its mean accuracy, errors spread evenly
    C13 = measured_confusion(list(DEFAULT_CLASSES) + ["pear"])
    assert C13.shape == (13, 13) and C13[12, 12] == pytest.approx(meta["held_out_accuracy"])
    assert np.allclose(C13[:12, :12], C)
