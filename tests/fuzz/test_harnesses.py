"""The libFuzzer harnesses in the suite (issue 15, item 8): each replays the inputs of the
defects it found (tests/fuzz/regressions/<harness>/, all fixed; they must stay fixed), then
fuzzes for PAGODA_FUZZ_SECONDS (60 in the suite) from a seed corpus with a fixed seed.
A crash, a sanitizer report, a leak of pagoda's or a broken refusal contract (a message
that is not one line, an unexpected status: tests/fuzz/fuzz_support.c) fails the test and
leaves the input in the test's temporary directory (its path is in the failure).

Seeds: job_load and set start from the shipped jobs/*.cfg and a few --set lines;
h5_readers edits a result file this test makes with the ordinary build ($PAGODA_BIN).
The harnesses are in $PAGODA_FUZZ_DIR (build/sanitize/tests/fuzz, the `sanitize.build` entry).

Run with: PAGODA_FUZZ_DIR=build/sanitize/tests/fuzz PAGODA_BIN=build/pagoda \\
    /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/fuzz
"""
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
FUZZ_DIR = Path(os.environ.get("PAGODA_FUZZ_DIR", str(REPO / "build" / "sanitize" / "tests" / "fuzz")))
PAGODA = os.environ.get("PAGODA_BIN", str(REPO / "build" / "pagoda"))
SECONDS = int(os.environ.get("PAGODA_FUZZ_SECONDS", "60"))

SMALL_JOB = """\
job: { name = "fuzz-base"; model = "eb_outrigger"; seed = 7; realizations = 8;
       dt = 0.05; duration = 2.0; output_every = 4; block = 4; };
model: { form = "single_mode"; modes = 3; };
excitation: { type = "kanai_tajimi"; units = "dimensionless"; S0 = 1.0e-6; omega_g = 9.42;
              zeta_g = 0.4; envelope = { type = "shinozuka_sato"; beta1 = 0.05; beta2 = 0.1; }; };
sweep: { position = [0.3, 0.7]; mode = [1, 3]; };
output: { per_realization = true; samples = 2; };
"""

SET_SEEDS = [
    "job.realizations=500",
    "sweep.model.C_d=[1000, 5000]\nexcitation.S0=0.01",
    "job.seed=4294967296\nsweep.position={ from = 0.1; to = 0.9; step = 0.1; }",
    "model.form=\"coupled\"\nmodel.n_outriggers=2\nsweep.position=[[0.2,0.4]]",
]


def environment(extra=None):
    env = dict(os.environ)
    # the fuzz stage's leak suppressions: libconfig's scanner only (no MPI in the harnesses)
    env["LSAN_OPTIONS"] = f"suppressions={HERE / 'lsan.supp'}:print_suppressions=0"
    env.setdefault("ASAN_OPTIONS", "detect_leaks=1")
    # intercept_tls_get_addr=0: see PAGODA_SANITIZER_ENV in tests/CMakeLists.txt (clang 14's
    # TLS interceptor can crash LeakSanitizer's tracer at exit)
    env["ASAN_OPTIONS"] += ":allocator_may_return_null=1:intercept_tls_get_addr=0"
    env.update(extra or {})
    return env


def seed_corpus(name, corpus, tmp_path):
    if name == "job_load":
        for job in sorted((REPO / "jobs").glob("*.cfg")):
            shutil.copy(job, corpus / job.name)
        (corpus / "small.cfg").write_text(SMALL_JOB)
    elif name == "set":
        for i, text in enumerate(SET_SEEDS):
            (corpus / f"seed{i}").write_text(text)
    else:
        for i, data in enumerate([b"\x01\x00\x00", bytes(range(64)), bytes(range(255, 55, -1))]):
            (corpus / f"seed{i}").write_bytes(data)


def h5_environment(tmp_path):
    """The result file the h5_readers harness damages, written by the ordinary build."""
    job = tmp_path / "base.cfg"
    job.write_text(SMALL_JOB)
    base = tmp_path / "base.h5"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    for k in ("ASAN_OPTIONS", "LSAN_OPTIONS", "UBSAN_OPTIONS"):
        env.pop(k, None)
    proc = subprocess.run([PAGODA, "run", str(job), "-o", str(base), "--quiet"], env=env, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return {"PAGODA_FUZZ_JOB": str(job), "PAGODA_FUZZ_RESULT": str(base)}


def tail(text, n=60):
    return "\n".join(text.splitlines()[-n:])


@pytest.mark.parametrize("name", ["job_load", "set", "h5_readers"])
def test_harness(tmp_path, name):
    harness = FUZZ_DIR / f"fuzz_{name}"
    assert harness.exists(), f"{harness} missing: tests/sanitize/build-tree sanitize builds it"
    extra = h5_environment(tmp_path) if name == "h5_readers" else {}
    env = environment(extra)
    dictionary = [f"-dict={HERE / 'job.dict'}"] if name in ("job_load", "set") else []
    artifacts = tmp_path / "artifacts"
    artifacts.mkdir()

    regressions = sorted((HERE / "regressions" / name).glob("*"))
    if regressions:
        proc = subprocess.run([str(harness), *map(str, regressions)], cwd=tmp_path, env=env, capture_output=True,
                              text=True, timeout=300)
        assert proc.returncode == 0, f"a fixed defect is back:\n{tail(proc.stderr)}"

    corpus = tmp_path / "corpus"
    corpus.mkdir()
    seed_corpus(name, corpus, tmp_path)
    proc = subprocess.run([str(harness), f"-max_total_time={SECONDS}", "-seed=1", "-timeout=20", "-rss_limit_mb=2048",
                           "-print_final_stats=1", f"-artifact_prefix={artifacts}/", *dictionary, str(corpus)],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=SECONDS + 300)
    found = sorted(p.name for p in artifacts.iterdir())
    assert proc.returncode == 0 and not found, (
        f"fuzz_{name} found a defect; inputs kept in {artifacts}: {found}\n{tail(proc.stderr)}")
    stats = [l for l in proc.stderr.splitlines() if l.startswith("stat::number_of_executed_units")]
    print(f"fuzz_{name}: {stats[0] if stats else 'no stats'}")
