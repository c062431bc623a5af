"""Recipes: the pydantic model of a recipe, its validation with one-line errors, and load/dump.

The raw YAML, `extends:` and `--set` live in `recipe_source`; the editors' JSON Schema in `recipe_schema`.

The component sections are unions over the registered types, built after the plugins load, so that a plugin's
types validate like built-in ones and appear in the JSON Schema.
"""

from __future__ import annotations

import copy
import math
import types
import typing
from functools import cache
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import yaml
from pydantic import AfterValidator, BaseModel, Field, ValidationError, create_model

from embody.config import StrictModel
from embody.errors import RecipeError, UserError, did_you_mean, unknown
from embody.recipe_source import apply_overrides, read_raw
from embody.registry import Registry, registry
from embody.rundir import check_name

# The offscreen framebuffer that compose gives every model; an observation image must fit in it.
MAX_IMAGE_WIDTH, MAX_IMAGE_HEIGHT = 640, 480

# Recipe section -> (component kind, keyed by name?)
SECTIONS: dict[str, tuple[str, bool]] = {
    "body": ("body", False),
    "actuators": ("actuator", True),
    "passive": ("passive", True),
    "terrain": ("terrain", False),
    "rewards": ("reward", True),
    "agent": ("agent", False),
}


class Strict(StrictModel):
    """Unknown keys are errors."""


class ControlConfig(Strict):
    """Timing of the task: the paper's 50 ms control step, 500-step (25 s) episodes and 0.5 ms physics."""

    dt: float = Field(0.05, gt=0, le=1, description="control step [s]; one action is held this long")
    physics_dt: float = Field(
        0.0005, ge=1e-5, le=0.01, description="physics step [s]; dt must be a whole multiple of it"
    )
    episode_steps: int = Field(500, gt=0, le=100_000)
    terminate_on_fall: bool = Field(False, description="end the episode when the pelvis falls below fall_height")
    fall_height: float = Field(0.4, ge=0, le=10, description="[m] above the ground, used only with terminate_on_fall")
    reset_noise: float = Field(0.01, ge=0, le=1, description="uniform noise on the joint angles at reset [rad]")


class CameraConfig(Strict):
    """The tracking camera, placed by distance and angles around a point below the pelvis."""

    distance: float = Field(2.2, gt=0, le=100, description="[m]")
    azimuth: float = Field(135.0, ge=-360, le=360, description="[deg] from +x about z; 135 is the left rear diagonal")
    elevation: float = Field(15.0, ge=-89, le=89, description="[deg] above the horizontal")
    lookat_height: float = Field(-0.4, ge=-10, le=10, description="[m] relative to the pelvis")
    fovy: float = Field(45.0, gt=0, lt=180)


class PixelsObservation(Strict):
    """Camera images, uint8 (C, H, W)."""

    type: Literal["pixels"] = "pixels"
    width: int = Field(64, gt=0, le=MAX_IMAGE_WIDTH, description="[px]")
    height: int = Field(64, gt=0, le=MAX_IMAGE_HEIGHT, description="[px]")
    grayscale: bool = True


class StateObservation(Strict):
    """Proprioceptive vector (joint positions and velocities, pelvis height and velocity), for fast ablations."""

    type: Literal["state"] = "state"


def _safe_name(name: str) -> str:
    try:
        return check_name(name)
    except UserError as exc:
        raise ValueError(str(exc).removeprefix("name: ")) from None


def _union(reg: Registry, kind: str) -> Any:
    models = tuple(reg.get(kind, name).config for name in reg.names(kind))
    if len(models) == 1:
        return models[0]
    return Annotated[Union[models], Field(discriminator="type")]  # noqa: UP007 (a runtime tuple of types)


@cache
def recipe_model() -> type[BaseModel]:
    """The Recipe pydantic model for the installed components."""
    from embody.training.config import TrainConfig

    reg = registry()
    fields: dict[str, Any] = {
        "name": (
            Annotated[str, AfterValidator(_safe_name)],
            Field(description="run name, a directory name (letters, digits, ._-); runs go to runs/<name>/"),
        ),
        "description": (str, ""),
        "camera": (CameraConfig, CameraConfig()),
        "observation": (
            Annotated[PixelsObservation | StateObservation, Field(discriminator="type")],
            PixelsObservation(),
        ),
        "control": (ControlConfig, ControlConfig()),
        "train": (TrainConfig, TrainConfig()),
    }
    for section, (kind, keyed) in SECTIONS.items():
        union = _union(reg, kind)
        if keyed:
            fields[section] = (dict[str, union], {} if section == "passive" else ...)
        else:
            fields[section] = (union, ...)
    return create_model("Recipe", __base__=Strict, **fields)


def _check_types(raw: dict[str, Any], reg: Registry) -> list[str]:
    """Check every component's `type` before pydantic does, for a clear message with a did-you-mean."""
    errors = []
    for section, (kind, keyed) in SECTIONS.items():
        if section not in raw:
            continue
        items = raw[section].items() if keyed and isinstance(raw[section], dict) else [(None, raw[section])]
        for key, cfg in items:
            path = f"{section}.{key}" if keyed else section
            if not isinstance(cfg, dict):
                continue  # pydantic reports the wrong shape
            if "type" not in cfg and keyed and key in reg.names(kind):
                cfg["type"] = key  # `rewards: {forward_velocity: {...}}` names its own type
            known = reg.names(kind)
            name = cfg.get("type")
            if name is None:
                errors.append(f"{path}.type: missing; known {kind} types: {', '.join(known)}")
            elif name not in known:
                errors.append(f"{path}.type: {unknown(kind, name, known)}")
    return errors


def _fields_at(model: type[BaseModel], loc: tuple[Any, ...], raw: Any) -> tuple[list[str], tuple[str, ...]]:
    """Walk the error location; return the field names of the model there and the loc without union tags."""
    clean: list[str] = []
    current: Any = model
    for part in loc:
        if isinstance(raw, dict) and part == raw.get("type") and part not in raw:
            continue  # pydantic puts the discriminator value in the path; users never wrote it
        if part == "[key]":
            continue  # pydantic's marker for a bad dict key; the path already ends at the key
        if isinstance(part, str) and raw is not None and not isinstance(raw, dict | list):
            continue  # a union member's tag (`constrained-float`, `literal['auto']`) below a plain value
        clean.append(f"[{part}]" if isinstance(part, int) else str(part))
        if isinstance(raw, list) and isinstance(part, int) and part < len(raw):
            raw = raw[part]
        else:
            raw = raw.get(part) if isinstance(raw, dict) else None
        current = _descend(current, part, raw)
    names = list(current.model_fields) if isinstance(current, type) and issubclass(current, BaseModel) else []
    return names, tuple(clean)


def _descend(current: Any, part: Any, raw: Any) -> Any:
    """The annotation one step down `part`, resolving a discriminated union by the raw `type`."""
    if isinstance(current, type) and issubclass(current, BaseModel):
        field = current.model_fields.get(part)
        current = field.annotation if field else None
    elif typing.get_origin(current) is dict:
        current = typing.get_args(current)[1]
    else:
        return None
    while typing.get_origin(current) is Annotated:
        current = typing.get_args(current)[0]
    if typing.get_origin(current) in (Union, types.UnionType):
        tag = raw.get("type") if isinstance(raw, dict) else None
        for option in typing.get_args(current):
            if isinstance(option, type) and issubclass(option, BaseModel):
                default = option.model_fields.get("type")
                if default is not None and default.default == tag:
                    return option
        return None
    return current


def _non_finite(node: Any, path: str = "") -> list[str]:
    """A line for every infinite or NaN number in the raw recipe (YAML's .inf, .nan), at its field path."""
    if isinstance(node, float) and not math.isfinite(node):
        return [f"{path}: must be a finite number (got {node!r})"]
    if isinstance(node, dict):
        return [e for k, v in node.items() for e in _non_finite(v, f"{path}.{k}" if path else str(k))]
    if isinstance(node, list):
        return [e for i, v in enumerate(node) for e in _non_finite(v, f"{path}[{i}]")]
    return []


def _cross_field(recipe: BaseModel) -> list[str]:
    """Rules that span fields: the control step is a whole number of physics steps; one actuator per mount."""
    errors = []
    c = recipe.control
    if c.physics_dt > c.dt:
        errors.append(f"control.physics_dt: {c.physics_dt:g} s is longer than the control step dt {c.dt:g} s")
    else:
        ratio = c.dt / c.physics_dt
        if abs(ratio - round(ratio)) > 1e-6 * ratio:
            lo, hi = math.floor(ratio) * c.physics_dt, math.ceil(ratio) * c.physics_dt
            errors.append(
                f"control.dt: {c.dt:g} s is not a whole multiple of physics_dt {c.physics_dt:g} s "
                f"({ratio:.4g} physics steps); use e.g. {lo:g} or {hi:g}"
            )
    driven: dict[str, str] = {}
    for name, cfg in recipe.actuators.items():
        if getattr(type(cfg), "shares_mount", False):
            continue
        mounts = cfg.driven_mounts() if hasattr(cfg, "driven_mounts") else []
        for mount in mounts:
            if mount in driven:
                errors.append(
                    f"actuators.{name}: mount '{mount}' is already driven by actuators.{driven[mount]} "
                    f"(one actuator per mount and side; a {cfg.type} cannot share one)"
                )
            driven.setdefault(mount, name)
    return errors


def _message(err: dict[str, Any]) -> str:
    """Pydantic's message without its 'Value error, ' prefix."""
    if err["type"] == "value_error" and "error" in err.get("ctx", {}):
        return str(err["ctx"]["error"])
    return err["msg"]


def _join(parts: tuple[str, ...]) -> str:
    """A field path: `actuators.vas.levels[1]`."""
    return "".join(p if p.startswith("[") or i == 0 else f".{p}" for i, p in enumerate(parts))


def _format(exc: ValidationError, model: type[BaseModel], raw: dict[str, Any]) -> list[str]:
    """One line per field; a value that fails every member of a union gets their messages joined by 'or'."""
    found: dict[str, tuple[list[str], str]] = {}  # path -> (messages, the ' (got ...)' tail)
    for err in exc.errors():
        loc = err["loc"]
        if err["type"] == "extra_forbidden":
            names, parent = _fields_at(model, loc[:-1], raw)
            key = str(loc[-1])
            path = _join((*parent, key))
            found[path] = ([f"unknown key; valid keys: {', '.join(names)}{did_you_mean(key, names)}"], "")
            continue
        path = _join(_fields_at(model, loc, raw)[1])
        if err["type"] == "missing":
            found[path] = (["required field missing"], "")
        else:
            messages, _ = found.setdefault(path, ([], ""))
            messages.append(_message(err))
            found[path] = (messages, f" (got {err.get('input')!r})")
    return [f"{path}: {' or '.join(messages)}{tail}" for path, (messages, tail) in found.items()]


def validate(raw: dict[str, Any], source: str = "<recipe>") -> BaseModel:
    """Validate a merged raw recipe; raise RecipeError with one line per problem."""
    raw = copy.deepcopy(raw)
    errors = _check_types(raw, registry()) + _non_finite(raw)
    if errors:
        raise RecipeError("\n".join(f"{source}: {e}" for e in errors))
    model = recipe_model()
    try:
        recipe = model.model_validate(raw)
    except ValidationError as exc:
        raise RecipeError("\n".join(f"{source}: {e}" for e in _format(exc, model, raw))) from None
    # A quoted "inf" or `--set x=inf` reaches pydantic as a string that it turns into a float: check again.
    errors = _non_finite(recipe.model_dump()) + _cross_field(recipe)
    if errors:
        raise RecipeError("\n".join(f"{source}: {e}" for e in errors))
    return recipe


def load(path: str | Path, overrides: list[str] | None = None) -> BaseModel:
    """Load, merge and validate a recipe file with optional `a.b=value` overrides."""
    raw = apply_overrides(read_raw(path), overrides or [])
    return validate(raw, str(path))


def dump(recipe: BaseModel) -> str:
    """The fully resolved recipe as YAML (every default written out)."""
    return yaml.safe_dump(recipe.model_dump(mode="json"), sort_keys=False)
