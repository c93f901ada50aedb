"""One owner per output (issue 15, item 2). On the main branch before this work, `run
--overwrite` started twice 0.3 s apart ended with the first run (exit 0) renaming a file
that held the second's results, and two `--resume` on one .partial both wrote into it.
Now the second writer is refused at once (exit 1, naming the owner), the first one's
file is its own, a lock left by a dead process is taken over with a note, and under
mpirun rank 0 holds the lock for all ranks."""
import fcntl
import os
import shutil
import signal
import socket
import subprocess
import time

import h5py
import pytest

from fault_support import JOB_TEXT, PAGODA, assert_bitwise_equal, env, pagoda

# long enough (a few seconds) for a second writer to arrive while the first runs: 4e8
# realization-steps, 3-4 s under the fused sdof stepper (at duration 20, 0.4 s, the first run
# had finished before the 0.5 s the stop test waits)
LONG = ["--set", "job.realizations=10000", "--set", "job.duration=200.0", "--set", "job.block=2000"]


def start(d, args):
    return subprocess.Popen([PAGODA, *args], cwd=d, env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def wait_for(path, timeout=30.0):
    t0 = time.monotonic()
    while not path.exists():
        assert time.monotonic() - t0 < timeout, f"{path} never appeared"
        time.sleep(0.02)


def assert_refused_by_owner(r, owner_pid):
    lines = r.stderr.splitlines()
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    assert "being written by another pagoda" in lines[0] and f"pid {owner_pid}" in lines[0], r.stderr


def test_two_overwrites_at_once(tmp_path):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    (tmp_path / "out.h5").write_bytes(b"an old result")
    first = start(tmp_path, ["run", "job.cfg", "-o", "out.h5", "--overwrite", "--quiet", *LONG])
    wait_for(tmp_path / "out.h5.partial.lock")
    time.sleep(0.3)
    second = pagoda(["run", "job.cfg", "-o", "out.h5", "--overwrite", "--quiet", *LONG, "--set", "job.seed=8"],
                    tmp_path)
    assert_refused_by_owner(second, first.pid)
    assert first.poll() is None, "the test needs the first run to be still running when the second arrives"
    out, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    with h5py.File(tmp_path / "out.h5", "r") as f:
        assert int(f.attrs["seed"]) == 7 and f["design/complete"][()].all()
    assert not (tmp_path / "out.h5.partial.lock").exists()


def test_two_resumes_of_one_partial(tmp_path):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    stopped = start(tmp_path, ["run", "job.cfg", "-o", "out.h5", "--quiet", *LONG])
    wait_for(tmp_path / "out.h5.partial.lock")
    time.sleep(0.5)
    stopped.send_signal(signal.SIGTERM)
    _, err = stopped.communicate(timeout=120)
    assert stopped.returncode == 3, err
    first = start(tmp_path, ["run", "job.cfg", "-o", "out.h5", "--resume", "--quiet", *LONG])
    wait_for(tmp_path / "out.h5.partial.lock")
    second = pagoda(["run", "job.cfg", "-o", "out.h5", "--resume", "--quiet", *LONG], tmp_path)
    assert_refused_by_owner(second, first.pid)
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    r = pagoda(["info", "out.h5", "--verify"], tmp_path)
    assert r.returncode == 0, r.stderr


@pytest.mark.quick
def test_a_held_lock_refuses_run_and_merge(tmp_path):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    r = pagoda(["run", "job.cfg", "-o", "a.h5", "--quiet"], tmp_path)
    assert r.returncode == 0, r.stderr
    for out in ("out.h5", "m.h5"):
        lock = tmp_path / f"{out}.partial.lock"
        with open(lock, "w") as holder:
            fcntl.flock(holder, fcntl.LOCK_EX)
            holder.write(f"{socket.gethostname()} {os.getpid()}\n")
            holder.flush()
            args = ["run", "job.cfg", "-o", out, "--quiet"] if out == "out.h5" else ["merge", "a.h5", "-o", out]
            assert_refused_by_owner(pagoda(args, tmp_path), os.getpid())
        assert not (tmp_path / out).exists() and not (tmp_path / f"{out}.partial").exists()
        lock.unlink()


def test_a_stale_lock_of_a_dead_process_is_taken_over(tmp_path):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    dead = subprocess.Popen(["true"])
    dead.wait()
    (tmp_path / "out.h5.partial.lock").write_text(f"{socket.gethostname()} {dead.pid}\n")
    r = pagoda(["run", "job.cfg", "-o", "out.h5", "--quiet"], tmp_path)
    assert r.returncode == 0, r.stderr
    assert f"left by pid {dead.pid}" in r.stderr and "no longer running" in r.stderr and "stale" in r.stderr, r.stderr
    assert not (tmp_path / "out.h5.partial.lock").exists()


def test_a_killed_owner_leaves_a_lock_the_next_run_takes(tmp_path):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    owner = start(tmp_path, ["run", "job.cfg", "-o", "out.h5", "--quiet", *LONG])
    wait_for(tmp_path / "out.h5.partial.lock")
    time.sleep(0.5)
    owner.kill()
    owner.communicate(timeout=60)
    assert (tmp_path / "out.h5.partial.lock").exists()
    r = pagoda(["run", "job.cfg", "-o", "out.h5", "--resume", "--quiet", *LONG], tmp_path)
    assert r.returncode == 0, r.stderr
    assert "stale lock" in r.stderr and f"pid {owner.pid}" in r.stderr, r.stderr


@pytest.mark.skipif(shutil.which("mpirun") is None, reason="no mpirun")
def test_under_mpirun_rank_0_holds_the_lock(tmp_path):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    e = env(OMPI_MCA_rmaps_base_oversubscribe="1")
    for k in ("OMPI_MCA_ess_singleton_isolated", "OMPI_MCA_pml", "OMPI_MCA_btl"):
        e.pop(k, None)
    mpirun = ["mpirun", "-n", "2", PAGODA, "run", "job.cfg", "--quiet"]
    r = subprocess.run([*mpirun, "-o", "two.h5"], cwd=tmp_path, env=e, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "two.h5.partial.lock").exists()
    one = pagoda(["run", "job.cfg", "-o", "one.h5", "--quiet"], tmp_path)
    assert one.returncode == 0, one.stderr
    assert_bitwise_equal(tmp_path / "one.h5", tmp_path / "two.h5")
    with open(tmp_path / "held.h5.partial.lock", "w") as holder:
        fcntl.flock(holder, fcntl.LOCK_EX)
        holder.write(f"{socket.gethostname()} {os.getpid()}\n")
        holder.flush()
        r = subprocess.run([*mpirun, "-o", "held.h5"], cwd=tmp_path, env=e, capture_output=True, text=True,
                           timeout=120)
    assert r.returncode == 1 and f"pid {os.getpid()}" in r.stderr, r.stderr
    assert sum(line.startswith("pagoda: error:") for line in r.stderr.splitlines()) == 1, r.stderr
    assert not (tmp_path / "held.h5.partial").exists()


def test_an_unwritable_output_folder_is_bad_input(tmp_path):
    # the lock is taken before anything else: an output folder where no file can be made
    # is exit 1 with the reason (on main: exit 2, "cannot create", no errno). /sys refuses
    # new files even to root, which permission bits would not.
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    r = pagoda(["run", "job.cfg", "-o", "/sys/out.h5", "--quiet"], tmp_path)
    lines = r.stderr.splitlines()
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    assert "/sys/out.h5.partial.lock" in lines[0] and "Permission denied" in lines[0], r.stderr
