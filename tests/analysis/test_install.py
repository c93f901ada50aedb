"""Installing: `cmake --install` of the build tree into a fresh prefix gives a `pagoda` and a
`pagoda-analysis` that work from anywhere without PYTHONPATH (the launcher finds the
package beside it), with the jobs and the docs; scripts/install does the same for the
repository's build/."""

import os
import subprocess
from pathlib import Path

import pytest

from conftest import PAGODA_BIN, REPO

BUILD = PAGODA_BIN.parent


def clean_env(prefix: Path) -> dict:
    """The environment of a user who has only the prefix on PATH: no PYTHONPATH, no
    pyenv interpreter in front."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env["PATH"] = f"{prefix / 'bin'}:/usr/bin:/bin"
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", MPLBACKEND="Agg")
    return env


@pytest.fixture(scope="module")
def prefix(tmp_path_factory):
    if not (BUILD / "cmake_install.cmake").exists():
        pytest.skip(f"{BUILD} is not a CMake build tree")
    prefix = tmp_path_factory.mktemp("prefix")
    proc = subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(prefix)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return prefix


def test_install_layout(prefix):
    for path in ("bin/pagoda", "bin/pagoda-analysis"):
        assert os.access(prefix / path, os.X_OK), path
    assert (prefix / "lib" / "pagoda" / "python" / "pagoda_analysis" / "__main__.py").exists()
    jobs = sorted(p.name for p in (prefix / "share" / "pagoda" / "jobs").glob("*.cfg"))
    assert jobs == sorted(p.name for p in (REPO / "jobs").glob("*.cfg"))
    docs = prefix / "share" / "doc" / "pagoda"
    for name in ("README.md", "analysis.md", "hdf5-schema.md", "models.md", "settings.md"):
        assert (docs / name).exists(), name


def test_installed_commands_run_a_job_and_report_without_pythonpath(prefix, tmp_path):
    """From an unrelated folder, with only the prefix on PATH: pagoda runs an installed job
    (shortened), pagoda-analysis reports on it and opens it as a Dataset."""
    env = clean_env(prefix)
    job = prefix / "share" / "pagoda" / "jobs" / "wind_sdof.cfg"

    def run(*cmd):
        proc = subprocess.run(cmd, env=env, cwd=tmp_path, capture_output=True, text=True,
                              timeout=300)
        assert proc.returncode == 0, f"{cmd}: {proc.stderr}"
        return proc

    assert run("pagoda", "--version").stdout.startswith("pagoda ")
    run("pagoda", "run", str(job), "-o", "w.h5", "--quiet", "--set", "job.realizations=4",
        "--set", "job.duration=2.0")
    proc = run("pagoda-analysis", "report", "w.h5", "-o", "w.html")
    assert "wrote w.html" in proc.stdout
    assert "data:image/png;base64," in (tmp_path / "w.html").read_text()
    # it was the launcher that found the prefix's package: the launcher imports it from the
    # prefix (Python's verbose import log names the file) ...
    package = prefix / "lib" / "pagoda" / "python" / "pagoda_analysis"
    verbose = subprocess.run([str(prefix / "bin" / "pagoda-analysis"), "--help"],
                             env={**env, "PYTHONVERBOSE": "1"}, cwd=tmp_path, capture_output=True,
                             text=True, timeout=60)
    assert verbose.returncode == 0 and f"{package}/" in verbose.stderr, verbose.stderr[-2000:]
    # ... which the interpreter alone does not see. It may see another installation: the
    # README's first command installs into /usr/local with a .pth in dist-packages, and the
    # second command then runs this test on the same machine.
    alone = subprocess.run(["/usr/bin/python3", "-c",
                            "import pagoda_analysis; print(pagoda_analysis.__file__)"],
                           env=env, cwd=tmp_path, capture_output=True, text=True, timeout=60)
    if alone.returncode == 0:
        assert not Path(alone.stdout.strip()).resolve().is_relative_to(prefix.resolve()), alone.stdout
    else:
        assert "No module named 'pagoda_analysis'" in alone.stderr, alone.stderr
    assert (prefix / "bin" / "pagoda-analysis").read_text().startswith("#!/usr/bin/python3\n")
    assert run("pagoda-analysis", "--help").stdout.startswith("usage: pagoda_analysis")


@pytest.mark.skipif(PAGODA_BIN.resolve() != (REPO / "build" / "pagoda").resolve(),
                    reason="scripts/install installs the repository's build/")
def test_scripts_install_into_a_prefix(tmp_path):
    proc = subprocess.run([str(REPO / "scripts" / "install"), str(tmp_path / "p")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert f"install: {tmp_path / 'p'}/bin/pagoda and {tmp_path / 'p'}/bin/pagoda-analysis" in proc.stdout
    assert f"{tmp_path / 'p'}/bin is not on PATH" in proc.stderr
    assert os.access(tmp_path / "p" / "bin" / "pagoda-analysis", os.X_OK)
