"""Builds libdeepcut with cargo and installs it inside the package.

The checkout is the parent of this directory (or $DEEPCUT_SOURCE_DIR). cargo's target
directory is $CARGO_TARGET_DIR or <checkout>/target. $DEEPCUT_LIBRARY names an already built
library to install instead of running cargo. The conformance vectors and their schema are
installed with the package, for `python -m deepcut.conformance`.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = Path(__file__).resolve().parent
SOURCE = Path(os.environ.get("DEEPCUT_SOURCE_DIR", HERE.parent)).resolve()

if sys.platform == "darwin":
    LIBRARY = "libdeepcut.dylib"
elif os.name == "nt":
    LIBRARY = "deepcut.dll"
else:
    LIBRARY = "libdeepcut.so"


def built_library() -> Path:
    prebuilt = os.environ.get("DEEPCUT_LIBRARY")
    if prebuilt:
        return Path(prebuilt)
    if not (SOURCE / "Cargo.toml").exists():
        sys.exit(f"deepcut: no Cargo.toml in {SOURCE}: build from a deepcut checkout or set DEEPCUT_SOURCE_DIR")
    cargo = shutil.which("cargo")
    if cargo is None:
        sys.exit("deepcut: cargo not found: install Rust (rustup), or set DEEPCUT_LIBRARY to a built libdeepcut")
    subprocess.run([cargo, "build", "--release", "--locked", "-p", "deepcut", "--lib"], cwd=SOURCE, check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", SOURCE / "target"))
    if not target.is_absolute():
        target = SOURCE / target
    return target / "release" / LIBRARY


class BuildWithLibrary(build_py):
    def run(self):
        super().run()
        package = Path(self.build_lib) / "deepcut"
        shutil.copy2(built_library(), package / LIBRARY)
        vectors = package / "conformance" / "vectors"
        vectors.mkdir(parents=True, exist_ok=True)
        for name in ("conformance.json", "conformance.schema.json", "README.md"):
            source = SOURCE / "tests" / "vectors" / name
            if source.exists():
                shutil.copy2(source, vectors / name)


class BinaryDistribution(Distribution):
    """The wheel holds a native library: tag it for this platform."""

    def has_ext_modules(self):
        return True


setup(cmdclass={"build_py": BuildWithLibrary}, distclass=BinaryDistribution)
