#!/usr/bin/env bash
# End-to-end test of spine-batch on Slurm, on this machine: installs Slurm
# and munge from Debian, starts a single-node controller and daemon, submits
# the array job on a small phantom cohort, waits, merges the shard
# summaries and checks them. Run from the repository root after a build:
#   bash scripts/slurm/slurm_test.sh [BUILD_DIR]
# Needs root (it writes /etc/slurm and starts daemons); stops them at exit.
set -euo pipefail
# It rewrites /etc/slurm and starts daemons: only where that is intended.
if [ "${CI:-}" != "true" ] && [ "${LIBSPINE_SLURM_TEST:-}" != "1" ]; then
  echo "slurm test skipped: set LIBSPINE_SLURM_TEST=1 (it installs Slurm and rewrites /etc/slurm)"
  exit 77
fi
if pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null; then
  echo "slurm test skipped: a Slurm daemon already runs on this machine"
  exit 77
fi
build=$(realpath "${1:-build}")
here=$(cd "$(dirname "$0")" && pwd)
shards=3
patients=6

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends slurm-wlm munge
fi

work=$(mktemp -d /tmp/libspine-slurm-XXXXXX)
chmod 755 "$work"
cleanup() {
  $SUDO pkill -x slurmd 2>/dev/null || true
  $SUDO pkill -x slurmctld 2>/dev/null || true
  $SUDO pkill -x munged 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# munge: a fresh key, daemon in the background.
$SUDO mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
if [ ! -s /etc/munge/munge.key ]; then
  $SUDO dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
$SUDO chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
$SUDO chmod 400 /etc/munge/munge.key
if [ -n "$SUDO" ]; then sudo -u munge /usr/sbin/munged --force; else runuser -u munge -- /usr/sbin/munged --force; fi

# Slurm: one node, this host, no cgroups.
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2/1024) - 512}' /proc/meminfo)
$SUDO mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
$SUDO tee /etc/slurm/slurm.conf >/dev/null <<CONF
ClusterName=libspine-test
SlurmctldHost=${host}
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ReturnToService=2
NodeName=${host} CPUs=${cpus} RealMemory=${mem} State=UNKNOWN
PartitionName=batch Nodes=${host} Default=YES MaxTime=INFINITE State=UP
CONF
$SUDO tee /etc/slurm/cgroup.conf >/dev/null <<CONF
CgroupPlugin=autodetect
CONF
$SUDO slurmctld -i
$SUDO slurmd
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -qE "idle|mixed" && break
  sleep 1
done
sinfo

# A small phantom cohort and its manifest.
"$build/tools/spine-phantom" cohort --n $patients --seed 42 --out "$work/cohort" 2>/dev/null
tail -n +2 "$work/cohort/manifest.csv" | awk -F, 'BEGIN {print "patient_id,patient_dir"} {print $1",cohort/"$2}' \
  > "$work/manifest.csv"

job=$(SPINE_BATCH="$build/tools/spine-batch" sbatch --parsable --array=1-$shards --chdir="$work" \
  --export=ALL "$here/spine_batch_array.sbatch" "$work/manifest.csv" "$work/out")
echo "submitted array job $job"
# The cohort task after the array (one candidate: the search itself is
# tested in tools_cohort_test.cc).
cohort_job=$(SPINE_DISCOVER="$build/tools/spine-discover" sbatch --parsable \
  --dependency=afterany:"$job" --chdir="$work" --export=ALL "$here/spine_cohort_discover.sbatch" \
  "$work/manifest.csv" "$work/cohort_discovery" --candidate sagittal_stiffness --folds 2)
echo "submitted cohort task $cohort_job after $job"
for _ in $(seq 900); do
  [ -z "$(squeue -h -j "$job,$cohort_job" 2>/dev/null)" ] && break
  sleep 1
done
cat "$work"/spine-batch-*.log "$work"/spine-cohort-discover-*.log || true
"$build/tools/spine-batch" merge --out "$work/merged" "$work"/out/summary-shard-*-of-$shards.json
done_count=$(grep -c ',done,' "$work/merged/summary.csv" || true)
echo "merged summary: $done_count of $patients done"
test "$done_count" -eq "$patients"
grep -q '"status": "completed"' "$work/cohort_discovery/cohort.json"
echo "cohort task: $(grep -c '"id"' "$work/cohort_discovery/cohort.json") patients searched"
echo "slurm test: ok"
