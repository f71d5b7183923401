#!/usr/bin/env bash
# Start a single-node SLURM (munged + slurmctld + slurmd) for tests or a laptop.
#
#   ci/slurm/start.sh [DIR]      DIR: state folder (default: a new /tmp/railsweep-slurm.XXXXXX)
#
# Needs root and Debian's slurm-wlm + munge packages; no systemd. Writes DIR/slurm.conf, keeps
# state, spool, logs and pid files under DIR, waits until the node is idle, and prints
#   SLURM_CONF=DIR/slurm.conf
# as its last line (export it so sbatch/sinfo/dask-jobqueue talk to this controller).
# Stop everything with ci/slurm/stop.sh DIR. Exit status 1 with the log tails on failure.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
DIR="${1:-$(mktemp -d /tmp/railsweep-slurm.XXXXXX)}"
mkdir -p "$DIR/state" "$DIR/spool"
DIR="$(cd "$DIR" && pwd)"
CTLD_PORT="${RAILSWEEP_SLURMCTLD_PORT:-6817}"
SLURMD_PORT="${RAILSWEEP_SLURMD_PORT:-6818}"

fail() {
    echo "ci/slurm/start.sh: $*" >&2
    for log in "$DIR/slurmctld.log" "$DIR/slurmd.log" /var/log/munge/munged.log; do
        [ -f "$log" ] && { echo "--- tail $log" >&2; tail -n 15 "$log" >&2; }
    done
    exit 1
}

for exe in munged munge unmunge slurmctld slurmd sinfo sbatch; do
    command -v "$exe" >/dev/null 2>&1 || fail "'$exe' not found; install: apt-get install -y slurm-wlm munge"
done
[ "$(id -u)" = 0 ] || fail "must run as root (SlurmUser=root, munged as the munge user)"

# --- munge: key in /etc/munge (mode 400, owner munge), daemon as the munge user -------------
if ! (munge -n | unmunge) >/dev/null 2>&1; then
    mkdir -p /etc/munge /run/munge /var/log/munge /var/lib/munge
    if [ ! -s /etc/munge/munge.key ]; then
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
    fi
    chown munge:munge /etc/munge /etc/munge/munge.key /run/munge /var/log/munge /var/lib/munge
    chmod 700 /etc/munge
    chmod 400 /etc/munge/munge.key
    chmod 755 /run/munge
    runuser -u munge -- munged --pid-file=/run/munge/munged.pid \
        || su -s /bin/sh munge -c "munged --pid-file=/run/munge/munged.pid" \
        || fail "munged did not start"
    echo /run/munge/munged.pid > "$DIR/munged.pidfile"   # we started it: stop.sh stops it
    for _ in $(seq 50); do (munge -n | unmunge) >/dev/null 2>&1 && break; sleep 0.1; done
    (munge -n | unmunge) >/dev/null 2>&1 || fail "munge credential round trip failed"
fi

# --- slurm.conf from this machine ------------------------------------------------------------
HOST="$(hostname -s)"
# not plain nproc: it obeys OMP_NUM_THREADS, which Ray and Dask set in test processes
CPUS="$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)"
MEM_TOTAL="$(free -m | awk '/^Mem:/ {print $2}')"
MEM=$(( MEM_TOTAL * 9 / 10 ))  # a little under the total, or slurmd reports "Low RealMemory"
sed -e "s|@DIR@|$DIR|g" -e "s|@HOST@|$HOST|g" -e "s|@CPUS@|$CPUS|g" -e "s|@MEM@|$MEM|g" \
    -e "s|@CTLD_PORT@|$CTLD_PORT|g" -e "s|@SLURMD_PORT@|$SLURMD_PORT|g" \
    "$HERE/slurm.conf.in" > "$DIR/slurm.conf"
export SLURM_CONF="$DIR/slurm.conf"

# --- daemons (directly, no systemd); -i: ignore stale state, -c: clean start -----------------
slurmctld -f "$SLURM_CONF" -i -c >"$DIR/slurmctld.stdout" 2>&1 || fail "slurmctld did not start"
for _ in $(seq 100); do [ -s "$DIR/slurmctld.pid" ] && break; sleep 0.1; done
slurmd -f "$SLURM_CONF" -c >"$DIR/slurmd.stdout" 2>&1 || fail "slurmd did not start"

state=""
for _ in $(seq 60); do
    state="$(sinfo -h -N -o '%t' 2>/dev/null | head -n 1 || true)"
    case "$state" in idle|mix|alloc) break ;; esac
    sleep 0.5
done
case "$state" in
    idle|mix|alloc) ;;
    *) fail "node not idle after 30 s (state: '${state:-no answer}')" ;;
esac
echo "SLURM_CONF=$SLURM_CONF"
