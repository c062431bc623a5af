"""Actuator types. Each attaches to a body's mounts on both sides and carries its list of action levels."""
