"""A recipe's raw source: its YAML file, the `extends:` chain it names, and `--set` overrides, merged into one
mapping for `embody.recipe` to validate."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from embody.errors import RecipeError


def _read_yaml(path: Path) -> dict[str, Any]:
    if path.is_dir():
        raise RecipeError(f"{path}: a directory, not a recipe file")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RecipeError(f"{path}: file not found") from None
    except UnicodeDecodeError:
        raise RecipeError(f"{path}: not a YAML text file (its bytes are not UTF-8 text)") from None
    except OSError as exc:
        raise RecipeError(f"{path}: unreadable ({exc.strerror or type(exc).__name__})") from None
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
    """Deep-merge `over` into a copy of `base`: mappings merge, anything else replaces, null deletes.

    A mapping that names another `type` replaces the base's: the old type's fields mean nothing to the new one."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict) and not _retyped(out[key], value):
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
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            raise RecipeError(f"--set {item!r}: the value is not valid YAML: {problem}") from None
        if leaf == "type" and _retyped(node, {"type": value}):
            node.clear()  # `observation.type=state` drops the pixel fields with the pixel type
        node[leaf] = value
    return out


def _retyped(base: dict[str, Any], over: dict[str, Any]) -> bool:
    """Whether `over` changes the component type that `base` names."""
    return "type" in over and "type" in base and over["type"] != base["type"]
