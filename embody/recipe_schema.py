"""The JSON Schema of recipe files, for editors: the recipe model's schema with the installed plugins' types, and
partial recipes (those with `extends:`) allowed."""

from __future__ import annotations

from typing import Any

from embody.recipe import recipe_model


def _editor_schema(node: Any, partial: bool) -> Any:
    """A copy of pydantic's schema for editors: unions as anyOf (a component may leave its `type` to its key);
    with `partial`, no field required, every field nullable (null deletes) and every $ref to the partial defs."""
    if isinstance(node, list):
        return [_editor_schema(v, partial) for v in node]
    if not isinstance(node, dict):
        return node
    out: dict[str, Any] = {}
    for key, value in node.items():
        if key == "discriminator" or (partial and key == "required"):
            continue
        if key == "oneOf":
            key = "anyOf"
        if key == "$ref" and partial:
            value = f"{value}Partial"
        elif key == "properties" and partial:
            value = {k: _nullable(_editor_schema(v, partial)) for k, v in value.items()}
        elif key == "additionalProperties" and partial and isinstance(value, dict):
            value = _nullable(_editor_schema(value, partial))
        else:
            value = _editor_schema(value, partial)
        out[key] = value
    return out


def _nullable(schema: dict[str, Any]) -> dict[str, Any]:
    return {"anyOf": [schema, {"type": "null"}]}


def json_schema() -> dict[str, Any]:
    """The JSON Schema of recipe files for editors, with the installed plugins' types.

    A recipe with `extends:` is partial: it may leave out any field (its base recipe gives it) and set one to
    null to delete it. A recipe without `extends:` must be complete. `embody validate` remains the full check
    (mounts, cross-field rules, finite numbers), which a JSON Schema cannot express."""
    full = recipe_model().model_json_schema()
    defs = full.pop("$defs", {})
    out_defs = {name: _editor_schema(d, False) for name, d in defs.items()}
    out_defs.update({f"{name}Partial": _editor_schema(d, True) for name, d in defs.items()})
    out_defs["Recipe"] = _editor_schema(full, False)
    partial = _editor_schema(full, True)
    partial["properties"]["extends"] = {
        "type": "string",
        "description": "base recipe, a path relative to this file; this recipe is deep-merged over it",
    }
    out_defs["RecipePartial"] = partial
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "embody recipe",
        "type": "object",
        "if": {"required": ["extends"]},
        "then": {"$ref": "#/$defs/RecipePartial"},
        "else": {"$ref": "#/$defs/Recipe"},
        "$defs": out_defs,
    }
