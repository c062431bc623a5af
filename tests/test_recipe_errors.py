"""Malformed recipes, one per rule: `embody validate` exits 2 with one line naming the field, and no traceback.

Each case is a small recipe that extends a paper preset (or replaces it) and breaks one rule. The cases cover
every component type's parameters (planar_biped, slope, pneumatic_spring, quasi_direct_drive, servo,
joint_spring, forward_velocity, pelvis_height, dreamerv2), the control, camera, observation and train sections,
the cross-field rules, unsafe names, and YAML/extends mistakes. They run in-process through `embody.cli.main`.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from conftest import PRESETS

from embody.cli import main

PASSIVE = PRESETS / "passive_walk.yaml"
TORQUE = PRESETS / "torque_walk.yaml"

# (id, base preset or None for a recipe without extends, YAML body, field path, text the message must contain)
CASES: list[tuple[str, Path | None, str, str, str]] = [
    # name and top level
    ("name-parent-dirs", PASSIVE, "name: '../../etc/evil'", "name", "not a safe directory name"),
    ("name-leading-dot", PASSIVE, "name: .hidden", "name", "'.hidden'"),
    ("name-slash", PASSIVE, "name: runs/x", "name", "'runs/x'"),
    ("name-deleted", PASSIVE, "name: null", "name", "required field missing"),
    ("top-level-typo", PASSIVE, "nmae: x", "nmae", "did you mean 'name'"),
    # control: cross-field timing rules, ranges, finiteness
    ("dt-not-multiple", PASSIVE, "control: {dt: 0.00125}", "control.dt", "not a whole multiple of physics_dt"),
    (
        "physics-dt-longer",
        PASSIVE,
        "control: {dt: 0.002, physics_dt: 0.005}",
        "control.physics_dt",
        "longer than the control step",
    ),
    ("physics-dt-too-small", PASSIVE, "control: {physics_dt: 1.0e-7}", "control.physics_dt", "0.00001"),
    ("dt-too-long", PASSIVE, "control: {dt: 5.0}", "control.dt", "less than or equal to 1"),
    ("dt-nan", PASSIVE, "control: {dt: .nan}", "control.dt", "finite"),
    ("episode-steps-zero", PASSIVE, "control: {episode_steps: 0}", "control.episode_steps", "greater than 0"),
    ("reset-noise-negative", PASSIVE, "control: {reset_noise: -0.1}", "control.reset_noise", "-0.1"),
    ("kl-free-quoted-inf", PASSIVE, "agent: {kl_free: 'inf'}", "agent.kl_free", "finite"),
    ("fall-height-inf", PASSIVE, "control: {fall_height: .inf}", "control.fall_height", "finite"),
    # camera and observation
    ("camera-distance-absurd", PASSIVE, "camera: {distance: 1.0e6}", "camera.distance", "100"),
    ("camera-fovy-180", PASSIVE, "camera: {fovy: 180}", "camera.fovy", "less than 180"),
    ("camera-elevation-vertical", PASSIVE, "camera: {elevation: 90}", "camera.elevation", "89"),
    ("image-too-wide", PASSIVE, "observation: {width: 100000, height: 100000}", "observation.width", "640"),
    ("image-too-high", PASSIVE, "observation: {height: 1000}", "observation.height", "480"),
    ("image-zero", PASSIVE, "observation: {width: 0}", "observation.width", "greater than 0"),
    ("observation-type", PASSIVE, "observation: {type: depth}", "observation", "'pixels', 'state'"),
    # train budgets
    ("train-steps-negative", PASSIVE, "train: {steps: -1}", "train.steps", "greater than 0"),
    ("train-checkpoint-every-zero", PASSIVE, "train: {checkpoint_every: 0}", "train.checkpoint_every", "0"),
    ("train-keep-checkpoints-zero", PASSIVE, "train: {keep_checkpoints: 0}", "train.keep_checkpoints", "1"),
    ("train-replay-zero", PASSIVE, "train: {replay_capacity: 0}", "train.replay_capacity", "greater than 0"),
    (
        "train-eval-episodes-zero",
        PASSIVE,
        "train: {eval_episodes: 0}",
        "train.eval_episodes",
        "greater than 0",
    ),
    ("train-prefill-negative", PASSIVE, "train: {prefill_episodes: -3}", "train.prefill_episodes", "-3"),
    ("train-unknown-key", PASSIVE, "train: {stpes: 10}", "train.stpes", "did you mean 'steps'"),
    # agent: dreamerv2
    ("agent-size", PASSIVE, "agent: {size: huge}", "agent.size", "'tiny', 'dmc' or 'paper'"),
    ("agent-batch-size-zero", PASSIVE, "agent: {batch_size: 0}", "agent.batch_size", "greater than 0"),
    ("agent-discount-above-one", PASSIVE, "agent: {discount: 1.5}", "agent.discount", "1.5"),
    ("agent-lr-negative", PASSIVE, "agent: {model_lr: -0.001}", "agent.model_lr", "greater than 0"),
    ("agent-type-typo", PASSIVE, "agent: {type: dreamerv3}", "agent.type", "did you mean 'dreamerv2'"),
    # body: planar_biped
    ("body-type-typo", PASSIVE, "body: {type: planar_bipd}", "body.type", "did you mean 'planar_biped'"),
    (
        "body-segment-mass",
        PASSIVE,
        "body: {femur: {length: 0.3, mass: -1, inertia: 0.01}}",
        "body.femur.mass",
        "-1",
    ),
    (
        "body-segment-missing",
        PASSIVE,
        "body: {tibia: {length: 0.4}}",
        "body.tibia.mass",
        "required field missing",
    ),
    ("body-hip-width", PASSIVE, "body: {hip_width: 10}", "body.hip_width", "less than or equal to 1"),
    ("body-radius-zero", PASSIVE, "body: {radius: 0}", "body.radius", "greater than 0"),
    ("body-pelvis-mass", PASSIVE, "body: {pelvis_mass: 1.0e6}", "body.pelvis_mass", "1000"),
    ("body-limit-solref", PASSIVE, "body: {limit_solref: [0, 1]}", "body.limit_solref[0]", "greater than 0"),
    (
        "body-joint-range-order",
        PASSIVE,
        "body: {joint_range_deg: {knee: [140, 0]}}",
        "body.joint_range_deg",
        "lower < upper",
    ),
    (
        "body-joint-range-key",
        PASSIVE,
        "body: {joint_range_deg: {elbow: [0, 90]}}",
        "body.joint_range_deg.elbow",
        "'hip', 'knee', 'ankle' or 'foot'",
    ),
    ("body-heel", PASSIVE, "body: {heel: 1.0}", "body.heel", "0.2"),
    # terrain: slope
    ("terrain-angle", PASSIVE, "terrain: {angle: 45}", "terrain.angle", "30"),
    ("terrain-friction", PASSIVE, "terrain: {friction: 0}", "terrain.friction", "greater than 0"),
    ("terrain-type", PASSIVE, "terrain: {type: stairs}", "terrain.type", "known: slope"),
    # actuators: pneumatic_spring
    (
        "pneumatic-stiffness-absurd",
        PASSIVE,
        "actuators: {vas: {stiffness: 1.0e+30}}",
        "actuators.vas.stiffness",
        "1e+30",
    ),
    (
        "pneumatic-damping-inf",
        PASSIVE,
        "actuators: {vas: {damping: .inf}}",
        "actuators.vas.damping",
        "finite",
    ),
    (
        "pneumatic-route-site",
        PASSIVE,
        "actuators: {gas: {route: [knee.wrap@knee.back, nonexistent.site]}}",
        "actuators.gas.route[1]",
        "mounts: ankle",
    ),
    (
        "pneumatic-route-wrap",
        PASSIVE,
        "actuators: {vas: {route: [knee.wrp@knee.front]}}",
        "actuators.vas.route[0]",
        "did you mean 'knee.wrap'",
    ),
    (
        "pneumatic-origin",
        PASSIVE,
        "actuators: {vas: {origin: elbow.origin}}",
        "actuators.vas.origin",
        "no mount 'elbow.origin'",
    ),
    (
        "pneumatic-insertion",
        PASSIVE,
        "actuators: {vas: {insertion: vas.insertoin}}",
        "actuators.vas.insertion",
        "did you mean 'vas.insertion'",
    ),
    ("pneumatic-travel", PASSIVE, "actuators: {vas: {travel: 0}}", "actuators.vas.travel", "greater than 0"),
    (
        "pneumatic-piston-mass",
        PASSIVE,
        "actuators: {gas: {piston_mass: -1}}",
        "actuators.gas.piston_mass",
        "-1",
    ),
    ("pneumatic-slack", PASSIVE, "actuators: {vas: {slack: 1}}", "actuators.vas.slack", "0.1"),
    (
        "pneumatic-end-stop",
        PASSIVE,
        "actuators: {vas: {limit_solref: [0.002, 0]}}",
        "actuators.vas.limit_solref[1]",
        "greater than 0",
    ),
    (
        "pneumatic-levels-empty",
        PASSIVE,
        "actuators: {vas: {levels: []}}",
        "actuators.vas.levels",
        "at least 1",
    ),
    (
        "pneumatic-level-absurd",
        PASSIVE,
        "actuators: {vas: {levels: [400, 1.0e9]}}",
        "actuators.vas.levels[1]",
        "10000",
    ),
    (
        "pneumatic-type-typo",
        PASSIVE,
        "actuators: {vas: {type: pnuematic_spring}}",
        "actuators.vas.type",
        "did you mean 'pneumatic_spring'",
    ),
    (
        "pneumatic-unknown-key",
        PASSIVE,
        "actuators: {vas: {stiffnes: 10}}",
        "actuators.vas.stiffnes",
        "did you mean 'stiffness'",
    ),
    (
        "pneumatic-same-origin",
        PASSIVE,
        "actuators: {vas2: {type: pneumatic_spring, origin: vas.origin}}",
        "actuators.vas2",
        "already driven by actuators.vas",
    ),
    # actuators: quasi_direct_drive
    ("qdd-mount", PASSIVE, "actuators: {hip: {mount: elbow}}", "actuators.hip.mount", "mounts: ankle"),
    ("qdd-armature", PASSIVE, "actuators: {hip: {armature: -0.01}}", "actuators.hip.armature", "-0.01"),
    (
        "qdd-too-many-levels",
        PASSIVE,
        f"actuators: {{hip: {{levels: {list(range(20))}}}}}",
        "actuators.hip.levels",
        "at most 16",
    ),
    ("qdd-damping", PASSIVE, "actuators: {hip: {damping: -1}}", "actuators.hip.damping", "-1"),
    # actuators: servo
    (
        "servo-shared-mount",
        TORQUE,
        "actuators: {knee: {mount: hip}}",
        "actuators.knee",
        "already driven by actuators.hip",
    ),
    (
        "servo-damping-missing",
        PASSIVE,
        "actuators: {hip: {type: servo}}",
        "actuators.hip.damping",
        "required field missing",
    ),
    ("servo-damping-absurd", TORQUE, "actuators: {hip: {damping: 1.0e9}}", "actuators.hip.damping", "10000"),
    (
        "servo-limit-solref",
        TORQUE,
        "actuators: {ankle: {limit_solref: [5, 1]}}",
        "actuators.ankle.limit_solref[0]",
        "less than or equal to 1",
    ),
    ("servo-armature", TORQUE, "actuators: {knee: {armature: 1.0e5}}", "actuators.knee.armature", "100"),
    # passive: joint_spring
    (
        "spring-mount",
        PASSIVE,
        "passive: {ankle_spring: {mount: ankel}}",
        "passive.ankle_spring.mount",
        "did you mean 'ankle'",
    ),
    (
        "spring-stiffness",
        PASSIVE,
        "passive: {ankle_spring: {stiffness: -100}}",
        "passive.ankle_spring.stiffness",
        "-100",
    ),
    (
        "spring-stiffness-inf",
        PASSIVE,
        "passive: {foot_spring: {stiffness: .inf}}",
        "passive.foot_spring.stiffness",
        "finite",
    ),
    ("spring-rest", PASSIVE, "passive: {foot_spring: {rest: 10}}", "passive.foot_spring.rest", "3.14"),
    (
        "spring-type-missing",
        PASSIVE,
        "passive: {toe: {mount: foot, stiffness: 1}}",
        "passive.toe.type",
        "known passive types: joint_spring",
    ),
    # rewards
    (
        "reward-target-zero",
        PASSIVE,
        "rewards: {forward_velocity: {target: 0, weight: 1}}",
        "rewards.forward_velocity.target",
        "greater than 0",
    ),
    (
        "reward-target-below-v0",
        PASSIVE,
        "rewards: {forward_velocity: {target: 0.1}}",
        "rewards.forward_velocity",
        "must exceed v0",
    ),
    (
        "reward-weight-word",
        PASSIVE,
        "rewards: {forward_velocity: {weight: big}}",
        "rewards.forward_velocity.weight",
        "a valid number, unable to parse string as a number or Input should be 'auto' (got 'big')",
    ),
    ("reward-z0-negative", PASSIVE, "rewards: {pelvis_height: {z0: -1}}", "rewards.pelvis_height.z0", "-1"),
    (
        "reward-weight-negative",
        PASSIVE,
        "rewards: {pelvis_height: {weight: -1}}",
        "rewards.pelvis_height.weight",
        "-1",
    ),
    (
        "reward-type-typo",
        PASSIVE,
        "rewards: {speed: {type: forward_velocty, target: 1}}",
        "rewards.speed.type",
        "did you mean 'forward_velocity'",
    ),
]


def _write(tmp_path: Path, base: Path | None, body: str) -> Path:
    path = tmp_path / "recipe.yaml"
    path.write_text((f"extends: {base}\n" if base else "") + body + "\n")
    return path


def _validate_error(capsys: pytest.CaptureFixture[str], path: Path) -> str:
    code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    return err


def test_there_are_at_least_forty_rules() -> None:
    assert len(CASES) >= 40
    assert len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize(("base", "body", "field", "text"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_malformed_recipe(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], base: Path, body: str, field: str, text: str
) -> None:
    path = _write(tmp_path, base, body)
    err = _validate_error(capsys, path)
    line = next((ln for ln in err.splitlines() if f"{path}: {field}:" in ln), None)
    assert line is not None, f"no line for {field!r} in:\n{err}"
    assert line.startswith("error: ")
    assert text in line, line


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("name: x\nbody: {type: planar_biped\n", "invalid YAML"),
        ("extends: missing.yaml\nname: x\n", "extends: 'missing.yaml' not found"),
        ("extends: recipe.yaml\nname: x\n", "cyclic extends"),
        ("- a\n- b\n", "a recipe must be a mapping"),
    ],
    ids=["yaml-syntax", "extends-missing", "extends-cycle", "not-a-mapping"],
)
def test_malformed_file(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, expected: str) -> None:
    path = tmp_path / "recipe.yaml"
    path.write_text(text)
    err = _validate_error(capsys, path)
    assert str(path) in err and expected in err, err


@pytest.mark.parametrize(
    ("make_base", "expected"),
    [
        (lambda p: p.mkdir(), "a directory, not a recipe file"),
        (lambda p: p.write_bytes(bytes(range(256))), "not a YAML text file"),  # not UTF-8
        (lambda p: p.write_bytes(b"\x00\x01\x02\x03\x7f"), "invalid YAML"),  # UTF-8, but control characters
    ],
    ids=["directory", "binary", "control-characters"],
)
def test_extends_that_is_not_a_yaml_text_file_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], make_base, expected: str
) -> None:
    make_base(tmp_path / "base")
    path = tmp_path / "recipe.yaml"
    path.write_text("extends: base\nname: x\n")
    err = _validate_error(capsys, path)
    assert err.count("\n") == 1 and str(tmp_path / "base") in err and expected in err, err


def test_set_with_bad_yaml_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", str(PASSIVE), "--set", "body.joint_range_deg.hip=[0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--set 'body.joint_range_deg.hip=[0'" in err and "Traceback" not in err


def test_an_actuator_type_that_declares_sharing_may_share_a_mount(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from embody.actuators.servo import ServoConfig

    path = _write(tmp_path, TORQUE, "actuators: {knee: {mount: hip}}")
    monkeypatch.setattr(ServoConfig, "shares_mount", True)
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err


def test_a_whole_multiple_of_physics_dt_is_accepted(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # 0.0215 / 0.0005 is 42.99999999999999 in floating point: still 43 physics steps (of the preset's 0.5 ms, which
    # the ground's 1.5 ms time constant needs: at least 2 physics steps).
    path = _write(tmp_path, PASSIVE, "control: {dt: 0.0215, physics_dt: 0.0005}\nname: fine-name_1.0")
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err


def test_subprocess_prints_no_traceback_for_mount_and_name(tmp_path: Path) -> None:
    """The real console entry, for an error found by composing (a via site) and one found by the recipe model."""
    path = tmp_path / "two.yaml"
    path.write_text(f"extends: {PASSIVE}\nname: '../../etc/evil'\n")
    site = tmp_path / "site.yaml"
    site.write_text(f"extends: {PASSIVE}\nactuators: {{gas: {{route: [nonexistent.site]}}}}\n")
    out = subprocess.run(
        [sys.executable, "-m", "embody", "validate", str(path), str(site)], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert f"{path}: name: '../../etc/evil' is not a safe directory name" in out.stderr
    assert f"{site}: actuators.gas.route[0]: body planar_biped has no mount 'nonexistent.site'" in out.stderr
