#!/usr/bin/env bash
# Checks that every C++ file of the project is formatted as .clang-format says (clang-format-14, Debian's
# package of that name). Usage: tests/check_format.sh [SOURCE_DIR]. Exit 0: all formatted; 1: the files
# that are not are listed, with the command that formats them; 2: clang-format-14 is missing.
set -euo pipefail
cd "${1:-$(dirname "$0")/..}"

if ! command -v clang-format-14 >/dev/null; then
  echo "check_format: clang-format-14 not found (Debian package clang-format-14; tools/setup.sh installs it)" >&2
  exit 2
fi

folders=()
for folder in lib sim apps runtime tests bench fuzz examples; do
  [ -d "$folder" ] && folders+=("$folder")
done
mapfile -t files < <(find "${folders[@]}" -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) | sort)

unformatted=()
for file in "${files[@]}"; do
  clang-format-14 --style=file --dry-run --Werror "$file" >/dev/null 2>&1 || unformatted+=("$file")
done
if [ ${#unformatted[@]} -gt 0 ]; then
  echo "check_format: ${#unformatted[@]} of ${#files[@]} files are not formatted as .clang-format says:" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  echo "format them with: clang-format-14 -i ${unformatted[*]}" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted"
