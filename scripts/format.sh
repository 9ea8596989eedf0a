#!/usr/bin/env bash
# Checks every C++ file git tracks against .clang-format (clang-format-14, Debian's clang-format):
#
#   scripts/format.sh          # list the files that differ, exit 1 if any do
#   scripts/format.sh --fix    # rewrite them in place
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -le 1 && ( $# -eq 0 || $1 == --fix ) ]] || { echo "usage: scripts/format.sh [--fix]" >&2; exit 2; }
command -v clang-format >/dev/null || { echo "scripts/format.sh: clang-format is missing (scripts/setup.sh installs it)" >&2; exit 2; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
else  # a source tree without git: the same folders
  mapfile -t files < <(find datasets evaluators harness plugins tests docs -name '*.cpp' -o -name '*.hpp' -o -name '*.h' | sort)
fi
if [[ ${1:-} == --fix ]]; then
  clang-format -i "${files[@]}"
  exit 0
fi
differ=()
for file in "${files[@]}"; do
  clang-format --dry-run -Werror "$file" >/dev/null 2>&1 || differ+=("$file")
done
if [[ ${#differ[@]} -gt 0 ]]; then
  printf '%s\n' "${differ[@]}" >&2
  echo "scripts/format.sh: ${#differ[@]} of ${#files[@]} files differ from .clang-format; scripts/format.sh --fix rewrites them" >&2
  exit 1
fi
echo "scripts/format.sh: ${#files[@]} files match .clang-format"
