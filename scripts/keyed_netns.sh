#!/bin/bash
# An authenticated DCP session across two network namespaces (issue 32, item 4): the thruster bank served
# off loopback (--allow-remote, a key file) in namespace dcp32 at 10.32.0.2, the master in this one, the
# fault proxy between them relaying (--relay-port) through 30 % duplication, 20 % loss, 10 % reordering
# and 50 ms jitter. NRT, 0.5 s of scenarios/thrust_observer_dcp.yaml; the CSV compared with the local run.
# Needs root (ip netns, veth); CI cannot run it. Run from the repository's root: bash scripts/keyed_netns.sh
set -euo pipefail
PY=${PY:-.venv/bin/python}
OUT=${OUT:-/tmp/keyed_netns}
rm -rf "$OUT" && mkdir -p "$OUT"
cleanup() {
    kill "${SLAVE:-}" "${PROXY:-}" 2>/dev/null || true
    ip netns del dcp32 2>/dev/null || true
    ip link del v32a 2>/dev/null || true
}
trap cleanup EXIT
ip netns add dcp32
ip link add v32a type veth peer name v32b
ip link set v32b netns dcp32
ip addr add 10.32.0.1/24 dev v32a && ip link set v32a up
ip netns exec dcp32 ip addr add 10.32.0.2/24 dev v32b
ip netns exec dcp32 ip link set v32b up && ip netns exec dcp32 ip link set lo up
"$PY" -c 'import secrets; print(secrets.token_hex(32))' > "$OUT/key"
ip netns exec dcp32 "$PY" -m cosim serve thrusters --host 10.32.0.2 --port 5555 --allow-remote \
    --key-file "$OUT/key" --dcpx-out "$OUT/thrusters.dcpx" > "$OUT/slave.log" 2>&1 &
SLAVE=$!
"$PY" -m cosim.dcp.proxy --listen 47032 --to 10.32.0.2:5555 --relay-port 47033 --duplicate 0.3 --loss 0.2 \
    --reorder 0.1 --jitter-ms 50 --seed 7 > "$OUT/proxy.log" 2>&1 &
PROXY=$!
for _ in $(seq 100); do [ -s "$OUT/thrusters.dcpx" ] && grep -q relay "$OUT/proxy.log" && break; sleep 0.1; done
shorten() {   # the scenario stopped at 0.5 s, without its events
    sed -e 's/^stop: 20.0/stop: 0.5/' -e '/^  - {at: /d' -e 's/^events:$/events: []/' "$1"
}
shorten scenarios/thrust_observer.yaml > "$OUT/local.yaml"
shorten scenarios/thrust_observer_dcp.yaml | sed -e "s#dcp: ../build/thrusters.dcpx#dcp: $OUT/thrusters.dcpx#" \
    -e "s#port: 5555#port: 47032\n    reply_to: '10.32.0.1:47033'\n    key_file: $OUT/key#" > "$OUT/keyed.yaml"
"$PY" -m cosim run "$OUT/local.yaml" --in-process -o "$OUT/local.csv" --no-progress > "$OUT/local.log"
"$PY" -m cosim run "$OUT/keyed.yaml" --in-process -o "$OUT/keyed.csv" --no-progress | tee "$OUT/keyed.log"
kill -TERM "$PROXY" && wait "$PROXY" || true
PROXY=
tail -1 "$OUT/proxy.log"
grep deregistered "$OUT/slave.log" | tail -1
if cmp -s "$OUT/local.csv" "$OUT/keyed.csv"; then echo "the CSV across namespaces is the local one, byte for byte"
else echo "DIFFERENT from the local run"; exit 1; fi
