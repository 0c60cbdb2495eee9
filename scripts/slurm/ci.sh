#!/usr/bin/env bash
# The cluster path on a real single-node Slurm (slurmctld + slurmd + munged on localhost):
#
# 1. submits the README's job array exactly as written there (the script is cut out of
#    README.md) and its `afterany` merge job, waits, and checks that the merged sweep.csv is
#    byte-identical to an unsharded run of the same command;
# 2. submits the array again held, cancels one element, releases the rest: the merge job must
#    fail (exit 2) naming exactly that shard; resubmits just that element (`sbatch --array=I`),
#    merges again and checks the result.
#
# Needs root, slurm-wlm and munge installed (`.ci/run` installs them) and target/release/wsmap.
# Stops the daemons it started by their process ids.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
export PATH="$repo/target/release:$PATH"
command -v wsmap >/dev/null || { echo "slurm-ci: build target/release/wsmap first"; exit 1; }

pids=()
stop() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  done
}
trap stop EXIT

# --- daemons -----------------------------------------------------------------------------
install -D -m 644 "$repo/scripts/slurm/slurm.conf" /etc/slurm/slurm.conf
install -D -m 644 "$repo/scripts/slurm/gres.conf" /etc/slurm/gres.conf
mkdir -p /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge /var/run/slurm /etc/munge
chown slurm:slurm /var/spool/slurmctld /var/log/slurm
chown munge:munge /run/munge /etc/munge
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
  chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key
fi
for i in $(seq 0 15); do : > "/var/spool/slurmd/fake-gpu$i"; done
rm -f /var/run/slurm/*.pid /run/munge/munged.pid
runuser -u munge -- /usr/sbin/munged --force --pid-file=/run/munge/munged.pid
for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
pids+=("$(cat /run/munge/munged.pid)")
/usr/sbin/slurmctld
for _ in $(seq 100); do [ -s /var/run/slurm/slurmctld.pid ] && break; sleep 0.1; done
pids+=("$(cat /var/run/slurm/slurmctld.pid)")
/usr/sbin/slurmd -N localhost
for _ in $(seq 100); do [ -s /var/run/slurm/slurmd.pid ] && break; sleep 0.1; done
pids+=("$(cat /var/run/slurm/slurmd.pid)")
for _ in $(seq 100); do
  [[ $(sinfo -h -o %t 2>/dev/null) == *idle* ]] && break
  scontrol update nodename=localhost state=resume 2>/dev/null || true
  sleep 0.5
done
sinfo
[[ $(sinfo -h -o %t) == *idle* ]] || { echo "slurm-ci: the node never became idle"; tail -n 20 /var/log/slurm/slurmd.log /var/log/slurm/slurmctld.log; exit 1; }

# --- the README's job array ----------------------------------------------------------------
work=$(mktemp -d)
cd "$work"
# The job script: the README block that starts with "# sweep.sbatch".
awk '/^```sh$/{getline l; if (l=="#!/bin/bash") {getline m; if (m ~ /^# sweep.sbatch/) {print l; print m; grab=1; next}}} grab && /^```$/{exit} grab{print}' "$repo/README.md" > sweep.sbatch
# The submission lines: the README block that starts with "jid=$(sbatch".
awk '/^```sh$/{getline l; if (l ~ /^jid=\$\(sbatch/) {print l; grab=1; next}} grab && /^```$/{exit} grab{print}' "$repo/README.md" > submit.sh
grep -q '^wsmap sweep' sweep.sbatch && grep -q 'afterany' submit.sh || { echo "slurm-ci: README job script or submission not found"; cat sweep.sbatch submit.sh; exit 1; }
echo "--- sweep.sbatch (from README.md)"; cat sweep.sbatch
echo "--- submission (from README.md)"; cat submit.sh
sweep_cmd=$(grep '^wsmap sweep' sweep.sbatch)
shards_dir=$(sed -E 's/.* -o ([^ ]+).*/\1/' <<<"$sweep_cmd")
result_dir=$(grep -o 'merge [^ "]* -o [^ "]*' submit.sh | awk '{print $4}')

wait_jobs() { # waits until none of the given job ids is pending or running
  for _ in $(seq 600); do
    if [ -z "$(squeue -h -j "$(IFS=,; echo "$*")" -o %i 2>/dev/null)" ]; then return 0; fi
    sleep 1
  done
  echo "slurm-ci: jobs $* did not finish in 10 minutes"; squeue; exit 1
}

# Run the README's submission lines, capturing the job ids they make.
# shellcheck disable=SC1091
source ./submit.sh > submit.out
merge_jid=$(awk '/Submitted batch job/{print $4}' submit.out | tail -1)
echo "array job $jid, merge job $merge_jid"
wait_jobs "$jid" "$merge_jid"
test -s "$result_dir/sweep.csv" || { echo "slurm-ci: merge produced no sweep.csv"; cat slurm-*.out; exit 1; }
n_shards=$(ls "$shards_dir" | grep -c '^shard-.*\.json$')
echo "$n_shards shards merged"

# The same command unsharded (no Slurm variables in this shell).
eval "${sweep_cmd/-o $shards_dir/-o unsharded}"
cmp unsharded/sweep.csv "$result_dir/sweep.csv"
echo "slurm-ci: merged sweep.csv is byte-identical to the unsharded run"

# --- one element cancelled, resubmitted alone, merged again -------------------------------
rm -rf "$shards_dir" "$result_dir" slurm-*.out
jid=$(sbatch --parsable --hold sweep.sbatch)
victim=5
scancel "${jid}_${victim}"
scontrol release "$jid"
merge_jid=$(sbatch --parsable --dependency=afterany:"$jid" --wrap "wsmap merge $shards_dir -o $result_dir")
wait_jobs "$jid" "$merge_jid"
state=$(scontrol show job "$merge_jid" -o 2>/dev/null | grep -o 'ExitCode=[0-9:]*' | head -1 || true)
echo "merge after the cancelled element: $state"
grep -q "indices $victim;" "slurm-$merge_jid.out" || { echo "slurm-ci: merge did not name the missing shard"; cat "slurm-$merge_jid.out"; exit 1; }
grep -q 'ExitCode=2:' <<<"$state" || { echo "slurm-ci: merge did not exit 2"; exit 1; }
test ! -e "$result_dir" || { echo "slurm-ci: a failed merge left $result_dir"; exit 1; }
cat "slurm-$merge_jid.out"
rerun=$(sbatch --parsable --array="$victim" sweep.sbatch)
wait_jobs "$rerun"
test -s "$shards_dir/$(printf 'shard-%04d-of-%04d.json' "$victim" "$n_shards")"
test "$(ls "$shards_dir" | grep -c '^shard-.*\.json$')" = "$n_shards"
wsmap merge "$shards_dir" -o "$result_dir" --quiet
cmp unsharded/sweep.csv "$result_dir/sweep.csv"
echo "slurm-ci: resubmitted element $victim alone; merged sweep.csv is byte-identical again"
cd /; rm -rf "$work"
