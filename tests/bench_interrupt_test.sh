#!/usr/bin/env bash
# `lucerna bench pipelines --out DIR` interrupted: the results measured before SIGINT are in
# DIR/pipelines.csv and .json, well formed, and no temporary file is left.
# Usage: bench_interrupt_test.sh LUCERNA SCRATCH_DIR
set -euo pipefail
lucerna=$1
out=$2
rm -rf "$out"
mkdir -p "$out"
fail() {
    echo "FAIL: $*" >&2
    echo "--- stdout" >&2
    cat "$out/stdout.txt" >&2 || true
    echo "--- stderr" >&2
    cat "$out/stderr.txt" >&2 || true
    exit 1
}

# 4 pipelines × 2 ranges × 300 light counts at 64×36: minutes, far longer than the test waits.
lights=$(seq -s, 1 300)
# Job control: the background job gets its own process group and keeps SIGINT's default
# disposition (a non-interactive shell would start it with SIGINT ignored).
set -m
"$lucerna" bench pipelines --size 64x36 --frames 1 --threads 1 --lights "$lights" \
    --out "$out" >"$out/stdout.txt" 2>"$out/stderr.txt" &
pid=$!
set +m

# Wait for the third result (header + 3 rows), up to 120 s.
for _ in $(seq 1200); do
    if [[ -f "$out/pipelines.csv" ]] && (($(wc -l <"$out/pipelines.csv") >= 4)); then break; fi
    kill -0 "$pid" 2>/dev/null || fail "the bench ended before it was interrupted"
    sleep 0.1
done
(($(wc -l <"$out/pipelines.csv") >= 4)) || fail "no results after 120 s"
kill -INT "$pid"
status=0
wait "$pid" || status=$?
((status == 130)) || fail "exit status $status after SIGINT, expected 130"

# The CSV: a header and at least 3 rows, every row with the header's number of fields.
csv=$out/pipelines.csv
rows=$(($(wc -l <"$csv") - 1))
((rows >= 3 && rows < 2400)) || fail "$rows rows"
[[ "$(tail -c 1 "$csv" | od -An -c | tr -d ' ')" == '\n' ]] || fail "the CSV does not end a line"
head -n 1 "$csv" | grep -q '^pipeline,range,lights,threads,frames,median_ms' ||
    fail "header: $(head -n 1 "$csv")"
fields=$(head -n 1 "$csv" | awk -F, '{print NF}')
awk -F, -v n="$fields" 'NR > 1 && (NF != n || $1 != "forward" || $2 != "small" ||
    $3 != NR - 1 || $6 !~ /^[0-9]+\.[0-9]+$/) { bad = 1; print "bad row " NR ": " $0 }
    END { exit bad }' "$csv" || fail "malformed rows"
# The stdout table has at least the rows of the CSV (the CSV is written after each row).
table=$(grep -c '^forward ' "$out/stdout.txt" || true)
((table >= rows)) || fail "$rows CSV rows but $table table rows"
# The JSON: as many results as the CSV.
if command -v python3 >/dev/null; then
    n=$(python3 -c 'import json, sys; print(len(json.load(open(sys.argv[1]))))' "$out/pipelines.json")
    ((n == rows)) || fail "$n JSON results, $rows CSV rows"
fi
for f in pipelines.svg pipelines.png; do [[ -s "$out/$f" ]] || fail "no $f"; done
if ls "$out" | grep -q '\.tmp\.'; then fail "temporary files left: $(ls "$out")"; fi
echo "interrupted after $rows results: CSV, JSON, SVG and PNG well formed"
