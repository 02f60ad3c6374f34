#!/usr/bin/env bash
# Regenerate the pictures in docs/img and the example figures quoted in
# README.md from what the commands print today. Run it after changing the
# model, the simulator or the pictures; `cargo test -p cognav --test readme`
# fails until it has been run.
#
#   docs/regenerate.sh            # builds cognav (release) first
#   COGNAV=path/to/cognav docs/regenerate.sh
set -euo pipefail
cd "$(dirname "$0")/.."

if [ -z "${COGNAV:-}" ]; then
  cargo build --release -p cognav
  COGNAV="${CARGO_TARGET_DIR:-target}/release/cognav"
fi

# The four environments.
for env in maze1-edge maze1-center maze2-edge maze2-center; do
  "$COGNAV" maze render "$env" --svg "docs/img/$env.svg"
done

# The learning example: README's command, its picture and its figures.
example=(navigate --maze maze2-center --strategy gaussian --seed 2)
table=$("$COGNAV" "${example[@]}" --svg docs/img/gaussian-maze2-center-first-last.svg)
first_pao=$(printf '%s\n' "$table" | awk '$1 == "1" { print $5 }')
last_run=$(printf '%s\n' "$table" | awk '$1 ~ /^[0-9]+$/ { n = $1; p = $5 } END { print n }')
last_pao=$(printf '%s\n' "$table" | awk '$1 ~ /^[0-9]+$/ { n = $1; p = $5 } END { print p }')
sed -i -E \
  -e "s/first run \(red, PAO [-0-9.]+\)/first run (red, PAO $first_pao)/" \
  -e "s/by run [0-9]+ \(blue, PAO [-0-9.]+\)/by run $last_run (blue, PAO $last_pao)/" \
  README.md
echo "README: first run PAO $first_pao, last run $last_run PAO $last_pao; pictures in docs/img"
