"""Recipes: YAML files validated by pydantic, with `extends:` base recipes and command-line overrides.

The component sections are unions over the registered types, built after the plugins load, so that a plugin's
types validate like built-in ones and appear in the JSON Schema.
"""

from __future__ import annotations

import copy
import types
import typing
from functools import cache
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model

from embody.cli import UserError
from embody.registry import Registry, did_you_mean, registry

# Recipe section -> (component kind, keyed by name?)
SECTIONS: dict[str, tuple[str, bool]] = {
    "body": ("body", False),
    "actuators": ("actuator", True),
    "passive": ("passive", True),
    "terrain": ("terrain", False),
    "rewards": ("reward", True),
    "agent": ("agent", False),
}


class Strict(BaseModel):
    """Unknown keys are errors."""

    model_config = ConfigDict(extra="forbid")


class ControlConfig(Strict):
    """Timing of the task: the paper's 50 ms control step, 500-step (25 s) episodes and 1 ms physics."""

    dt: float = Field(0.05, gt=0, description="control step [s]; one action is held this long")
    physics_dt: float = Field(0.001, gt=0, description="physics step [s]")
    episode_steps: int = Field(500, gt=0)
    terminate_on_fall: bool = Field(
        False, description="end the episode when the pelvis falls below fall_height"
    )
    fall_height: float = Field(0.4, description="[m] above the ground, used only with terminate_on_fall")
    reset_noise: float = Field(0.01, ge=0, description="uniform noise on the joint angles at reset [rad]")


class CameraConfig(Strict):
    """The tracking camera, placed by distance and angles around a point below the pelvis."""

    distance: float = Field(2.2, gt=0, description="[m]")
    azimuth: float = Field(135.0, description="[deg] from +x about z; 135 is the left rear diagonal")
    elevation: float = Field(15.0, description="[deg] above the horizontal")
    lookat_height: float = Field(-0.4, description="[m] relative to the pelvis")
    fovy: float = Field(45.0, gt=0, lt=180)


class PixelsObservation(Strict):
    """Camera images, uint8 (C, H, W)."""

    type: Literal["pixels"] = "pixels"
    width: int = Field(64, gt=0)
    height: int = Field(64, gt=0)
    grayscale: bool = True


class StateObservation(Strict):
    """Proprioceptive vector (joint positions and velocities, pelvis height and velocity), for fast ablations."""

    type: Literal["state"] = "state"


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
        "name": (str, Field(description="run name; runs go to runs/<name>/")),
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


class RecipeError(UserError):
    """A recipe that cannot be loaded: one line per problem, each naming the field, the value and the choices."""


def _read_yaml(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise RecipeError(f"{path}: file not found") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise RecipeError(f"{path}{where}: invalid YAML: {problem}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise RecipeError(f"{path}: a recipe must be a mapping, got {type(data).__name__}")
    return data


def merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """Deep-merge `over` into a copy of `base`: mappings merge, anything else replaces, null deletes."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def read_raw(path: str | Path, _chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """Read a recipe file and its `extends:` chain (paths relative to the file naming them), merged."""
    path = Path(path).resolve()
    if path in _chain:
        cycle = " -> ".join(p.name for p in (*_chain, path))
        raise RecipeError(f"{_chain[0]}: cyclic extends: {cycle}")
    data = _read_yaml(path)
    base = data.pop("extends", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise RecipeError(f"{path}: extends: expected a file path, got {base!r}")
    base_path = (path.parent / base).resolve()
    if not base_path.exists():
        raise RecipeError(f"{path}: extends: '{base}' not found (looked for {base_path})")
    return merge(read_raw(base_path, (*_chain, path)), data)


def apply_overrides(raw: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply `a.b.c=value` overrides; values are parsed as YAML (`2.5`, `true`, `[1, 2]`)."""
    out = copy.deepcopy(raw)
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise RecipeError(f"--set {item!r}: expected KEY=VALUE, e.g. rewards.forward_velocity.target=2.5")
        *parents, leaf = key.split(".")
        node = out
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise RecipeError(f"--set {item!r}: '{part}' is not a mapping")
        node[leaf] = yaml.safe_load(text)
    return out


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
                errors.append(
                    f"{path}.type: unknown {kind} '{name}'; known: {', '.join(known)}{did_you_mean(str(name), known)}"
                )
    return errors


def _fields_at(model: type[BaseModel], loc: tuple[Any, ...], raw: Any) -> tuple[list[str], tuple[str, ...]]:
    """Walk the error location; return the field names of the model there and the loc without union tags."""
    clean: list[str] = []
    current: Any = model
    for part in loc:
        if isinstance(raw, dict) and part == raw.get("type") and part not in raw:
            continue  # pydantic puts the discriminator value in the path; users never wrote it
        clean.append(str(part))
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


def _format(exc: ValidationError, model: type[BaseModel], raw: dict[str, Any]) -> list[str]:
    lines = []
    for err in exc.errors():
        loc = err["loc"]
        if err["type"] == "extra_forbidden":
            names, parent = _fields_at(model, loc[:-1], raw)
            key = str(loc[-1])
            path = ".".join((*parent, key))
            lines.append(f"{path}: unknown key; valid keys: {', '.join(names)}{did_you_mean(key, names)}")
            continue
        path = ".".join(_fields_at(model, loc, raw)[1])
        if err["type"] == "missing":
            lines.append(f"{path}: required field missing")
        else:
            lines.append(f"{path}: {err['msg']} (got {err.get('input')!r})")
    return lines


def validate(raw: dict[str, Any], source: str = "<recipe>") -> BaseModel:
    """Validate a merged raw recipe; raise RecipeError with one line per problem."""
    raw = copy.deepcopy(raw)
    errors = _check_types(raw, registry())
    if errors:
        raise RecipeError("\n".join(f"{source}: {e}" for e in errors))
    model = recipe_model()
    try:
        return model.model_validate(raw)
    except ValidationError as exc:
        raise RecipeError("\n".join(f"{source}: {e}" for e in _format(exc, model, raw))) from None


def load(path: str | Path, overrides: list[str] | None = None) -> BaseModel:
    """Load, merge and validate a recipe file with optional `a.b=value` overrides."""
    raw = apply_overrides(read_raw(path), overrides or [])
    return validate(raw, str(path))


def dump(recipe: BaseModel) -> str:
    """The fully resolved recipe as YAML (every default written out)."""
    return yaml.safe_dump(recipe.model_dump(mode="json"), sort_keys=False)
