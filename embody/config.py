"""The base of every config model (recipe sections, components, agents, sweeps): unknown keys are errors, so a
misspelt field is reported rather than silently ignored."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class StrictModel(BaseModel):
    """A pydantic model that forbids keys it does not declare."""

    model_config = ConfigDict(extra="forbid")
