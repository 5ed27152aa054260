#!/usr/bin/env bash
# CPU use of the console at x1 and x100 warp, and its resident memory after a whole
# flight at x1000, measured on a real terminal (tmux). Needs tmux and a release build:
#   cargo build --release && bash benches/console_load.sh
set -euo pipefail
BIN="$(cd "$(dirname "$0")/.." && pwd)/target/release/descent"
DIR="$(mktemp -d)"
SESSION="descent-load-$$"
trap 'tmux kill-session -t "$SESSION" 2>/dev/null || true; rm -rf "$DIR"' EXIT
ticks_per_s=$(getconf CLK_TCK)

start_console() {
    tmux kill-session -t "$SESSION" 2>/dev/null || true
    tmux new-session -d -s "$SESSION" -x 160 -y 48 -c "$DIR" "$BIN run bakry2022 --no-record; sleep 600"
    for _ in $(seq 50); do
        PID=$(pgrep -x descent -n || true)
        [ -n "$PID" ] && return
        sleep 0.1
    done
    echo "console did not start" >&2; exit 1
}

cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

# CPU % over `seconds` of wall time.
measure_cpu() {
    local seconds=$1 before after
    before=$(cpu_ticks "$PID")
    sleep "$seconds"
    after=$(cpu_ticks "$PID")
    echo "scale=1; 100 * ($after - $before) / ($ticks_per_s * $seconds)" | bc
}

start_console
sleep 2
echo "x1:    $(measure_cpu 10) % of one core (10 s)"
tmux send-keys -t "$SESSION" + + + + + + # x1 -> x100
sleep 1
echo "x100:  $(measure_cpu 5) % of one core (5 s)"
tmux send-keys -t "$SESSION" + + + # -> x1000
for _ in $(seq 100); do
    tmux capture-pane -p -t "$SESSION" | grep -q DEPLOYED && break
    sleep 0.2
done
tmux capture-pane -p -t "$SESSION" | head -1
echo "after a whole flight at x1000: $(grep -E 'VmRSS' /proc/$PID/status | tr -s ' '), peak $(grep -E 'VmHWM' /proc/$PID/status | tr -s ' ' | cut -d' ' -f2-)"
echo "idle after deploy: $(measure_cpu 5) % of one core (5 s)"
