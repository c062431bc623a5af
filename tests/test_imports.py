"""Importing embody changes nothing: a notebook's matplotlib backend and the process environment stay as they were."""

import json
import os
import subprocess
import sys

# `python -m embody` runs the CLI, so __main__ is left out. Imported before the snapshot: what torch,
# torchrl.envs (which imports ray) and gymnasium write into os.environ at their own import is theirs.
_PROBE = """
import json, os, pkgutil, importlib
import matplotlib, torch, torchrl.envs, tensordict, mujoco, gymnasium
import embody
before = dict(os.environ)
names = [m.name for m in pkgutil.walk_packages(embody.__path__, "embody.") if not m.name.endswith("__main__")]
for name in names:
    importlib.import_module(name)
after = dict(os.environ)
changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
print(json.dumps({"modules": names, "backend": matplotlib.get_backend(), "changed": changed}))
"""


def test_importing_every_module_keeps_the_backend_and_the_environment():
    env = {**os.environ, "MPLBACKEND": "svg"}
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert "embody.analysis.curves" in result["modules"] and "embody.agents.dreamerv2.agent" in result["modules"]
    assert result["backend"] == "svg"
    assert result["changed"] == []
