#!/usr/bin/env bash
# Stop the single-node SLURM started by ci/slurm/start.sh DIR (by its pid files).
#
#   ci/slurm/stop.sh DIR [--purge]     --purge: also delete DIR
#
# Stops slurmd, then slurmctld, then munged if start.sh started it. Safe to call twice.
set -uo pipefail

DIR="${1:?usage: ci/slurm/stop.sh DIR [--purge]}"

stop_pidfile() {
    local pidfile="$1" pid
    [ -s "$pidfile" ] || return 0
    pid="$(cat "$pidfile")"
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null
    return 0
}

if [ -f "$DIR/slurm.conf" ] && command -v scancel >/dev/null 2>&1; then
    SLURM_CONF="$DIR/slurm.conf" scancel --quiet --user="$(id -un)" 2>/dev/null || true
fi
stop_pidfile "$DIR/slurmd.pid"
stop_pidfile "$DIR/slurmctld.pid"
if [ -s "$DIR/munged.pidfile" ]; then
    stop_pidfile "$(cat "$DIR/munged.pidfile")"
    rm -f "$DIR/munged.pidfile"
fi
if [ "${2:-}" = "--purge" ]; then
    rm -rf "$DIR"
fi
exit 0
