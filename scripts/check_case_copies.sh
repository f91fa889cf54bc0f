#!/usr/bin/env bash
# The reference problems live in cases/ (the Rust tests and benches read them); the web
# demos ship copies in web/demos/ (Vite serves that folder). Fail when a problem file
# that exists in both differs, so the demos always show the tested cases.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
shared=0
differ=()
for f in cases/*.json; do
  name="$(basename "$f")"
  copy="web/demos/$name"
  [ -f "$copy" ] || continue
  shared=$((shared + 1))
  cmp -s "$f" "$copy" || differ+=("$name")
done
if [ "${#differ[@]}" -gt 0 ]; then
  for name in "${differ[@]}"; do
    echo "case copies: cases/$name and web/demos/$name differ:"
    diff <(python3 -m json.tool "cases/$name" 2>/dev/null || cat "cases/$name") \
      <(python3 -m json.tool "web/demos/$name" 2>/dev/null || cat "web/demos/$name") | head -n 10 || true
  done
  echo "case copies: ${#differ[@]} of $shared shared problem files differ; copy cases/ (the tested one) over web/demos/"
  exit 1
fi
echo "case copies: the $shared problem files in both cases/ and web/demos/ are identical"
