#!/usr/bin/env bash
# Every `lucerna render ...` command that docs/tour.md gives runs and writes its image: the
# tour cannot name a flag, view, scene or example that does not exist. Each runs at 64×36 (the
# size appended after the document's options), its -o path (or the default) put in OUT.
# Usage: docs_commands_test.sh LUCERNA SOURCE_DIR OUT
set -euo pipefail
lucerna=$1 source=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
cd "$source"
mapfile -t commands < <(grep -o '`lucerna render[^`]*`' docs/tour.md | tr -d '`' | sort -u)
if (( ${#commands[@]} < 30 )); then
  echo "docs_commands_test: found only ${#commands[@]} render commands in docs/tour.md" >&2
  exit 1
fi
failed=0
for i in "${!commands[@]}"; do
  read -r -a words <<<"${commands[$i]}"
  args=()
  [[ " ${words[*]} " == *" -o "* ]] || args+=(-o "$out/$i-render.png")  # not the cwd's
  for ((w = 2; w < ${#words[@]}; ++w)); do
    if [[ ${words[$w]} == -o ]]; then
      args+=(-o "$out/$i-${words[$((w + 1))]}")
      ((++w))
    else
      args+=("${words[$w]}")
    fi
  done
  if ! "$lucerna" render "${args[@]}" --size 64x36 >"$out/$i.log" 2>&1; then
    echo "FAILED: ${commands[$i]}" >&2
    cat "$out/$i.log" >&2
    failed=1
  elif [[ $(find "$out" -name "$i-*" -size +0 | wc -l) -ne 1 ]]; then
    echo "FAILED (no image): ${commands[$i]}" >&2
    failed=1
  fi
done
echo "docs_commands_test: ${#commands[@]} commands from docs/tour.md"
exit $failed
