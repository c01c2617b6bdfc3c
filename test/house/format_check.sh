#!/usr/bin/env bash
# Fails when a C++ file of the project differs from what clang-format (the root .clang-format)
# makes of it; prints the files and the command that formats them.
set -eu
root="$1"
cd "$root"
if ! command -v clang-format > /dev/null; then
  echo "clang-format is not installed (scripts/install_deps.sh installs it)"; exit 1
fi
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard -- '*.cpp' '*.hpp' \
                       | while read -r f; do [ -f "$f" ] && echo "$f"; done)
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.hpp' \) \
                       -print | sed 's#^\./##')
fi
# One clang-format for all files; its messages name file:line of each difference.
if ! out="$(clang-format --dry-run --Werror "${files[@]}" 2>&1)"; then
  echo "$out" | grep -o '^[^:]*:[0-9]*:[0-9]*: error' | cut -d: -f1 | sort -u \
    | sed 's/^/not clang-formatted: /'
  echo "format them with: clang-format -i FILE..."
  exit 1
fi
echo "${#files[@]} files formatted"
