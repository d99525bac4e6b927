#!/usr/bin/env bash
# Docs test (issue 18): runs the shell blocks of README.md and docs/guide.md as written.
#
# Usage: scripts/check-docs.sh [BUILD_DIR]      BUILD_DIR holds the latnav binary (default: the checkout's build/)
#
# For each document, in order, every fenced code block whose info string starts with `bash` or `sh`
# runs as its own `bash -euo pipefail` script, all of one document's blocks in one fresh scratch
# folder (files carry from block to block, shell variables do not). The scratch folder looks like a
# checkout: it holds copies of examples/, profiles/ and features/, and ../shared/data beside it
# links to the shared data (LATNAV_DATA, else ../shared/data beside this checkout), which is also
# exported as LATNAV_DATA. `latnav` on the PATH runs BUILD_DIR/latnav.
#
# Marker: a block is not run when its info string has the word `skip-test`:
#     ```sh skip-test
# for set-up commands (installing packages, building the project) and runs too long for a test.
#
# Exit 0: every block passed. 1: a block failed; the document, the block's number (counting the
# document's bash/sh blocks from 1), its line and its first line are named, then the failing command
# with its line in the document and the block's output's tail; that document's later blocks do not
# run, and the scratch folder is kept. 2: bad usage (no latnav binary, a document missing).
# 77: no shared data was found: blocks that use ../shared/data or LATNAV_DATA were skipped, the
# others passed (CTest: SKIP_RETURN_CODE 77).
# DOCS_BLOCK_TIMEOUT (seconds, default 300) bounds each block; DOCS_KEEP=1 keeps the scratch folder.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$repo/build}"
if [ ! -x "$build/latnav" ]; then
  echo "check-docs: no latnav binary at $build/latnav (usage: $0 [BUILD_DIR])" >&2
  exit 2
fi
build="$(cd "$build" && pwd)"
docs=(README.md docs/guide.md)
for doc in "${docs[@]}"; do
  [ -f "$repo/$doc" ] || { echo "check-docs: $repo/$doc not found" >&2; exit 2; }
done

data="${LATNAV_DATA:-}"
if [ -z "$data" ] && [ -d "$repo/../shared/data" ]; then data="$repo/../shared/data"; fi
if [ -n "$data" ] && [ -d "$data" ]; then data="$(cd "$data" && pwd)"; else data=""; fi

scratch="$(mktemp -d "${TMPDIR:-/tmp}/latnav-docs.XXXXXX")"
keep="${DOCS_KEEP:-0}"
cleanup() { if [ "$keep" = "1" ]; then echo "check-docs: scratch folder kept: $scratch"; else rm -rf "$scratch"; fi; }
trap cleanup EXIT

mkdir -p "$scratch/bin"
printf '#!/bin/sh\nexec "%s/latnav" "$@"\n' "$build" > "$scratch/bin/latnav"
chmod +x "$scratch/bin/latnav"
export PATH="$scratch/bin:$PATH"
if [ -n "$data" ]; then export LATNAV_DATA="$data"; else unset LATNAV_DATA; fi

# Writes one file per bash/sh block (NNN.sh) into $2 and an index line per block:
# number <TAB> line of the opening fence <TAB> run|skip <TAB> first line.
extract() {
  awk -v out="$2" '
    function trim(s) { sub(/^[ \t]+/, "", s); sub(/[ \t]+$/, "", s); return s }
    !inblock && /^[ \t]*```/ {
      info = $0; sub(/^[ \t]*```+/, "", info); info = trim(info)
      n = split(info, words, /[ \t]+/)
      lang = (n > 0) ? words[1] : ""
      inblock = 1; shell = (lang == "bash" || lang == "sh"); skip = 0
      for (i = 2; i <= n; i++) if (words[i] == "skip-test") skip = 1
      if (shell) { count++; file = sprintf("%s/%03d.sh", out, count); printf "" > file; first = ""; start = NR }
      next
    }
    inblock && /^[ \t]*```[ \t]*$/ {
      if (shell) {
        close(file)
        gsub(/\t/, " ", first)
        printf "%d\t%d\t%s\t%s\n", count, start, (skip ? "skip" : "run"), first > (out "/index")
      }
      inblock = 0; next
    }
    inblock && shell { print > file; if (first == "" && trim($0) != "") first = trim($0) }
    END { if (inblock) { print "unterminated code block" > "/dev/stderr"; exit 1 } }
  ' "$1"
  touch "$2/index"
}

failed=0
skipped_for_data=0
total_start=$SECONDS
for doc in "${docs[@]}"; do
  name="$(echo "$doc" | tr '/.' '__')"
  blocks="$scratch/$name.blocks"
  mkdir -p "$blocks"
  extract "$repo/$doc" "$blocks"
  # The scratch checkout: DIR/checkout is the working folder, DIR/shared/data the data.
  root="$scratch/$name"
  work="$root/checkout"
  mkdir -p "$work" "$root/shared"
  cp -R "$repo/examples" "$repo/profiles" "$repo/features" "$work/"
  if [ -n "$data" ]; then ln -s "$data" "$root/shared/data"; fi
  echo "== $doc (in $work)"
  while IFS=$'\t' read -r number line mode first; do
    label="$doc block $number (line $line): $first"
    if [ "$mode" = "skip" ]; then
      echo "   skip  block $number (line $line, skip-test): $first"
      continue
    fi
    if [ -z "$data" ] && grep -q -e '\.\./shared/data' -e 'LATNAV_DATA' "$blocks/$(printf %03d "$number").sh"; then
      echo "   SKIP  block $number (line $line): needs ../shared/data, which was not found (set LATNAV_DATA)"
      skipped_for_data=1
      continue
    fi
    block="$blocks/$(printf %03d "$number").sh"
    log="${block%.sh}.log"
    # The block as written, after one line that names the failing command and its line in the document.
    # shellcheck disable=SC2016  # $?, LINENO and BASH_COMMAND expand when the trap fires
    { printf 'trap '\''echo "check-docs: exit $? at %s line $((%d + LINENO - 1)): $BASH_COMMAND" >&2'\'' ERR\n' "$doc" "$line"
      cat "$block"; } > "$block.run"
    start=$SECONDS
    rc=0
    (cd "$work" && timeout "${DOCS_BLOCK_TIMEOUT:-300}" bash -euo pipefail "$block.run") < /dev/null > "$log" 2>&1 || rc=$?
    if [ "$rc" -ne 0 ]; then
      echo "   FAIL  $label"
      echo "         exit $rc after $((SECONDS - start)) s$([ "$rc" -eq 124 ] && echo " (timed out)"); last lines of its output:"
      tail -n 30 "$log" | sed 's/^/         | /'
      failed=1
      keep=1
      break
    fi
    echo "   ok    block $number (line $line, $((SECONDS - start)) s): $first"
  done < "$blocks/index"
done

echo "check-docs: $((SECONDS - total_start)) s"
if [ "$failed" -ne 0 ]; then echo "check-docs: FAILED"; exit 1; fi
if [ "$skipped_for_data" -ne 0 ]; then echo "check-docs: passed, but blocks needing ../shared/data were skipped"; exit 77; fi
echo "check-docs: every block passed"
