#!/bin/sh
# Runs in the guest, chrooted into the (read-only) host tree; $2 = the writable output share.
# 1. python bridge over socketcan while candump -L records;
# 2. C-only path: gyrokit can-stream sender -> gyrokit can-stream --receive (C receiver);
# 3. load: 8000 frames/s of every type for $GK_LOAD_S s (C sender, C receiver, candump);
# 4. a slow C receiver (small receive buffer, sleeps) whose kernel drops must be reported;
# 5. the same for the python listener (drop counter read with SO_MEMINFO).
ROOT="$1"
OUT="${2:-/tmp}"
PY="$ROOT/.venv/bin/python"
GK="$ROOT/build/bin/gyrokit"
LOAD_S="${GK_LOAD_S:-10}"
export PYTHONDONTWRITEBYTECODE=1 HOME="$OUT" TMPDIR="$OUT"
[ -f "$OUT/load_s" ] && LOAD_S=$(cat "$OUT/load_s")
[ -f "$OUT/load_candump" ] && GK_LOAD_CANDUMP=$(cat "$OUT/load_candump")
# candump records into RAM (tmpfs) with a large socket buffer: writing each line through 9p
# under emulation is slower than the bus; the records are copied to the share at the end.
REC=/run/gk_rec
mount -t tmpfs tmpfs /run 2>/dev/null
mkdir -p "$REC"
CANDUMP="candump -r 16777216 -L"
cd "$OUT"
t0=$(date +%s)

echo "GUEST: [1] python bridge (fm, socketcan vcan0, 2 s paced) + python listener + candump -L"
$CANDUMP vcan0 > "$REC/candump_bridge.log" &
cd_pid=$!
# the python listener in its own process, over socketcan (waits for the bus to be open)
rm -f "$OUT/listen_ready"
timeout 240 "$PY" -m gyrosim listen --interface socketcan --channel vcan0 --idle-timeout 5 \
  --quiet --strict --json "$OUT/listen.json" --ready-file "$OUT/listen_ready" > "$OUT/listen.txt" 2>&1 &
ls_pid=$!
i=0; while [ ! -f "$OUT/listen_ready" ] && [ $i -lt 1200 ]; do sleep 0.1; i=$((i + 1)); done
echo "GUEST: listener ready after $(( $(date +%s) - t0 )) s"
sleep 0.3
timeout 150 "$PY" -m gyrosim stream --model fm --interface socketcan --channel vcan0 \
  --duration 2 --log "$OUT/bridge.log" > "$OUT/stream.txt" 2>&1
echo "GUEST: stream exit $? after $(( $(date +%s) - t0 )) s"
cat "$OUT/stream.txt"
wait $ls_pid; echo "GUEST: listen exit $?"
cat "$OUT/listen.txt"
kill $cd_pid; wait $cd_pid 2>/dev/null

echo "GUEST: [1b] canplayer replays the bridge's own --log file onto vcan0"
$CANDUMP vcan0 > "$REC/candump_replay.log" &
cd_pid=$!
sleep 0.3
timeout 60 canplayer -t -I "$OUT/bridge.log"
echo "GUEST: canplayer exit $?"
sleep 0.5
kill $cd_pid; wait $cd_pid 2>/dev/null

echo "GUEST: [2] C can-stream tfg 1000 Hz 2 s -> C receiver + candump -L"
$CANDUMP vcan0 > "$REC/candump_c.log" &
cd_pid=$!
timeout 30 "$GK" can-stream --channel vcan0 --receive --count 2020 --timeout 5 > "$OUT/c_receive.txt" 2>&1 &
rx_pid=$!
sleep 0.3
timeout 30 "$GK" can-stream --channel vcan0 --model tfg --rate-hz 1000 --duration 2 > "$OUT/c_send.txt" 2>&1
echo "GUEST: can-stream send exit $?"
wait $rx_pid; echo "GUEST: can-stream receive exit $?"
cat "$OUT/c_send.txt" "$OUT/c_receive.txt"
sleep 0.3
kill $cd_pid; wait $cd_pid 2>/dev/null

echo "GUEST: [3] load 8000 frames/s for $LOAD_S s"
n=$((8000 * LOAD_S))
if [ "${GK_LOAD_CANDUMP:-0}" = 1 ]; then
  $CANDUMP vcan0 > "$REC/candump_load.log" &
  cd_pid=$!
else
  cd_pid=""
fi
timeout $((3 * LOAD_S + 30)) "$GK" can-stream --channel vcan0 --receive --count $n --timeout 5 > "$OUT/load_receive.txt" 2>&1 &
rx_pid=$!
sleep 0.3
timeout $((3 * LOAD_S + 30)) "$GK" can-stream --channel vcan0 --model load --rate-hz 8000 --duration "$LOAD_S" > "$OUT/load_send.txt" 2>&1
echo "GUEST: load send exit $?"
wait $rx_pid; echo "GUEST: load receive exit $?"
cat "$OUT/load_send.txt" "$OUT/load_receive.txt"
sleep 0.5
[ -n "$cd_pid" ] && { kill $cd_pid; wait $cd_pid 2>/dev/null; }

echo "GUEST: [4] slow C receiver (4 KiB receive buffer, sleeps 20 ms per read) vs 20000 frames/s for 1 s"
timeout 60 "$GK" can-stream --channel vcan0 --receive --timeout 3 --rcvbuf 4096 --slow-us 20000 \
  > "$OUT/slow_c_receive.txt" 2> "$OUT/slow_c_receive.err" &
rx_pid=$!
sleep 0.3
timeout 60 "$GK" can-stream --channel vcan0 --model load --rate-hz 20000 --duration 1 > "$OUT/slow_send.txt" 2>&1
echo "GUEST: slow send exit $?"
wait $rx_pid; echo "$?" > "$OUT/slow_c_rc.txt"; echo "GUEST: slow C receive exit $(cat "$OUT/slow_c_rc.txt")"
cat "$OUT/slow_send.txt" "$OUT/slow_c_receive.txt" "$OUT/slow_c_receive.err"

echo "GUEST: [5] python listener with a 4 KiB receive buffer vs 20000 frames/s for 1 s"
rm -f "$OUT/slow_listen_ready"
timeout 240 "$PY" -m gyrosim listen --interface socketcan --channel vcan0 --idle-timeout 5 \
  --quiet --rcvbuf 4096 --json "$OUT/slow_listen.json" --ready-file "$OUT/slow_listen_ready" \
  > "$OUT/slow_listen.txt" 2>&1 &
ls_pid=$!
i=0; while [ ! -f "$OUT/slow_listen_ready" ] && [ $i -lt 1200 ]; do sleep 0.1; i=$((i + 1)); done
sleep 0.3
timeout 60 "$GK" can-stream --channel vcan0 --model load --rate-hz 20000 --duration 1 > "$OUT/slow_send_py.txt" 2>&1
echo "GUEST: slow send (python case) exit $?"
wait $ls_pid; echo "GUEST: slow listen exit $?"
cat "$OUT/slow_send_py.txt"; tail -4 "$OUT/slow_listen.txt"

cp "$REC"/*.log "$OUT"/
echo "GUEST: tests took $(( $(date +%s) - t0 )) s"
