#!/usr/bin/env bash
# Integration test of the cluster scripts on a real single-node Slurm (run by .ci/run, not by
# cargo test). Needs root: installs Slurm and munge from the Debian packages with apt-get,
# starts munged, slurmctld and slurmd (recipe: Debian 12, Slurm 22.05, no systemd), then
#  1. submits a 3-task job array of a small map (cases/cluster/submit.sh: array + dependent
#     merge job) and checks that the merged files equal a single-process run, byte for byte;
#  2. submits a larger map, cancels one task midway (scancel), resubmits that task (the script
#     always passes --resume), merges after it, and checks the same.
# The daemons it started are stopped by PID on any exit (trap); a munged or Slurm that was
# already running is used and left alone.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
started=$(date +%s)
log() { echo "slurm test [$(( $(date +%s) - started )) s]: $*" >&2; }
fail() { log "FAILED: $*"; exit 1; }

[ "$(id -u)" -eq 0 ] || fail "must run as root (installs Slurm with apt-get and runs its daemons)"

# --- install ---------------------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null \
    || ! command -v munged >/dev/null; then
    log "installing slurmctld slurmd slurm-client munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
fi

# --- the binary ------------------------------------------------------------------------------
(cd "$repo" && cargo build --release --quiet --bin maglev-damping)
target=${CARGO_TARGET_DIR:-$repo/target}
export MAGLEV="$target/release/maglev-damping"
[ -x "$MAGLEV" ] || fail "no binary at $MAGLEV"

# --- daemons ---------------------------------------------------------------------------------
work=$(mktemp -d /tmp/maglev-slurm-test.XXXXXX)
pids=()
jobs_submitted=()
cleanup() {
    status=$?
    if [ ${#jobs_submitted[@]} -gt 0 ] && command -v scancel >/dev/null; then
        scancel "${jobs_submitted[@]}" 2>/dev/null || true
        for _ in $(seq 50); do
            [ -z "$(squeue -h 2>/dev/null)" ] && break
            sleep 0.2
        done
    fi
    for ((k = ${#pids[@]} - 1; k >= 0; k--)); do
        kill "${pids[k]}" 2>/dev/null || true
    done
    for pid in "${pids[@]}"; do
        wait "$pid" 2>/dev/null || true
    done
    if [ "$status" -ne 0 ]; then
        for f in "$work"/*.log "$work"/run/*.out; do
            [ -f "$f" ] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }
        done
    fi
    rm -rf "$work"
    log "daemons stopped; exit $status"
}
trap cleanup EXIT

if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    log "munged already running: using it"
else
    [ -f /etc/munge/munge.key ] || setpriv --reuid=munge --regid=munge --init-groups mungekey --create
    install -d -o munge -g munge -m 0755 /run/munge
    setpriv --reuid=munge --regid=munge --init-groups /usr/sbin/munged -F >"$work/munged.log" 2>&1 &
    pids+=($!)
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.1
    done
    munge -n | unmunge >/dev/null || fail "munged does not answer"
fi

export SLURM_CONF="$work/slurm.conf"
mkdir -p "$work/state" "$work/spool" "$work/run"
node=$(slurmd -C 2>/dev/null | head -n 1)
[[ $node == NodeName=* ]] || fail "slurmd -C printed no NodeName line"
cat >"$SLURM_CONF" <<CONF
ClusterName=maglevtest
SlurmctldHost=$(hostname -s)
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
SchedulerParameters=batch_sched_delay=0
MailProg=/bin/true
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
$node
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D >/dev/null 2>&1 &
pids+=($!)
slurmd -D >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 100); do
    [ "$(sinfo -h -o %t 2>/dev/null)" = idle ] && break
    sleep 0.2
done
[ "$(sinfo -h -o %t)" = idle ] || fail "node not idle: $(sinfo -h -o %t)"
log "slurmctld, slurmd up"

# --- helpers ---------------------------------------------------------------------------------
wait_jobs() { # job ids...
    local deadline=$(( $(date +%s) + 600 ))
    while [ -n "$(squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null)" ]; do
        [ "$(date +%s)" -lt "$deadline" ] || fail "jobs $* still queued after 600 s"
        sleep 0.5
    done
}
same_files() { # dir-a dir-b
    for f in map.csv critical.csv map.json zeta-map.svg zeta-cut.svg; do
        cmp -s "$1/$f" "$2/$f" || fail "$2/$f differs from $1/$f"
    done
}
rows() { # journal rows of a run directory
    local f=$1/points.partial.csv
    [ -f "$f" ] && echo $(( $(wc -l <"$f") - 2 )) || echo 0  # two header lines: grid digest, columns
}
cd "$work/run"
cluster="$repo/cases/cluster"

# --- 1. a 3-task array and the dependent merge equal one process ------------------------------
small=(--speeds 0.5,12,20 --vary magnets.pole_pitch_m=1.7:1.9:0.1 --method hill)
RAYON_NUM_THREADS=2 "$MAGLEV" map "${small[@]}" --out "$work/single" 2>/dev/null
out=$(SBATCH_ARGS="--cpus-per-task=1" "$cluster/submit.sh" 3 "$work/cluster" "${small[@]}")
log "$out"
array=$(sed -E 's/^array job ([0-9]+).*/\1/' <<<"$out")
merge=$(sed -E 's/.*merge job ([0-9]+).*/\1/' <<<"$out")
jobs_submitted+=("$array" "$merge")
wait_jobs "$array" "$merge"
[ -f "$work/cluster/merged/map.csv" ] || fail "merge job wrote no map.csv (see $work/run)"
same_files "$work/single" "$work/cluster/merged"
log "3-task array + merge: merged files identical to the single-process run"

# --- 2. a task cancelled midway and resubmitted gives the same merged map -----------------------
# 1801 speeds x 3 pole pitches: 1801 points a shard, ~6 s on one CPU, so that the cancel lands
# midway (at 19 points a shard, ~0.1 s since the Floquet point got cheaper, a shard could finish
# before the journal's first sync was seen and the scancel sent).
large=(--speeds 6:24:0.01 --vary magnets.pole_pitch_m=1.7:1.9:0.1 --method floquet)
per_shard=1801
RAYON_NUM_THREADS=2 "$MAGLEV" map "${large[@]}" --out "$work/single-large" 2>/dev/null
array=$(sbatch --parsable --cpus-per-task=1 --array=1-3 "$cluster/map.sbatch" 3 "$work/killed" "${large[@]}")
array=${array%%;*}
jobs_submitted+=("$array")
deadline=$(( $(date +%s) + 300 ))
while [ "$(rows "$work/killed/shard-2")" -lt 2 ]; do
    [ "$(date +%s)" -lt "$deadline" ] || fail "shard 2 wrote no points in 300 s"
    sleep 0.05
done
scancel "${array}_2"
wait_jobs "$array"
kept=$(rows "$work/killed/shard-2")
[ "$kept" -lt "$per_shard" ] || fail "shard 2 finished ($kept points) before scancel: nothing was interrupted"
log "shard 2 cancelled with $kept of its $per_shard points in its journal"
again=$(sbatch --parsable --cpus-per-task=1 --array=2 "$cluster/map.sbatch" 3 "$work/killed" "${large[@]}")
again=${again%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$again" "$cluster/merge.sbatch" 3 "$work/killed")
merge=${merge%%;*}
jobs_submitted+=("$again" "$merge")
wait_jobs "$again" "$merge"
grep -q "$kept already done" "$work/run/maglev-map-${again}_2.out" || fail "resubmitted shard did not resume"
same_files "$work/single-large" "$work/killed/merged"
log "cancelled + resubmitted shard: merged files identical to the single-process run"
log "PASSED"
