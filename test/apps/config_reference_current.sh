#!/usr/bin/env bash
# Fails when an option that `fieldslam config --defaults` lists is missing from the README's
# config reference (so a new option cannot land undocumented).
set -eu
fieldslam="$1"; readme="$2"
missing=0
while read -r key _; do
  [ "$key" = "key" ] && continue
  [ -z "$key" ] && continue
  if ! grep -q -- "\`$key\`" "$readme"; then echo "README lacks option \`$key\`"; missing=1; fi
done < <("$fieldslam" config --defaults)
exit "$missing"
