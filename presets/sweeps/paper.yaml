# The paper's experiment: passive and torque models, walking (1.5 m/s) and running (2.5 m/s), 10 seeds each.
# `embody sweep presets/sweeps/paper.yaml --size paper --device cuda`, then `embody eval` and `embody analyze`.
# On a cluster: `--executor ray --gpus-per-job 0.5` or `--executor slurm --partition NAME` (README, Paper scale).
recipes: [../passive_walk.yaml, ../passive_run.yaml, ../torque_walk.yaml, ../torque_run.yaml]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
# What each SLURM array task asks for (--partition, --time, --gpus-per-job, --cpus-per-job override these).
slurm:
  time: 1440          # minutes; a 1,000,000-step run at paper size takes several hours on one GPU
  gpus_per_job: 1
  cpus_per_job: 4
