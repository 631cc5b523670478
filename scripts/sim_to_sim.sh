#!/bin/bash
# scripts/sim_to_sim.sh ROBOT POLICY OUT [RUNS]: RUNS (20) sim-to-sim runs of a policy over a
# robot's own protocol on loopback, each through a hardlock of FR_thigh at 3 s (1 s into the
# walk, after deploy's 2 s start-up ramp) for 12 s: `ftquad simrobot --protocol ROBOT` (the
# simulated robot: the A1 over its UDP bytes, the Go2 over DDS, its model from
# configs/robots/go2.yaml) and `ftquad deploy` against it. ROBOT: unitree-a1 or unitree-go2;
# POLICY: a policy.pt. OUT gets each run's deploy summary, send-loop figures (power guard
# included) and the robot's counters, and their summary: power stops, the peak power's
# distribution, distance. FTQUAD (default build/ftquad) is the binary.
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: scripts/sim_to_sim.sh unitree-a1|unitree-go2 POLICY OUT [RUNS]"
robot=${1:?$usage} policy=${2:?$usage} out=${3:?$usage} runs=${4:-20}
B=${FTQUAD:-build/ftquad}
case $robot in
  unitree-a1) sim_args=() ;;
  unitree-go2) sim_args=(--config configs/robots/go2.yaml) ;;
  *) echo "sim_to_sim: ROBOT must be unitree-a1 or unitree-go2, got '$robot'" >&2; exit 2 ;;
esac
[ -f "$policy" ] || { echo "sim_to_sim: no policy file '$policy'" >&2; exit 2; }
[[ $runs =~ ^[1-9][0-9]*$ ]] || { echo "sim_to_sim: RUNS must be a positive count, got '$runs'" >&2; exit 2; }
unset CYCLONEDDS_URI  # the Go2's DDS on the built-in loopback configuration: lo, no multicast
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$B" export --checkpoint "$policy" --out "$tmp/policy.ts" > /dev/null
for k in $(seq 1 "$runs"); do
  if [ "$robot" = unitree-a1 ]; then
    port=$((20000 + (RANDOM % 20000)))
    where=(--port "$port")
    target=(--robot "unitree-a1://127.0.0.1:$port" --set unitree_a1.local_port=0)
  else
    domain=$((100 + k))  # a domain of its own per run, so no run hears the one before
    where=(--set "unitree_go2.domain=$domain")
    target=(--robot unitree-go2://lo --set "unitree_go2.domain=$domain")
  fi
  "$B" simrobot --protocol "$robot" "${sim_args[@]}" "${where[@]}" --lock FR_thigh@3 > "$tmp/robot_$k.txt" 2>&1 &
  sim=$!
  for _ in $(seq 1 200); do grep -q listening "$tmp/robot_$k.txt" && break; sleep 0.1; done
  grep -q listening "$tmp/robot_$k.txt" || { echo "sim_to_sim: simrobot did not start:" >&2; cat "$tmp/robot_$k.txt" >&2; exit 1; }
  code=0
  "$B" deploy --policy "$tmp/policy.ts" "${target[@]}" --seconds 12 --log "$tmp/deploy_$k.json" > /dev/null 2>&1 || code=$?
  kill -TERM "$sim"; wait "$sim" || true
  [ "$code" = 0 ] || [ "$code" = 4 ] || { echo "sim_to_sim: deploy exited $code in run $k" >&2; exit 1; }
  echo "sim_to_sim: run $k of $runs, exit $code" >&2
done
/usr/bin/python3 - "$tmp" "$runs" "$robot" "$policy" "$out" <<'EOF'
import json, os, statistics, sys
tmp, runs, robot, policy, out = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
link_key = robot.replace("-", "_")
rows = []
for k in range(1, runs + 1):
    log = json.load(open(f"{tmp}/deploy_{k}.json"))
    lines = [l for l in open(f"{tmp}/robot_{k}.txt") if l.startswith("{")]
    link = log[link_key]
    rows.append({"deploy": log["summary"], "link": {key: link[key] for key in link if key != "dry_run"},
                 "robot": json.loads(lines[-1]) if lines else None})
peaks = sorted(r["link"]["peak_power_w"] for r in rows)
travelled = [r["robot"]["travelled_m"] for r in rows if r["robot"]]
def quantile(v, q):
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]
summary = {
    "robot": robot, "policy": policy, "runs": runs, "lock": "FR_thigh@3", "seconds": 12,
    "survived": sum(r["deploy"]["survived"] for r in rows),
    "power_stops": sum(r["deploy"]["safety_reason"] == "power_protection" for r in rows),
    "safety_reasons": sorted({r["deploy"]["safety_reason"] for r in rows if r["deploy"]["safety_reason"]}),
    "deadline_misses": sum(r["deploy"]["deadline_misses"] for r in rows),
    "power_limit_w": rows[0]["link"]["power_limit_w"],
    "peak_power_w": {"min": peaks[0], "median": statistics.median(peaks), "p90": quantile(peaks, 0.9), "max": peaks[-1]},
    "travelled_m": {"min": min(travelled), "median": statistics.median(travelled), "max": max(travelled)},
}
tmp_out = out + ".tmp"
with open(tmp_out, "w") as f:
    json.dump({"summary": summary, "runs": rows}, f, indent=1)
os.replace(tmp_out, out)
print(json.dumps(summary))
EOF
