#!/usr/bin/env bash
# Formats every C++ file git tracks as .clang-format says (clang-format 14, Debian's), or with
# --check lists the files that differ and exits 1.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
format=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$format" ]; then
  echo "format.sh: clang-format-14 is missing (tools/setup.sh installs it)" >&2
  exit 2
fi
case ${1:-} in
  --check) mode=(--dry-run --Werror) ;;
  "") mode=(-i) ;;
  *) echo "usage: tools/format.sh [--check]" >&2; exit 2 ;;
esac
cd "$root"
git ls-files -z '*.cpp' '*.hpp' '*.h' | xargs -0 "$format" "${mode[@]}"
