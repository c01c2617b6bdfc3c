#!/usr/bin/env bash
# Fails when docs/CONFIG.md's generated block differs from `fieldslam config --defaults
# --markdown` (an option added, renamed or re-documented without regenerating the page).
# Regenerate with scripts/update_config_reference.sh.
set -eu
fieldslam="$1"; page="$2"
expected="$(mktemp)"; actual="$(mktemp)"
trap 'rm -f "$expected" "$actual"' EXIT
"$fieldslam" config --defaults --markdown > "$expected"
sed -n '/<!-- config-reference:begin -->/,/<!-- config-reference:end -->/p' "$page" \
  | sed '1d;$d' > "$actual"
if [ ! -s "$actual" ]; then echo "$page: no config-reference block"; exit 1; fi
if ! diff -u <(sed '/^$/d' "$actual") <(sed '/^$/d' "$expected"); then
  echo "$page is stale: run scripts/update_config_reference.sh"
  exit 1
fi
# Every option by name too, so a hand-edited table cannot pass by accident.
missing=0
while read -r key _; do
  [ "$key" = "key" ] && continue
  [ -z "$key" ] && continue
  if ! grep -qF -- "\`$key\`" "$page"; then echo "$page lacks option \`$key\`"; missing=1; fi
done < <("$fieldslam" config --defaults)
exit "$missing"
