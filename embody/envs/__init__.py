"""Environment stage: wraps the simulation for learners, as a TorchRL EnvBase (torchrl) or a Gymnasium env
(gymnasium). Each takes a recipe and gives the same transitions."""
