"""Two tiny controller plugins, really installed for the tests: wheels built here and
``pip install --no-deps --no-index --target SITE``; a subprocess with ``SITE`` on its
``PYTHONPATH`` sees their ``lar.controllers`` entry points.

* ``lar-tiny-plugin 0.1``: controller ``reel`` — every winch reels in at ``speed_mps``
  (default 0.02 m/s), a law whose effect is plain in the payout rate;
* ``lar-broken-plugin 0.1``: controller ``broken`` — its module imports a module that does
  not exist;
* ``lar-taken-plugin 0.1``: a controller called ``pid``, the name of a built-in.
"""

from __future__ import annotations

import base64
import hashlib
import os
import subprocess
import sys
import zipfile
from pathlib import Path

REEL = '''"""A test plugin: reel every winch in at speed_mps."""
import numpy as np

from lar_controller.params import ParamSpec, positive, validate_params


class Reel:
    name = "reel"
    schema = (ParamSpec("speed_mps", float, 0.02, "m/s", "reel-in speed", positive),)

    def configure(self, context, params):
        self.p = validate_params(self.schema, params, owner=self.name)
        self.n = context.n_tethers

    def activate(self, m):
        pass

    def update(self, m, dt):
        return np.full(self.n, -float(self.p["speed_mps"]))

    def deactivate(self):
        pass


def study_case(case):
    """A study's run_case (imported by the engine's workers): the law in process."""
    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.sim.loop import run_in_process

    h = run_in_process(load_scenario(case.scenario), duration=case.duration_s,
                       controller=case.controller).histories
    return {"payout_rate_end": h["payout_rate"][-1].tolist()}
'''

TAKEN = "class Pid:\n    pass\n"

BROKEN = "import lar_no_such_module_for_the_test  # noqa: F401\n\nclass Law:\n    pass\n"


def _wheel(folder: Path, dist: str, module: str, source: str, entry: str) -> Path:
    """A pure-Python wheel of one module with one ``lar.controllers`` entry point."""
    info = f"{dist.replace('-', '_')}-0.1.dist-info"
    files = {
        f"{module}.py": source,
        f"{info}/METADATA": f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n",
        f"{info}/WHEEL": "Wheel-Version: 1.0\nGenerator: lar-tests\nRoot-Is-Purelib: true\n"
                         "Tag: py3-none-any\n",
        f"{info}/entry_points.txt": f"[lar.controllers]\n{entry}\n",
    }
    path = folder / f"{dist.replace('-', '_')}-0.1-py3-none-any.whl"
    record = []
    with zipfile.ZipFile(path, "w") as z:
        for name, text in files.items():
            data = text.encode()
            z.writestr(name, data)
            digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=")
            record.append(f"{name},sha256={digest.decode()},{len(data)}")
        z.writestr(f"{info}/RECORD", "\n".join([*record, f"{info}/RECORD,,"]) + "\n")
    return path


def install_plugins(folder: Path, *, taken: bool = False) -> Path:
    """Build the wheels in ``folder`` and pip-install them into ``folder/site``: ``reel``
    and ``broken``, or (``taken``) only the one that takes a built-in name."""
    wheels = [_wheel(folder, "lar-taken-plugin", "lar_taken_plugin", TAKEN,
                     "pid = lar_taken_plugin:Pid")] if taken else [
              _wheel(folder, "lar-tiny-plugin", "lar_tiny_plugin", REEL,
                     "reel = lar_tiny_plugin:Reel"),
              _wheel(folder, "lar-broken-plugin", "lar_broken_plugin", BROKEN,
                     "broken = lar_broken_plugin:Law")]
    site = folder / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index",
                    "--quiet", "--target", str(site), *map(str, wheels)], check=True,
                   timeout=120)
    return site


def plugin_env(site: Path, base: dict[str, str] | None = None) -> dict[str, str]:
    """``base`` (default os.environ) with ``site`` first on ``PYTHONPATH``."""
    env = dict(os.environ if base is None else base)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(site), env.get("PYTHONPATH")) if p)
    return env
