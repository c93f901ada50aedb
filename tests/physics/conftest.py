"""pytest configuration of the physics tests: makes the helper module importable under any
--import-mode; the `run` fixture skips a test with a clear reason when the pagoda binary
is missing (tests of the independent reference computations still run)."""

import sys
from pathlib import Path

import pytest

_HERE = Path(__file__).resolve().parent
if str(_HERE) not in sys.path:
    sys.path.insert(0, str(_HERE))

import pagoda_physics  # noqa: E402


@pytest.fixture
def run(tmp_path):
    """run(job_dict, name) -> path of the HDF5 file written by `pagoda run JOB -o OUT --quiet`."""
    reason = pagoda_physics.binary_missing_reason()
    if reason:
        pytest.skip(reason)

    def _run(job, name="job", timeout=600):
        return pagoda_physics.run_job(tmp_path, job, name=name, timeout=timeout)
    return _run
