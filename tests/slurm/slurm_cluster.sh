#!/usr/bin/env bash
# A single-node Slurm cluster on localhost for the dataset tests (Debian's slurm-wlm + munge),
# everything under one scratch folder BASE; no system service is touched.
#
#   slurm_cluster.sh start BASE   start munged, slurmctld, slurmd; wait until the node is idle;
#                                 prints the SLURM_CONF to export
#   slurm_cluster.sh stop BASE    cancel every job, wait for the queue to drain, stop the daemons
#
# Exit status 3 from start: this machine cannot run slurmd (missing packages, or the daemons do
# not come up); the test skips then, saying why. The facts behind it: ../../../shared/docs/
# slurm-notes.md (start order, permissions munged insists on, why clients need SLURM_CONF).
set -euo pipefail

cmd=${1:?start|stop}
base=$(realpath -m "${2:?BASE folder}")
conf=$base/slurm.conf
node=$(hostname -s)
ports=${QDGRASP_SLURM_PORTS:-6817,6818}
ctld_port=${ports%,*}
d_port=${ports#*,}

cannot() { echo "slurm_cluster: cannot start a localhost Slurm here: $*" >&2; exit 3; }

stop_pid() {  # TERM, then KILL after ~10 s
  local file=$1
  [[ -f $file ]] || return 0
  local pid
  pid=$(cat "$file" 2>/dev/null || true)
  [[ -n $pid ]] || return 0
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null || true
}

if [[ $cmd == stop ]]; then
  export SLURM_CONF=$conf
  if [[ -f $conf ]]; then
    timeout 5 scancel --user="$(id -un)" 2>/dev/null || true
    for _ in $(seq 100); do
      [[ -z $(timeout 3 squeue -h -o %i 2>/dev/null || true) ]] && break
      sleep 0.2
    done
  fi
  # slurmd before slurmctld, munged last; killing slurmd first with jobs left would leave
  # slurmstepd and the jobs running (slurmstepd ignores TERM), hence the drain above.
  stop_pid "$base/run/slurmd.pid"
  stop_pid "$base/run/slurmctld.pid"
  stop_pid "$base/run/munged.pid"
  exit 0
fi

[[ $cmd == start ]] || { echo "usage: $0 start|stop BASE" >&2; exit 2; }
for tool in munged slurmctld slurmd sbatch squeue scancel sinfo scontrol; do
  command -v "$tool" >/dev/null 2>&1 || cannot "$tool not installed (apt-get install slurmctld slurmd slurm-client munge)"
done

# A leftover folder of a crashed run is cleaned first.
"$0" stop "$base" >/dev/null 2>&1 || true
rm -rf "$base"
umask 022  # munged refuses group/world-writable log and socket folders
mkdir -p "$base"/{munge-key,munge-sock,run,log,spool/ctld,spool/d}
chmod 0700 "$base/munge-key"
chmod 0755 "$base/munge-sock"
dd if=/dev/urandom of="$base/munge-key/munge.key" bs=1024 count=1 status=none
chmod 0400 "$base/munge-key/munge.key"
socket=$base/munge-sock/munge.socket.2

hardware=$(slurmd -C 2>/dev/null | head -1 | sed -e 's/^NodeName=[^ ]* //') || true
[[ -n $hardware ]] || cannot "slurmd -C printed nothing"
cat > "$conf" <<EOF
ClusterName=qdgrasptest
SlurmctldHost=localhost
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$base/spool/ctld
SlurmdSpoolDir=$base/spool/d
SlurmctldPidFile=$base/run/slurmctld.pid
SlurmdPidFile=$base/run/slurmd.pid
SlurmctldLogFile=$base/log/slurmctld.log
SlurmdLogFile=$base/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$base/log/jobcomp.log
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
MinJobAge=300
NodeName=$node NodeAddr=127.0.0.1 $hardware State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

munged --key-file="$base/munge-key/munge.key" --socket="$socket" --pid-file="$base/run/munged.pid" \
  --log-file="$base/log/munged.log" --seed-file="$base/run/munged.seed" || cannot "munged did not start: $(tail -3 "$base/log/munged.log" 2>/dev/null)"
slurmctld -f "$conf" || cannot "slurmctld did not start: $(tail -3 "$base/log/slurmctld.log" 2>/dev/null)"
slurmd -f "$conf" -N "$node" || cannot "slurmd did not start: $(tail -3 "$base/log/slurmd.log" 2>/dev/null)"
export SLURM_CONF=$conf
for _ in $(seq 150); do
  state=$(timeout 3 sinfo -h -n "$node" -o %t 2>/dev/null || true)
  if [[ $state == idle ]]; then
    echo "$conf"
    exit 0
  fi
  sleep 0.2
done
"$0" stop "$base" >/dev/null 2>&1 || true
cannot "the node did not become idle in 30 s (sinfo: '${state:-}'; $(tail -2 "$base/log/slurmd.log" 2>/dev/null))"
