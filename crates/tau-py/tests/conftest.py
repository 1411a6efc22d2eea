"""Shared fixtures: the CLI binary the Python results are compared with, and the demo's data.

The binary is ``$TAU_BIN``, else ``$CARGO_TARGET_DIR/debug/tau``, else ``target/debug/tau`` of
the repository (``cargo build -p tau-cli`` or ``cargo test --workspace`` builds it)."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def tau_bin() -> pathlib.Path:
    if "TAU_BIN" in os.environ:
        return pathlib.Path(os.environ["TAU_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "debug" / "tau"


class Cli:
    """Runs the tau binary in a folder."""

    def __init__(self, cwd: pathlib.Path):
        self.cwd = cwd
        self.bin = tau_bin()
        if not self.bin.exists():
            raise RuntimeError(f"{self.bin} is missing: build it with cargo build -p tau-cli")

    def run(self, *args: str, ok: bool = True) -> subprocess.CompletedProcess:
        p = subprocess.run(
            [str(self.bin), *args], cwd=self.cwd, capture_output=True, text=True
        )
        if ok and p.returncode != 0:
            raise AssertionError(f"tau {' '.join(args)} exited {p.returncode}: {p.stderr}")
        return p

    def error(self, *args: str) -> str:
        """The message of a failing command: its stderr without `error: ` and the newline."""
        p = self.run(*args, ok=False)
        assert p.returncode != 0, p.stdout
        line = p.stderr.strip().splitlines()[-1]
        assert line.startswith("error: "), p.stderr
        return line[len("error: ") :]


@pytest.fixture(scope="session")
def demo(tmp_path_factory) -> pathlib.Path:
    """The folder `tau demo` writes (seed 2026, the defaults)."""
    d = tmp_path_factory.mktemp("demo")
    Cli(d).run("demo", "--out", "demo", "--quiet")
    return d / "demo"


@pytest.fixture
def cli(tmp_path) -> Cli:
    return Cli(tmp_path)
