"""A one-node SLURM cluster on localhost, for testing the workflow's cluster profile for
real: munged, slurmctld and slurmd from Debian's slurm-wlm and munge, started directly
(no systemd) and stopped afterwards. Only processes started here are stopped, by their
process ids.

SLURM's own commands (sbatch, and srun inside jobs) read /etc/slurm/slurm.conf, so the
cluster's configuration is written there; a slurm.conf that this module did not write is
never overwritten.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path

SLURM_CONF = Path("/etc/slurm/slurm.conf")
MARKER = "# written by the project's test bed (tests/slurm_cluster.py)"
PARTITION = "local"


def _config(state: Path, host: str, cpus: int, memory_mb: int) -> str:
    return f"""{MARKER}
ClusterName=testbed
SlurmctldHost={host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=pmix
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
StateSaveLocation={state}/ctld
SlurmdSpoolDir={state}/spool
SlurmctldPidFile={state}/slurmctld.pid
SlurmdPidFile={state}/slurmd.pid
SlurmctldLogFile={state}/slurmctld.log
SlurmdLogFile={state}/slurmd.log
ReturnToService=2
MinJobAge=3600
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={memory_mb} State=UNKNOWN
PartitionName={PARTITION} Nodes={host} Default=YES MaxTime=INFINITE State=UP
"""


def missing_programs() -> list[str]:
    return [p for p in ("munged", "munge", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo")
            if shutil.which(p) is None and not Path("/usr/sbin", p).exists()]


def _wait(predicate, seconds: float, what: str) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.5)
    raise RuntimeError(f"SLURM test bed: {what} within {seconds:.0f} s")


def _pid(path: Path) -> int | None:
    try:
        return int(path.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _munge_works() -> bool:
    run = subprocess.run("munge -n | unmunge", shell=True, capture_output=True, text=True)
    return run.returncode == 0 and "Success" in run.stdout


@contextmanager
def local_cluster(state: Path):
    """Start the cluster, yield its partition name, stop what was started."""
    if os.geteuid() != 0:
        raise RuntimeError("the SLURM test bed starts system daemons and must run as root")
    if SLURM_CONF.exists() and MARKER not in SLURM_CONF.read_text():
        raise RuntimeError(f"{SLURM_CONF} exists and was not written by the test bed; "
                           f"refusing to replace it")
    state.mkdir(parents=True, exist_ok=True)
    (state / "ctld").mkdir(exist_ok=True)
    (state / "spool").mkdir(exist_ok=True)
    host = socket.gethostname().split(".")[0]
    cpus = os.cpu_count() or 1
    memory_mb = int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**20 * 0.8)
    SLURM_CONF.parent.mkdir(parents=True, exist_ok=True)
    SLURM_CONF.write_text(_config(state, host, cpus, memory_mb))

    started: list[int] = []
    try:
        if not _munge_works():
            Path("/run/munge").mkdir(parents=True, exist_ok=True)
            key = Path("/etc/munge/munge.key")
            if not key.exists():
                subprocess.run(["mungekey", "--create", "--keyfile", str(key)], check=True)
            subprocess.run(["munged", "--force", "--pid-file", str(state / "munged.pid")],
                           check=True, capture_output=True)
            _wait(lambda: _pid(state / "munged.pid") is not None, 10, "munged did not start")
            started.append(_pid(state / "munged.pid"))
            _wait(_munge_works, 10, "munge did not authenticate")
        subprocess.run(["slurmctld"], check=True)
        _wait(lambda: _pid(state / "slurmctld.pid") is not None, 15, "slurmctld did not start")
        started.append(_pid(state / "slurmctld.pid"))
        subprocess.run(["slurmd"], check=True)
        _wait(lambda: _pid(state / "slurmd.pid") is not None, 15, "slurmd did not start")
        started.append(_pid(state / "slurmd.pid"))

        def node_idle() -> bool:
            run = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True)
            return run.stdout.strip() == "idle"

        _wait(node_idle, 30, "the node did not become idle")
        yield PARTITION
    finally:
        for pid in reversed(started):
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for pid in started:
            end = time.monotonic() + 10
            while time.monotonic() < end:
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    break
                time.sleep(0.2)
        SLURM_CONF.unlink(missing_ok=True)
