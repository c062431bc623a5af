"""Terrain types: the ground the body stands on."""
