"""The component registry, filled through the pluggy hooks by the built-ins and by entry-point plugins."""

from __future__ import annotations

import importlib
import importlib.metadata as md
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import Any

import pluggy

from embody import __version__, hookspecs
from embody.errors import unknown

ENTRY_POINT_GROUP = "embody"


@dataclass(frozen=True)
class Component:
    """One registered component type."""

    kind: str
    name: str
    config: type
    factory: Callable[..., Any]
    dist: str
    version: str


class UnknownComponent(LookupError):
    """A recipe names a component type that no plugin registered."""


class Registry:
    """Component types by kind and name, with the distribution that provides each."""

    def __init__(self) -> None:
        self._items: dict[str, dict[str, Component]] = {kind: {} for kind in hookspecs.KINDS}

    def add(self, component: Component) -> None:
        """Add a component; a later registration of the same name replaces the earlier one."""
        self._items[component.kind][component.name] = component

    def names(self, kind: str) -> list[str]:
        """Sorted names of one kind."""
        return sorted(self._items[kind])

    def get(self, kind: str, name: str) -> Component:
        """Look a component up, or raise UnknownComponent naming the known ones."""
        try:
            return self._items[kind][name]
        except KeyError:
            known = self.names(kind)
            raise UnknownComponent(unknown(kind, name, known)) from None

    def all(self) -> list[Component]:
        """Every component, by kind then name."""
        return [self._items[k][n] for k in hookspecs.KINDS for n in self.names(k)]


def _collect(pm: pluggy.PluginManager, registry: Registry, plugin: object, dist: str, version: str) -> None:
    for kind, hook_name in hookspecs.KINDS.items():
        for impl in getattr(pm.hook, hook_name).get_hookimpls():
            if impl.plugin is not plugin:
                continue

            def register(name: str, config: type, factory: Callable[..., Any], _kind: str = kind) -> None:
                registry.add(Component(_kind, name, config, factory, dist, version))

            impl.function(register=register)


BUILTINS = ("embody.builtins", "embody.agents.plugin")


def build_registry(entry_points: list[md.EntryPoint] | None = None) -> Registry:
    """Load the built-ins, then each entry point on its own; a broken plugin only warns."""
    pm = pluggy.PluginManager("embody")
    pm.add_hookspecs(hookspecs)
    registry = Registry()
    for name in BUILTINS:  # registered like entry points, so the registry imports no component
        module = importlib.import_module(name)
        pm.register(module, name=name)
        _collect(pm, registry, module, "embody", __version__)
    eps = md.entry_points(group=ENTRY_POINT_GROUP) if entry_points is None else entry_points
    for ep in eps:
        dist = ep.dist.name if ep.dist else ep.value
        version = ep.dist.version if ep.dist else "?"
        try:
            plugin = ep.load()
            pm.register(plugin, name=f"{dist}:{ep.name}")
            _collect(pm, registry, plugin, dist, version)
        except Exception as exc:  # a plugin must never take the program down
            warnings.warn(f"embody: plugin '{dist}' ({ep.value}) failed to load: {exc}", stacklevel=2)
    return registry


@cache
def registry() -> Registry:
    """The process-wide registry, built once."""
    return build_registry()
