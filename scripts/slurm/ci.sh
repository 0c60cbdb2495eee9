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
# Character devices (Slurm refuses plain files), so that --gres=gpu:1 assigns one and sets
# SLURM_JOB_GPUS / CUDA_VISIBLE_DEVICES as on a GPU node.
for i in $(seq 0 15); do rm -f "/var/spool/slurmd/fake-gpu$i"; mknod "/var/spool/slurmd/fake-gpu$i" c 1 3; done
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
# The merge job: the sweep's own command line with --merge OUT (README).
merge_cmd=$(grep -o '"wsmap sweep [^"]* --merge [^"]*"' submit.sh | tr -d '"')
result_dir=$(grep -o -- '--merge [^ ]*' <<<"$merge_cmd" | awk '{print $2}')
[ -n "$merge_cmd" ] && [ "${merge_cmd%% --merge*}" = "${sweep_cmd% --quiet}" ] || { echo "slurm-ci: the README's merge job is not the array's command line + --merge: $merge_cmd"; exit 1; }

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
# Every element records the GPU Slurm assigned it (--gres=gpu:1), here unused (CPU backend).
assigned=$(grep -l '"scheduler_gpu": *"SLURM_JOB_GPUS=[0-9]* (not used: the CPU backend ran)"' "$shards_dir"/shard-*.json | wc -l)
test "$assigned" = "$n_shards" || { echo "slurm-ci: $assigned of $n_shards shards record their assigned GPU"; grep -h scheduler_gpu "$shards_dir"/shard-*.json; exit 1; }
grep -h -o '"scheduler_gpu": *"[^"]*"' "$shards_dir"/shard-*.json | sort | uniq -c

# The same command unsharded (no Slurm variables in this shell).
eval "${sweep_cmd/-o $shards_dir/-o unsharded}"
cmp unsharded/sweep.csv "$result_dir/sweep.csv"
echo "slurm-ci: merged sweep.csv is byte-identical to the unsharded run"

# --- the tasks of one step as the shards (srun --ntasks=2, no array) --------------------------
# Both tasks see SLURM_STEP_NUM_TASKS=2 and SLURM_PROCID 0 and 1: two shards, not one twice.
step_cmd="${sweep_cmd/-o $shards_dir/-o step-shards}"
jid=$(sbatch --parsable --ntasks=2 --wrap "srun $step_cmd")
wait_jobs "$jid"
ls step-shards
test "$(ls step-shards | grep -c '^shard-000[01]-of-0002\.json$')" = 2 || { echo "slurm-ci: srun --ntasks=2 did not write shards 0 and 1 of 2"; cat "slurm-$jid.out"; exit 1; }
step_merge="${merge_cmd/-o $shards_dir/-o step-shards}"
eval "${step_merge/--merge $result_dir/--merge step-result} --quiet"
cmp unsharded/sweep.csv step-result/sweep.csv
echo "slurm-ci: the two tasks of srun --ntasks=2 computed the two shards; merged byte-identically"

# --- one element cancelled, resubmitted alone, merged again -------------------------------
rm -rf "$shards_dir" "$result_dir" slurm-*.out
jid=$(sbatch --parsable --hold sweep.sbatch)
victim=5
scancel "${jid}_${victim}"
scontrol release "$jid"
merge_jid=$(sbatch --parsable --dependency=afterany:"$jid" --wrap "$merge_cmd")
wait_jobs "$jid" "$merge_jid"
state=$(scontrol show job "$merge_jid" -o 2>/dev/null | grep -o 'ExitCode=[0-9:]*' | head -1 || true)
echo "merge after the cancelled element: $state"
grep -q "shard index $victim = array task ID $victim;" "slurm-$merge_jid.out" || { echo "slurm-ci: merge did not name the missing shard"; cat "slurm-$merge_jid.out"; exit 1; }
grep -q 'ExitCode=2:' <<<"$state" || { echo "slurm-ci: merge did not exit 2"; exit 1; }
test ! -e "$result_dir" || { echo "slurm-ci: a failed merge left $result_dir"; exit 1; }
cat "slurm-$merge_jid.out"
rerun=$(sbatch --parsable --array="$victim" sweep.sbatch)
wait_jobs "$rerun"
test -s "$shards_dir/$(printf 'shard-%04d-of-%04d.json' "$victim" "$n_shards")"
test "$(ls "$shards_dir" | grep -c '^shard-.*\.json$')" = "$n_shards"
eval "$merge_cmd --quiet"
cmp unsharded/sweep.csv "$result_dir/sweep.csv"
echo "slurm-ci: resubmitted element $victim alone; merged sweep.csv is byte-identical again"

# --- a second sweep into the folder of the first: its merge never exits 0 -------------------
# Another sweep (one more k value) into the same -o folder: every element refuses (the folder
# holds the first sweep's complete shards), and its merge job, the README's form for its own
# command line, exits 2 naming a shard of the other sweep; nothing is written.
sed 's/--k-num 480/--k-num 481/' sweep.sbatch > sweep2.sbatch
grep -q -- '--k-num 481' sweep2.sbatch
merge2_cmd="${merge_cmd/--k-num 480/--k-num 481}"
merge2_cmd="${merge2_cmd/--merge $result_dir/--merge second-result}"
jid=$(sbatch --parsable sweep2.sbatch)
merge_jid=$(sbatch --parsable --dependency=afterany:"$jid" --wrap "$merge2_cmd")
wait_jobs "$jid" "$merge_jid"
state=$(scontrol show job "$merge_jid" -o 2>/dev/null | grep -o 'ExitCode=[0-9:]*' | head -1 || true)
grep -q 'ExitCode=2:' <<<"$state" || { echo "slurm-ci: the second sweep's merge did not exit 2 ($state)"; cat "slurm-$merge_jid.out"; exit 1; }
grep -q "belongs to another sweep" "slurm-$merge_jid.out" || { echo "slurm-ci: the other sweep's shards were not named"; cat "slurm-$merge_jid.out"; exit 1; }
test ! -e second-result || { echo "slurm-ci: the refused merge wrote second-result"; exit 1; }
cat "slurm-$merge_jid.out"
echo "slurm-ci: a second sweep's merge job refuses the first sweep's shards (exit 2)"

# --- shards computed two ways: refused unless --allow-mixed ------------------------------------
# Elements 0-14 as written (lines on these CPU nodes), element 15 by the brute force (as a GPU
# node's element would be): the merge job refuses the mix, naming both ways; --allow-mixed merges.
# (--shard-count: two arrays of 15 and 1 elements make one sweep of 16 shards.)
sed "s| -o $shards_dir| -o mixed-shards --shard-count $n_shards|" sweep.sbatch > mixed.sbatch
sed "s| -o $shards_dir| -o mixed-shards --shard-count $n_shards --method brute|" sweep.sbatch > brute.sbatch
mixed_cmd="${merge_cmd/-o $shards_dir/-o mixed-shards}"
mixed_cmd="${mixed_cmd/--merge $result_dir/--merge mixed-result}"
jid=$(sbatch --parsable --array=0-14 mixed.sbatch)
jid2=$(sbatch --parsable --array=15 brute.sbatch)
merge_jid=$(sbatch --parsable --dependency=afterany:"$jid":"$jid2" --wrap "$mixed_cmd")
wait_jobs "$jid" "$jid2" "$merge_jid"
test "$(ls mixed-shards | grep -c '^shard-.*\.json$')" = "$n_shards" || { echo "slurm-ci: mixed shards missing: $(ls mixed-shards)"; cat slurm-"$jid2"_*.out; exit 1; }
state=$(scontrol show job "$merge_jid" -o 2>/dev/null | grep -o 'ExitCode=[0-9:]*' | head -1 || true)
grep -q 'ExitCode=2:' <<<"$state" || { echo "slurm-ci: a mixed merge did not exit 2 ($state)"; cat "slurm-$merge_jid.out"; exit 1; }
grep -q "lines .* brute\|brute .* lines" "slurm-$merge_jid.out" || { echo "slurm-ci: the mix was not named"; cat "slurm-$merge_jid.out"; exit 1; }
cat "slurm-$merge_jid.out"
eval "$mixed_cmd --allow-mixed --quiet"
test "$(wc -l < mixed-result/sweep.csv)" = "$(wc -l < unsharded/sweep.csv)"
echo "slurm-ci: shards of two methods refused, merged with --allow-mixed"
cd /; rm -rf "$work"
