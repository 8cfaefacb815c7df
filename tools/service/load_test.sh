#!/bin/sh
# Load test of `semloc serve` (issue 9): 16 concurrent clients on loopback
# for 10 s mixing POST /query and POST /frames (plus GET /health); prints
# requests/s and p50/p99 latency; exits 1 if any request failed.
# Usage: tools/service/load_test.sh [BUILD_DIR] [CLIENTS] [SECONDS]
set -eu
B=${1:-build/default}
CLIENTS=${2:-16}
SECONDS_=${3:-10}
T=$(mktemp -d)
trap 'kill $PID 2>/dev/null || true; rm -rf "$T"' EXIT
"$B/bin/semloc" kb init --kb "$T/kb.sqlite" >/dev/null
"$B/bin/semloc" kb load --kb "$T/kb.sqlite" ontology/semloc.ttl >/dev/null
head -c 16 /dev/urandom | od -An -tx1 | tr -d ' \n' >"$T/token"
"$B/bin/semloc" serve --kb "$T/kb.sqlite" --map data/maps/mrclam.json --listen 127.0.0.1:0 \
  --token-file "$T/token" --particles 500 2>"$T/err" &
PID=$!
i=0
until grep -q "listening on" "$T/err" 2>/dev/null; do
  i=$((i + 1)); [ $i -gt 200 ] && { cat "$T/err"; exit 1; }; sleep 0.1
done
PORT=$(sed -n 's/.*listening on http:\/\/127.0.0.1:\([0-9]*\).*/\1/p' "$T/err")
"$B/src/service/semloc_service_load" --port "$PORT" --clients "$CLIENTS" --seconds "$SECONDS_" \
  --frames data/logs/mrclam6_robot1_60s.jsonl --token-file "$T/token" --frame-every 4 \
  --query 'triple(C, "rdfs:subClassOf", D)' --query 'triple(X, "rdf:type", C)'
kill -TERM $PID
wait $PID
