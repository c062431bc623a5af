"""Reward terms. Each is a function of the step state; the recipe gives each a weight."""
