"""Simulation stage: takes a validated recipe, gives one compiled MuJoCo model (compose), its flat action table
(action_table) and the numpy control step with rewards and diagnostics (simulation). No torch here."""
