# The paper's experiment: passive and torque models, walking (1.5 m/s) and running (2.5 m/s), 10 seeds each.
# `embody sweep presets/sweeps/paper.yaml --size paper --device cuda`, then `embody eval` and `embody analyze`.
recipes: [../passive_walk.yaml, ../passive_run.yaml, ../torque_walk.yaml, ../torque_run.yaml]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
