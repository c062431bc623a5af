"""Physics acceptance checks that run on any recipe: a rigid drop and random-action episodes (`embody check`)."""
