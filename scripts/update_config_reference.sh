#!/usr/bin/env bash
# Regenerates the config reference of docs/CONFIG.md (between the config-reference markers)
# from `fieldslam config --defaults --markdown`. Run after adding or changing an option.
set -euo pipefail
cd "$(dirname "$0")/.."
fieldslam="${FIELDSLAM_BUILD_DIR:-build}/apps/fieldslam"
page=docs/CONFIG.md
table="$(mktemp)"
trap 'rm -f "$table"' EXIT
"$fieldslam" config --defaults --markdown > "$table"
awk -v table="$table" '
  /<!-- config-reference:begin -->/ { print; print ""; while ((getline l < table) > 0) print l; print ""; skip = 1; next }
  /<!-- config-reference:end -->/ { skip = 0 }
  !skip { print }' "$page" > "$page.tmp"
mv "$page.tmp" "$page"
echo "updated $page"
