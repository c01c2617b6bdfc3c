#!/usr/bin/env bash
# run_help.sh FIELDSLAM SOURCE_DIR: `fieldslam run --help` names every exit code of
# apps/console.hpp and every frontend and mapper the registries hold (their folders'
# Module()s registered in frontends/builtin_frontends.cpp and mappers/mapper_registry.cpp).
set -u
bin="$1"; src="$2"
help="$("$bin" run --help 2>&1)" || { printf '%s\n' "$help"; exit 1; }
fail() { printf 'run_help: %s\n%s\n' "$1" "$help"; exit 1; }
codes_line=$(printf '%s\n' "$help" | grep '^Exit codes:') || fail "no 'Exit codes:' line"
codes=$(sed -n 's/^ *kExit[A-Za-z]* = \([0-9]*\),.*/\1/p' "$src/apps/console.hpp")
[ -n "$codes" ] || fail "no exit codes found in apps/console.hpp"
for c in $codes; do
  printf '%s' "$codes_line" | grep -Eq "[:,] $c [a-z]" || fail "exit code $c is not in the help"
done
names=$(sed -n 's/^ *r\.Register(\([a-z_]*\)::Module());/\1/p' \
  "$src/frontends/builtin_frontends.cpp" "$src/mappers/mapper_registry.cpp")
[ "$(printf '%s\n' "$names" | wc -l)" -ge 8 ] || fail "found only: $names"
for n in $names; do
  printf '%s\n' "$help" | grep -Eq "^  $n: " || fail "'$n' is not in the help"
done
echo "run --help names every exit code, frontend and mapper"
