"""ftquad.teacher: the teacher task's rules in Python, equal to the C++ trainer's."""
import json
import os
import subprocess

import pytest

import ftquad
from ftquad import teacher

SOURCE = os.environ.get("FTQUAD_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("FTQUAD_BINARY", "build/ftquad")
SHIPPED = os.path.join(SOURCE, "results/failure_jt_cnn")


def test_penalty_weight_follows_the_trainers_curriculum():
    assert teacher.penalty_weight(0, 1000) == pytest.approx(0.03)
    assert teacher.penalty_weight(250, 1000) == pytest.approx(0.03 ** 0.5)
    assert teacher.penalty_weight(500, 1000) == teacher.penalty_weight(900, 1000) == 1.0


def test_the_check_gives_ftquad_evals_numbers(tmp_path):
    """The shipped student through teacher.check and through `ftquad eval` (the C++ check's
    evaluation) with the same seed: the same episodes, the same figures."""
    pytest.importorskip("torch")
    policy = ftquad.load_policy(os.path.join(SHIPPED, "policy.pt"))
    mine = teacher.check(lambda obs, info: policy(info["history"]), os.path.join(SHIPPED, "config.yaml"), seed=77,
                         episodes=4, seconds=4.0)
    out = tmp_path / "eval.json"
    subprocess.run([BINARY, "eval", "--checkpoint", os.path.join(SHIPPED, "policy.pt"), "--episodes", "4", "--seconds", "4",
                    "--seed", "77", "--failures", "off", "--threads", "1", "--json", str(out)], check=True, capture_output=True)
    theirs = json.loads(out.read_text())
    assert mine["survival"] == theirs["survival"]
    assert mine["forward_velocity"] == pytest.approx(theirs["forward_velocity"], rel=1e-6)
    assert mine["mean_return"] == pytest.approx(theirs["mean_return"], rel=1e-6)
    assert mine["passed"] == (theirs["forward_velocity"] >= 0.4 and theirs["survival"] >= 0.9)
