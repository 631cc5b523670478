"""ftquad's outputs through the field's own readers: TensorBoard's EventAccumulator on a
training run's event file, Python's onnxruntime on the ONNX export."""
import glob
import json
import os
import subprocess

import numpy as np
import pytest

SOURCE = os.environ.get("FTQUAD_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("FTQUAD_BINARY", "build/ftquad")
SHIPPED = os.path.join(SOURCE, "results/failure_jt_cnn/policy.pt")


def number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)  # JSON's numbers, as MetricsLog picks them


def ftquad(*args, **kw):
    return subprocess.run([BINARY, *args], check=True, capture_output=True, text=True, **kw).stdout


def test_tensorboards_reader_gets_every_scalar_of_metrics_jsonl(tmp_path):
    event_accumulator = pytest.importorskip("tensorboard.backend.event_processing.event_accumulator")
    run = tmp_path / "run"
    ftquad("train", "--envs", "8", "--threads", "1", "--frames", "384", "--run-dir", str(run), "--set", "ppo.steps_per_env=16",
           "--set", "train.progress=off", "--set", "train.eval.every=2", "--set", "train.eval.episodes=2",
           "--set", "train.eval.seconds=1")
    assert len(glob.glob(str(run / "events.out.tfevents.*"))) == 1
    # What metrics.jsonl holds, as MetricsLog logs it: every number, nested ones as "a/b", at step = frames.
    expected = {}
    for line in (run / "metrics.jsonl").read_text().splitlines():
        j = json.loads(line)
        flat = {k: v for k, v in j.items() if number(v)}
        flat.update({f"{k}/{s}": x for k, v in j.items() if isinstance(v, dict) for s, x in v.items() if number(x)})
        for tag, value in flat.items():
            expected.setdefault(tag, []).append((j["frames"], value))
    acc = event_accumulator.EventAccumulator(str(run), size_guidance={event_accumulator.SCALARS: 0})
    acc.Reload()
    assert sorted(acc.Tags()["scalars"]) == sorted(expected)
    assert "check/survival" in expected and len(expected["iteration"]) == 3
    for tag, points in expected.items():
        events = acc.Scalars(tag)
        assert [e.step for e in events] == [step for step, _ in points], tag
        np.testing.assert_allclose([e.value for e in events], [v for _, v in points], rtol=1e-6, atol=1e-30, err_msg=tag)


def test_onnxruntime_gives_ftquad_infers_actions(tmp_path):
    ort = pytest.importorskip("onnxruntime")
    onnx, ts = tmp_path / "policy.onnx", tmp_path / "policy.ts"
    ftquad("export", "--format", "onnx", "--checkpoint", SHIPPED, "--out", str(onnx))
    ftquad("export", "--checkpoint", SHIPPED, "--out", str(ts))
    session = ort.InferenceSession(str(onnx), providers=["CPUExecutionProvider"])
    assert [i.name for i in session.get_inputs()] == ["history"]
    histories = np.random.default_rng(7).normal(size=(3, 50, 42)).astype(np.float32)
    for h in histories:
        (actions,) = session.run(["actions"], {"history": h[None]})
        (tmp_path / "h.json").write_text(json.dumps({"history": h.tolist()}))
        expected = json.loads(ftquad("infer", "--policy", str(ts), "--history", str(tmp_path / "h.json"), "--json"))["actions"]
        assert actions.shape == (1, 12)
        np.testing.assert_allclose(actions[0], expected, rtol=0, atol=1e-5)
