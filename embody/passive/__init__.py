"""Passive element types: springs and dampers that attach to a body's mounts."""
