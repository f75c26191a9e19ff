"""Virtual environments of tools from PyPI that some tests run beside deepcut (the farm
engines' tools, today's OpenImageIO and OpenEXR wheels), made by pip once and kept: a second
call only checks that they import. Without pip or network the test that wants one is skipped
with pip's message.

The folder holding them is $DEEPCUT_TOOL_VENVS (the test command sets it to its build folder),
else build/ in the checkout.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# Each tool set: the pins pip installs and the modules that must import afterwards.
TOOLS = {
    "farm": (["openjd-cli==0.8.*", "opencue-pyoutline==1.37.*", "packaging"], ["openjd.cli", "outline"]),
    "peers": (["openimageio==3.2.*", "openexr==3.5.*", "numpy"], ["OpenImageIO", "OpenEXR", "numpy"]),
}


def _base_python():
    """The interpreter this one's venv was made from (a venv made from a venv gets its pip)."""
    return getattr(sys, "_base_executable", None) or sys.executable


def tool_venv(name):
    """The `bin/` folder of the venv of tool set `name`, made if need be; else a skip."""
    pins, modules = TOOLS[name]
    where = Path(os.environ.get("DEEPCUT_TOOL_VENVS", ROOT / "build")) / f"{name}-venv"
    python = where / "bin" / "python"
    check = [str(python), "-c", "import " + ", ".join(modules)]
    if python.is_file() and subprocess.run(check, capture_output=True).returncode == 0:
        return python.parent
    steps = [
        [_base_python(), "-m", "venv", "--clear", str(where)],
        [str(python), "-m", "pip", "install", "-q", "--timeout", "60", *pins],
    ]
    for step in steps:
        r = subprocess.run(step, capture_output=True, text=True)
        if r.returncode != 0:
            tail = (r.stderr or r.stdout).strip().splitlines()[-3:]
            pytest.skip(f"cannot install {' '.join(pins)} into {where} ({' / '.join(tail)})")
    r = subprocess.run(check, capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"{' '.join(pins)} installed into {where} but do not import: {r.stderr.strip()}")
    return python.parent
