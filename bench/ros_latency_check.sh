#!/bin/sh
# bench/ros_latency_check.sh RAVE_ROS_LATENCY - the ctest bench.ros_latency_runs: the latency
# benchmark runs end to end (its own rosmaster and rave_ros_node, 2 s at 20 Hz) and prints one row
# per rate whose counts add up and whose node time came from the node's diagnostics; and its
# options: --help prints the usage, a bad value is exit 2 naming the option. Its speed is not
# checked here: that is the benchmark's own question (docs/benchmarking.md).
set -eu
bin="$1"
"$bin" --help | grep -q '^usage: rave_ros_latency'
status=0
out=$("$bin" --seconds 0 2>&1) || status=$?
if [ "$status" != 2 ] || ! echo "$out" | grep -q -- "--seconds: expected a number > 0.*found '0'"; then
  echo "--seconds 0: expected exit 2 and an error naming the option, found exit $status: $out"
  exit 1
fi
status=0
out=$("$bin" --warm-up-lead 1 2>&1) || status=$?
if [ "$status" != 2 ] || ! echo "$out" | grep -q -- "--warm-up-lead: expected seconds.*found '1'"; then
  echo "--warm-up-lead 1: expected exit 2 and an error naming the option, found exit $status: $out"
  exit 1
fi
out=$("$bin" --rates 20 --seconds 2)
echo "$out"
[ "$(echo "$out" | sed -n 1p)" = \
  "rate_hz,seconds,detections,sent,received,lost,median_us,p99_us,node_queue_dropped,node_mean_us,node_warm_ups" ]
# A row: 40 sent, some received, lost = sent - received, latencies and the node's time > 0, the
# node's warm-ups counted (none when an estimate takes longer than the lead, as under ASan).
echo "$out" | sed -n 2p | awk -F, '
  $1 == 20 && $2 == 2 && $3 == 300 && $4 == 40 && $5 > 0 && $6 == $4 - $5 &&
  $7 > 0 && $8 >= $7 && $10 > 0 && $11 >= 0 && $11 <= $5 { ok = 1 }
  END { if (!ok) { print "unexpected row"; exit 1 } }'
