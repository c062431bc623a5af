"""The training stage: takes an env factory, an agent config and a ``train:`` section; gives a run directory.

``config`` (the ``train:`` section, importable without torch), ``schedule`` (every-N and replay-ratio
schedules), ``episode`` (one episode, step by step), ``replay`` (the sequence buffer), ``checkpoint`` (atomic
checkpoints and CSV helpers) and ``loop`` (prefill → collect → update → evaluate → checkpoint → finish).
"""
