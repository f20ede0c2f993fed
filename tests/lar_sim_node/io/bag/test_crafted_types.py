"""Message type names from outside (a bag's channels, the graph's topic list) are resolved
only from the allowed ROS message packages: a crafted bag cannot make ``lar`` import a
module or read a file it names."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from lar_msgs.msg_types import UntrustedTypeError, check_msg_type, is_allowed_type
from lar_sim_node.io.bag import BagError, BagWriter, default_typestore
from lar_sim_node.io.bag.storage import ensure_type

SRC = Path(__file__).resolve().parents[4] / "src"
ZEN = "Beautiful is better than ugly"  # what importing the module `this` prints


def _python(code: str, *args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(SRC), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    return subprocess.run([sys.executable, *(["-c", code] if code else []), *args], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=120, check=False)


def _crafted_bag(path: Path, msgtype: str) -> None:
    with BagWriter(path) as w:
        w.add_topic("/lar/zen", msgtype, msgdef="string data\n")
        w.write("/lar/zen", msgtype, 10**9, b"\x00\x01\x00\x00\x02\x00\x00\x00a\x00\x00\x00")


@pytest.mark.parametrize("name", ["std_msgs/msg/String", "geometry_msgs/msg/PointStamped",
                                  "rosgraph_msgs/msg/Clock", "tf2_msgs/msg/TFMessage",
                                  "visualization_msgs/msg/MarkerArray",
                                  "diagnostic_msgs/msg/DiagnosticArray"])
def test_the_project_types_are_allowed(name: str) -> None:
    assert is_allowed_type(name)


@pytest.mark.parametrize("name", ["this/msg/Zen", "os/msg/System", "../../etc/msg/Passwd",
                                  "std_msgs/srv/Trigger", "std_msgs/msg/string",
                                  "std_msgs/msg/String/extra", "antigravity/msg/Fly", ""])
def test_other_names_are_refused(name: str) -> None:
    with pytest.raises(UntrustedTypeError):
        check_msg_type(name)
    with pytest.raises(BagError):  # no share/<pkg>/msg file is looked up either
        ensure_type(default_typestore(), name)


def test_the_users_own_packages_can_be_named(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LAR_MSG_PACKAGES", "rig_msgs, ../evil,Bad")
    assert check_msg_type("rig_msgs/msg/Drive") == ("rig_msgs", "Drive")
    for name in ("this/msg/Zen", "../evil/msg/X", "Bad/msg/X"):
        with pytest.raises(UntrustedTypeError):
            check_msg_type(name)


def test_msg_class_imports_nothing_for_a_refused_name(tmp_path: Path) -> None:
    code = ("import sys\n"
            "from lar_msgs.convert import msg_class\n"
            "from lar_msgs.msg_types import UntrustedTypeError\n"
            "try:\n    msg_class('this/msg/Zen')\nexcept UntrustedTypeError as e:\n"
            "    print('refused:', e)\n"
            "print('imported' if 'this' in sys.modules else 'not imported')\n"
            "print(msg_class('std_msgs/msg/String').__name__)\n")
    r = _python(code, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "refused: message type 'this/msg/Zen'" in r.stdout
    assert "not imported" in r.stdout and "String" in r.stdout and ZEN not in r.stdout


def test_lar_play_of_a_crafted_bag_is_a_clean_error(tmp_path: Path) -> None:
    _crafted_bag(tmp_path / "zen", "this/msg/Zen")
    r = _python("", "-m", "lar_sim_node.cli", "play", "zen", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1 and "'this/msg/Zen'" in r.stderr
    assert "allowed ROS message package" in r.stderr and "Traceback" not in r.stderr
    assert ZEN not in r.stdout + r.stderr
    # the bag itself stays readable and summarised (its bytes are never interpreted)
    r = _python("", "-m", "lar_sim_node.cli", "bag", "info", "zen", cwd=tmp_path)
    assert r.returncode == 0 and "this/msg/Zen" in r.stdout and ZEN not in r.stdout
