#!/usr/bin/env bash
# The README's cluster recipe, on a real Slurm: starts a private munged, slurmctld and slurmd (one node, this
# machine, in WORK_DIR, a link to a directory under /tmp, on free ports), submits a small capture-range study as a
# job array with --shard slurm, merges it, and checks that the array ran every row exactly once and that the merged
# rows and table equal those of the same study run in one process. Also checks that --shard slurm outside a job
# array is a usage error.
#
#   CheckSlurmJobArray.sh TOOL WORK_DIR
#
# Exits 77 (skipped) when not root or when Slurm or MUNGE is not installed (apt install slurmctld slurmd
# slurm-client munge). Stops only the daemons it started, by their pid files.
set -u
tool=$(realpath "$1") # the tasks run in WORK_DIR
work=$2

skip() {
  echo "skipped: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "a private slurmctld/slurmd/munged needs root"
for command in slurmctld slurmd sbatch sinfo munged mungekey; do
  command -v "$command" > /dev/null || skip "'$command' is not installed (apt install slurmctld slurmd slurm-client munge)"
done

# The daemons' files are in a short directory under /tmp that WORK_DIR links to: MUNGE's socket and slurmd's step
# sockets are Unix sockets, whose paths may not exceed 108 bytes, and a build tree can be deep (inside ITK's build:
# .../itk-build/Modules/Remote/TsallisRegistration/test/slurm-job-array).
if [ -L "$work" ]; then
  rm -rf "$(readlink "$work")"
fi
rm -rf "$work"
D=$(mktemp -d /tmp/tsallis-slurm.XXXXXX)
ln -s "$D" "$work"
chmod 700 "$D"
mkdir -p "$D/state" "$D/spool" "$D/munge"
chmod 700 "$D/munge"

stop() {
  for pidFile in "$D/slurmd.pid" "$D/slurmctld.pid" "$D/munge/munged.pid"; do
    if [ -s "$pidFile" ]; then
      kill "$(cat "$pidFile")" 2> /dev/null
    fi
  done
  sleep 1
  for pidFile in "$D/slurmd.pid" "$D/slurmctld.pid" "$D/munge/munged.pid"; do
    if [ -s "$pidFile" ]; then
      kill -9 "$(cat "$pidFile")" 2> /dev/null
    fi
  done
}
trap stop EXIT
trap "exit 1" TERM INT HUP # so that the EXIT trap stops the daemons then too
fail() {
  echo "FAIL: $*"
  for log in "$D/ctld.log" "$D/d.log" "$D/munge/munged.log"; do
    [ -f "$log" ] && { echo "--- last lines of $log"; tail -n 15 "$log"; }
  done
  exit 1
}

# 1. MUNGE, with its own key and socket (the machine's /etc/munge is left alone).
mungekey --create --keyfile="$D/munge/munge.key" > /dev/null 2>&1 || fail "mungekey could not create a key"
chmod 600 "$D/munge/munge.key"
socket="$D/munge/munge.socket"
munged --force --socket="$socket" --key-file="$D/munge/munge.key" --pid-file="$D/munge/munged.pid" \
  --log-file="$D/munge/munged.log" --seed-file="$D/munge/munged.seed" > /dev/null 2>&1 || fail "munged did not start"
munge --socket="$socket" -n | unmunge --socket="$socket" | grep -q "STATUS: *Success" || fail "munge round trip failed"

# 2. slurm.conf: this host as the only node, ports chosen free.
host=$(hostname -s)
free_port() {
  local port
  for port in $(shuf -i 20000-59000 -n 50); do
    if ! (echo > "/dev/tcp/127.0.0.1/$port") 2> /dev/null; then
      echo "$port"
      return
    fi
  done
  return 1
}
ctldPort=$(free_port) || fail "no free port"
dPort=$(free_port) || fail "no free port"
cat > "$D/slurm.conf" << EOF
ClusterName=tsallistest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctldPort
SlurmdPort=$dPort
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/ctld.log
SlurmdLogFile=$D/d.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
MailProg=/bin/true
SchedulerType=sched/backfill
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$D/slurm.conf"
slurmctld || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
for _ in $(seq 60); do
  sinfo -h -N -o "%t" 2> /dev/null | grep -qE "^(idle|mix|alloc)" && break
  sleep 1
done
sinfo -h -N -o "%t" | grep -qE "^(idle|mix|alloc)" || fail "the node did not become idle: $(sinfo -h -N -o '%t %E' 2>&1)"

# 3. The study: a phantom PET to MR, 3 measures, 2 misalignment levels, 3 starts (18 rows), cheap schedule.
"$tool" phantom --out "$D/patient" --seed 2 > /dev/null || fail "tsallis phantom failed"
study=(capture-range --fixed "$D/patient/mr.nii.gz" --moving "$D/patient/pet.nii.gz"
  --truth "$D/patient/pet_truth.tfm" --starts 3 --levels 10,30 --fov 1 --measures mi,nmi,nmit:1.1
  --pyramid 6 --final-step-divisor 4)
export ITK_GLOBAL_DEFAULT_NUMBER_OF_THREADS=1

# Outside a job array, --shard slurm is a usage error (exit 2, one line naming the variable).
env -u SLURM_ARRAY_TASK_ID "$tool" "${study[@]}" --out "$D/outside" --shard slurm > "$D/outside.txt" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "--shard slurm outside a job array exited $rc, not 2"
grep -q "^tsallis capture-range: --shard slurm: SLURM_ARRAY_TASK_ID is not set" "$D/outside.txt" ||
  fail "unexpected message: $(cat "$D/outside.txt")"
[ ! -e "$D/outside" ] || fail "--shard slurm outside a job array created '$D/outside'"

# The array, submitted as the README does: tasks 3, 5 and 7 (so the shard index is not the task id), then the
# merge as a job that depends on the whole array (and is cancelled, ending the wait, if a task fails).
{
  echo "#!/bin/bash"
  printf 'exec '
  printf '%q ' "$tool" "${study[@]}" --out "$D/array" --shard slurm --quiet
  echo
} > "$D/job.sh"
job=$(sbatch --parsable --array=3-7:2 --job-name=tsallis-test --chdir="$D" --output="$D/task_%a.out" "$D/job.sh" \
  2> "$D/sbatch.txt") || fail "sbatch failed: $(cat "$D/sbatch.txt")"
merge=$(printf '%q ' "$tool" "${study[@]}" --out "$D/array" --merge)
# In the background, so that a TERM (a CTest timeout) interrupts the wait and the EXIT trap stops the daemons.
timeout 600 sbatch --wait --dependency="afterok:$job" --kill-on-invalid-dep=yes --job-name=tsallis-merge --chdir="$D" \
  --output="$D/merge.out" --wrap "$merge" > "$D/sbatch.txt" 2>&1 &
wait $!
rc=$?
[ "$rc" -eq 0 ] || fail "the merge job exited $rc: $(cat "$D/sbatch.txt" "$D/merge.out" "$D"/task_*.out 2> /dev/null)"
[ -f "$D/array/capture_table.md" ] ||
  fail "no capture_table.md: the merge job did not run (a failed task cancels it); task output: $(cat "$D"/task_*.out 2> /dev/null)"

# 4. The same study in one process.
"$tool" "${study[@]}" --out "$D/single" --quiet > /dev/null || fail "the single-process study failed"

# Every row once, in the shard it belongs to; the same rows (all but the time) and table as one process.
without_seconds() { # the CSV rows of the given files, without the header and the seconds column, sorted
  awk -F, 'FNR == 1 { for (i = 1; i <= NF; ++i) if ($i == "seconds") s = i; next }
           { line = ""; for (i = 1; i <= NF; ++i) if (i != s) line = line (i > 1 ? "," : "") $i; print line }' "$@" |
    sort -t, -k1,1n
}
for shard in 0 1 2; do
  file="$D/array/capture_shard_$shard.csv"
  [ -f "$file" ] || fail "task of shard $shard wrote no $file"
  wrong=$(awk -F, -v s="$shard" 'FNR > 1 && $1 % 3 != s' "$file" | wc -l)
  [ "$wrong" -eq 0 ] || fail "$file holds $wrong rows of other shards"
done
rows=$(without_seconds "$D"/array/capture_shard_*.csv | wc -l)
unique=$(without_seconds "$D"/array/capture_shard_*.csv | cut -d, -f1 | sort -u | wc -l)
[ "$rows" -eq 18 ] && [ "$unique" -eq 18 ] || fail "the array wrote $rows rows ($unique distinct), not 18"
diff <(without_seconds "$D"/array/capture_shard_*.csv) <(without_seconds "$D/single/capture.csv") > "$D/rows.diff" ||
  fail "array rows differ from the single-process rows: $(head -n 6 "$D/rows.diff")"
cmp -s "$D/array/capture_table.md" "$D/single/capture_table.md" ||
  fail "the merged table differs from the single-process table: $(diff "$D/array/capture_table.md" "$D/single/capture_table.md" | head)"
echo "slurm job array: 3 tasks (ids 3, 5, 7) ran 18 rows once each; merged rows and table equal the single-process study"
exit 0
