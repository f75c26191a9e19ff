"""Shared fixtures: the checkout, the real files, the command-line tool."""

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def data_dir():
    """The shared real files: $DEEPCUT_DATA, else ../shared/data beside the checkout."""
    path = Path(os.environ.get("DEEPCUT_DATA", ROOT.parent / "shared" / "data"))
    return path if path.is_dir() else None


@pytest.fixture
def low_res_left_view():
    """v2/LowResLeftView/{Balls,Leaves,Trunks}.exr, or a skip saying where they were looked for."""
    d = data_dir()
    folder = d / "openexr-images" / "v2" / "LowResLeftView" if d else None
    names = ("Balls", "Leaves", "Trunks")
    if folder is None or not all((folder / f"{n}.exr").exists() for n in names):
        pytest.skip("the shared real files are absent: set DEEPCUT_DATA or put them at ../shared/data")
    return [folder / f"{n}.exr" for n in names]


@pytest.fixture
def objectid_file():
    """openexr-test-images/objectid.deep.exr (an objectID manifest of 100 objects), or a skip."""
    d = data_dir()
    path = d / "openexr-test-images" / "objectid.deep.exr" if d else None
    if path is None or not path.exists():
        pytest.skip("the shared real files are absent: set DEEPCUT_DATA or put them at ../shared/data")
    return path


@pytest.fixture(scope="session")
def cli():
    """The deepcut command: $DEEPCUT_CLI, the checkout's release build, or PATH."""
    for candidate in (
        os.environ.get("DEEPCUT_CLI"),
        str(Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "deepcut"),
        shutil.which("deepcut"),
    ):
        if candidate and Path(candidate).is_file():
            return candidate
    pytest.skip("the deepcut command is not built (cargo build --release), nor DEEPCUT_CLI set")
