"""The tiny config's scenes through the SLURM profile on a one-node cluster started here, against a
local run of the same config: the outputs must be equal.

Needs Debian's slurm-wlm and munge (`apt-get install slurm-wlm munge`; .ci/run installs them)
and root (munged, slurmctld and slurmd run on this machine; the test writes /etc/slurm/slurm.conf,
marked as its own).  Skipped, with the reason, where they cannot start.  About two minutes.
"""
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from test_pipeline import ROOT, SNAKEMAKE, workdir

CONF = Path("/etc/slurm/slurm.conf")
MARK = "# written by tests/test_slurm.py"


def _start_cluster(state):
    missing = [b for b in ("munged", "slurmctld", "slurmd", "sbatch", "squeue") if shutil.which(b) is None
               and not Path(f"/usr/sbin/{b}").exists()]
    if missing:
        pytest.skip(f"SLURM cannot start here: {', '.join(missing)} not installed (apt-get install slurm-wlm munge)")
    if os.geteuid() != 0:
        pytest.skip("SLURM cannot start here: munged, slurmctld and slurmd need root")
    if CONF.exists() and MARK not in CONF.read_text():
        pytest.skip(f"SLURM cannot start here: {CONF} belongs to another cluster")
    host = socket.gethostname().split(".")[0]
    mem = int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 ** 20) - 2000
    state.mkdir(parents=True, exist_ok=True)
    CONF.parent.mkdir(parents=True, exist_ok=True)
    CONF.write_text(f"""{MARK}
ClusterName=local
SlurmctldHost={host}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation={state}/ctld
SlurmdSpoolDir={state}/spool
SlurmctldPidFile={state}/slurmctld.pid
SlurmdPidFile={state}/slurmd.pid
SlurmctldLogFile={state}/slurmctld.log
SlurmdLogFile={state}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
MinJobAge=300
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName={host} CPUs={os.cpu_count()} RealMemory={mem} State=UNKNOWN
PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP
""")
    key = Path("/etc/munge/munge.key")
    if not key.exists():
        key.parent.mkdir(parents=True, exist_ok=True)
        key.write_bytes(os.urandom(1024))
        shutil.chown(key, "munge", "munge")
        key.chmod(0o400)
    Path("/run/munge").mkdir(parents=True, exist_ok=True)
    shutil.chown("/run/munge", "munge", "munge")
    subprocess.run(["pkill", "-x", "slurmctld"], check=False)
    subprocess.run(["pkill", "-x", "slurmd"], check=False)
    if subprocess.run(["pgrep", "-x", "munged"], capture_output=True).returncode != 0:
        subprocess.run(["/usr/sbin/munged", "--force"], check=False, capture_output=True)
    for daemon in ("slurmctld", "slurmd"):
        (state / "ctld").mkdir(exist_ok=True)
        (state / "spool").mkdir(exist_ok=True)
        p = subprocess.run([f"/usr/sbin/{daemon}"], capture_output=True, text=True)
        if p.returncode != 0:
            pytest.skip(f"SLURM cannot start here: {daemon}: {p.stderr.strip()[:200]}")
    for _ in range(30):
        p = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
        if p.returncode == 0 and p.stdout.strip() in ("idle", "mixed", "allocated"):
            return
        time.sleep(1)
    pytest.skip(f"SLURM cannot start here: the node did not come up ({p.stdout.strip()} {p.stderr.strip()[:200]})")


def test_tiny_config_through_the_slurm_profile_equals_a_local_run(tmp_path):
    _start_cluster(tmp_path / "slurm")
    try:
        (tmp_path / "local").mkdir()
        (tmp_path / "cluster").mkdir()
        local, cluster = workdir(tmp_path / "local"), workdir(tmp_path / "cluster")
        # the tiny config's scenes on every engine, without its studies (the same jobs, fewer of them:
        # every rule kind a scene needs goes through the cluster; the studies' rules are the pipeline
        # tests' own)
        cfg = yaml.safe_load((local / "config/tiny.yaml").read_text())
        cfg["scenes"] = ["scenes/verification/oblique_sliding.yaml", "scenes/small/fig09_root12_v04.yaml"]
        cfg["studies"] = {}
        for wd in (local, cluster):
            (wd / "config/slurm_test.yaml").write_text(yaml.safe_dump(cfg))
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        p = subprocess.run([SNAKEMAKE, "--cores", "2", "--configfile", "config/slurm_test.yaml", "-q"], cwd=local,
                           env=env, capture_output=True, text=True)
        assert p.returncode == 0, p.stderr[-2000:]
        # no accounting database on the test cluster: ask squeue, and soon
        p = subprocess.run([SNAKEMAKE, "--profile", "profiles/slurm", "--configfile", "config/slurm_test.yaml",
                            "--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks", "2"],
                           cwd=cluster, env=env, capture_output=True, text=True, timeout=1200)
        assert p.returncode == 0, p.stderr[-3000:]
        assert "submitted with SLURM jobid" in p.stderr + p.stdout
        compared = 0
        for f in sorted((local / "results").rglob("*")):
            rel = f.relative_to(local)
            if f.suffix in (".csv",) and "logs" not in rel.parts and "studies" not in rel.parts \
                    and "compare" not in rel.parts:
                assert (cluster / rel).read_bytes() == f.read_bytes(), rel
                compared += 1
        assert compared >= 6
    finally:
        subprocess.run(["pkill", "-x", "slurmd"], check=False)
        subprocess.run(["pkill", "-x", "slurmctld"], check=False)
        # the test's slurm.conf goes with its cluster: left behind, it points every later `scontrol`
        # (Snakemake's SLURM plugin asks it at import) at a controller that is gone, ~9 s a snakemake start
        if CONF.exists() and MARK in CONF.read_text():
            CONF.unlink()
