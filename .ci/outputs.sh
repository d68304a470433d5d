#!/usr/bin/env bash
# The outputs of the shipped studies and of the single-run commands, made with the tirelab
# binary $1 in the folder $2 (relative paths only), timing removed, and their SHA-256 sums
# printed. .ci/run compares the sums with .ci/outputs.sha256, made by the same script before
# the front ends were moved onto the application layer: the CLI computes and writes the same
# bytes. After a deliberate change of a result, regenerate the sums:
#     bash .ci/outputs.sh target/release/tirelab /tmp/outputs > .ci/outputs.sha256
set -euo pipefail
bin="$(realpath "$1")"
out="$(realpath -m "$2")"
repo="$(cd "$(dirname "$0")/.." && pwd)"
rm -rf "$out"
mkdir -p "$out"
ln -s "$repo/studies" "$out/studies"
cd "$out"
# Timing, thread counts, wall times and the build's git revision are not results (nor a journal
# line's checksum, which covers its timing).
untime() {
    sed -E -i -e '/"(wall_time_s|threads)": /d' \
        -e 's/"git_revision": "[^"]*"/"git_revision": ""/; s/\(git [0-9a-f]+\)/(git)/g' \
        -e 's/"(time_s|wall_time_s|threads)": ?[0-9.e+-]+,?//g' \
        -e 's/[0-9.]+ ms wall//g; s/in [0-9.]+ s on [0-9]+ threads//g; s/in [0-9.]+ s//g' \
        -e 's/\| [0-9]+\.[0-9]+ \|$/| (time) |/' "$@"
}
run() { # name, args...
    local name="$1"
    shift
    "$bin" "$@" >"$name.stdout" 2>"$name.stderr" || echo "exit $?" >>"$name.stdout"
    untime "$name.stdout"
}
run sweep-table sweep
run sweep-json sweep --format json --speeds 4:12:2
run sweep-csv sweep --format csv --tire solid --payload-kg 1000
run simulate-json simulate --format json --tire mixed --speed 7 --out simulate-trace.csv
run simulate-table simulate --tire pneumatic --speed 11 --method rk4 --step-ms 0.5
run modes modes --format json --tire solid
run stability stability --format json --payload-kg 1500
run tire-list tire list
run tire-show tire show mixed
run tire-linearise tire linearise solid --payload-kg 800
run vehicle-show vehicle show
run bad-speed simulate --speed 99
for n in chapter5 tire-sets same-static-point same-tangent-stiffness softening-vs-hardening \
    envelope pareto robust; do
    run "study-$n" study "studies/$n.toml" --quiet --out "study-$n"
    find "study-$n" -type f \( -name '*.json' -o -name '*.md' -o -name '*.jsonl' \) -print0 |
        xargs -0 sed -E -i -e 's/"(time_s|wall_time_s|threads)": ?[0-9.e+-]+,?//g' \
            -e 's/"git_revision": "[^"]*"/"git_revision": ""/; s/\(git [0-9a-f]+\)/(git)/g' \
            -e 's/,"checksum":"[0-9a-f]+"//' \
            -e 's/\| [0-9]+\.[0-9]+ \|$/| (time) |/' \
            -e 's/[0-9.]+ s on [0-9]+ threads//g; s/in [0-9.]+ s//g; s/[0-9.]+ ms wall//g'
done
rm studies
find . -type f -print0 | LC_ALL=C sort -z | xargs -0 sha256sum
