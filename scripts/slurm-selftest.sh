#!/usr/bin/env bash
# Slurm self-test: install and start a one-node Slurm on localhost (Debian's
# slurm-wlm and munge; needs root, as in CI), submit a study as an array of
# shards with deploy/slurm/submit.sh, wait for the dependent merge, and
# check that the merged CSV equals the same study run locally, byte for
# byte. Configuration as in the project's verified one-node notes.
#
#   scripts/slurm-selftest.sh            # uses target/debug/terrasim (from cargo test) or builds it
#   TERRASIM=path scripts/slurm-selftest.sh
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
say() { echo "slurm-selftest: $*"; }

terrasim=${TERRASIM:-}
if [ -z "$terrasim" ]; then
  terrasim=$repo/target/debug/terrasim
  [ -x "$terrasim" ] || cargo build --locked --quiet
fi
terrasim=$(realpath "$terrasim")

if ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  say "installing slurm-wlm and munge"
  [ "$(id -u)" = 0 ] || { say "needs root to install Slurm"; exit 1; }
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

host=$(hostname -s)
if ! sinfo -h -o %T 2>/dev/null | grep -q idle; then
  say "configuring a one-node cluster on $host"
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 400 /etc/munge/munge.key
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown -R munge:munge /run/munge /var/log/munge /var/lib/munge
  pgrep -x munged >/dev/null || runuser -u munge -- munged
  conf=/etc/slurm/slurm.conf
  mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
  mem=$(( $(free -m | awk '/^Mem:/ {print $7}') * 8 / 10 ))
  cat > "$conf" <<CONF
ClusterName=selftest
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$host CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  rm -f /etc/slurm/cgroup.conf
  pgrep -x slurmctld >/dev/null || slurmctld
  pgrep -x slurmd >/dev/null || slurmd
  for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -q idle && break
    sleep 1
  done
fi
sinfo -h -o %T | grep -q idle || { say "the node did not come up"; sinfo || true; tail -20 /var/log/slurm/*.log || true; exit 1; }
say "node $host idle"

work=$(mktemp -d /tmp/terrasim-slurm.XXXXXX)
trap 'rm -rf "$work"' EXIT
study=deploy/slurm/selftest-study.toml
# 3 shards, at most 2 at once.
read -r array merge < <(TERRASIM=$terrasim deploy/slurm/submit.sh "$study" "$work/cluster" 3 2)
say "submitted array $array (3 shards) and merge $merge"
# Wait until neither job is queued any more (accounting is off on this
# one-node cluster, so squeue is what there is); a merge whose dependency
# can never be met (a failed shard) is cancelled.
for _ in $(seq 900); do
  queued=$(squeue -h -j "$array,$merge" -o "%i %T %r" 2>/dev/null || true)
  [ -z "$queued" ] && break
  if grep -q DependencyNeverSatisfied <<<"$queued"; then
    say "a shard failed: the merge can never run"
    scancel "$merge" || true
    break
  fi
  sleep 1
done
[ -s "$work/cluster/merged.csv" ] || {
  say "no merged.csv: the jobs did not finish"
  cat "$work"/cluster/slurm-*.out 2>/dev/null || true
  exit 1
}
shards=$(ls "$work"/cluster/slurm-"$array"_*.out 2>/dev/null | wc -l)
say "$shards array tasks ran; merged $(($(wc -l < "$work/cluster/merged.csv") - 1)) runs"
[ "$shards" -ge 2 ] || { say "expected at least 2 array tasks, saw $shards"; exit 1; }

"$terrasim" sweep "$study" --out "$work/local" >/dev/null
if cmp -s "$work/cluster/merged.csv" "$work/local/merged.csv"; then
  say "OK: the cluster's merged CSV equals the local run's, byte for byte"
else
  say "FAILED: the cluster's merged CSV differs from the local run's"
  diff "$work/cluster/merged.csv" "$work/local/merged.csv" | head -20
  exit 1
fi

# The Kubernetes manifests: valid YAML, the study an Indexed Job (where
# PyYAML is available; tests/study.rs checks the fields without it).
if python3 -c 'import yaml' 2>/dev/null; then
  python3 - deploy/k8s/*.yaml <<'PY'
import sys, yaml
for f in sys.argv[1:]:
    d = yaml.safe_load(open(f))
    assert isinstance(d, dict) and "kind" in d, f
    if f.endswith("study-job.yaml"):
        assert d["kind"] == "Job" and d["spec"]["completionMode"] == "Indexed", f
print("slurm-selftest: k8s manifests parse as YAML; the study is an Indexed Job")
PY
fi
