#!/usr/bin/env bash
# Runs the example commands of README.md and docs/*.md, so that none can go
# stale. CTest: Docs.ExamplesRun.
#
#   tests/docs_examples.sh PATHVIEW_EXE SOURCE_DIR [WORK_DIR]
#
# The rules:
# - Fenced blocks tagged ```sh are run. Blocks tagged otherwise (```console,
#   ```text, ...) are not: they hold what cannot run here, such as setup.sh,
#   installs, sbatch, GNU parallel over other machines, forms that need a fix
#   still to come, and measurements that take minutes or another build.
# - Each line of a sh block is one command; a line ending in \ goes on on the
#   next. Blank lines and lines starting with # are skipped. The commands of
#   a document run in order, each with `bash -e -o pipefail -c`, in one
#   scratch folder per document that links to the project's assets/ and app/
#   (so assets/... and app/... paths work and outputs stay out of the tree).
# - `pathview` is the built executable. A viewer command (`pathview view ...`,
#   `pathview SCENE ...` or `pathview` alone) runs under xvfb-run; unless it
#   gives its own --script, one is added that waits for the scene to load,
#   lets two frames pass and quits.
# - A command that exits non-zero, or runs longer than PATHVIEW_DOCS_TIMEOUT
#   seconds (default 120), fails the test, named by document and line.
# - Without xvfb-run the viewer commands are skipped, and the test exits 77
#   (CTest: skipped) if nothing else failed.
set -uo pipefail

exe=${1:?usage: docs_examples.sh PATHVIEW_EXE SOURCE_DIR [WORK_DIR]}
src=${2:?usage: docs_examples.sh PATHVIEW_EXE SOURCE_DIR [WORK_DIR]}
work=${3:-}
timeout_s=${PATHVIEW_DOCS_TIMEOUT:-120}
exe=$(cd "$(dirname "$exe")" && pwd)/$(basename "$exe")
src=$(cd "$src" && pwd)
[ -x "$exe" ] || { echo "docs_examples: $exe is not an executable" >&2; exit 2; }

if [ -z "$work" ]; then
  work=$(mktemp -d "${TMPDIR:-/tmp}/pathview-docs-XXXXXX")
  trap 'rm -rf "$work"' EXIT
else
  rm -rf "$work" && mkdir -p "$work"
fi
work=$(cd "$work" && pwd)

# `pathview` on the PATH of every command: the viewer under Xvfb with a script.
mkdir -p "$work/bin"
printf 'wait-loaded\nwait-frames 2\nquit\n' >"$work/quit-script.txt"
have_xvfb=0
command -v xvfb-run >/dev/null 2>&1 && have_xvfb=1
cat >"$work/bin/pathview" <<EOF
#!/usr/bin/env bash
exe='$exe'
case "\${1:-}" in
  render|bench|merge|-h|--help|--help-all) exec "\$exe" "\$@" ;;
esac
script=1
for a in "\$@"; do [ "\$a" = --script ] && script=0; done
[ \$script -eq 1 ] && set -- "\$@" --script '$work/quit-script.txt'
if [ $have_xvfb -eq 0 ]; then
  echo "docs_examples: xvfb-run is not installed: viewer command skipped" >&2
  exit 77
fi
# LeakSanitizer off for the viewer alone (tests/gui_util.h says why).
export ASAN_OPTIONS="\${ASAN_OPTIONS:+\$ASAN_OPTIONS:}detect_leaks=0"
exec xvfb-run -a -f "\$PWD/.Xauthority" -s "-screen 0 1280x800x24" "\$exe" "\$@"
EOF
chmod +x "$work/bin/pathview"

docs=("$src/README.md")
for d in "$src"/docs/*.md; do [ -f "$d" ] && docs+=("$d"); done

ran=0 failed=0 skipped=0
failures=()
for doc in "${docs[@]}"; do
  rel=${doc#"$src"/}
  scratch="$work/run/$(echo "$rel" | tr '/.' '__')"
  mkdir -p "$scratch"
  ln -s "$src/assets" "$scratch/assets"
  ln -s "$src/app" "$scratch/app"
  in_sh=0 in_other=0 cmd="" start=0 n=0
  while IFS= read -r line || [ -n "$line" ]; do
    n=$((n + 1))
    if [ $in_sh -eq 0 ] && [ $in_other -eq 0 ]; then
      if [[ $line =~ ^[[:space:]]*\`\`\`sh[[:space:]]*$ ]]; then in_sh=1
      elif [[ $line =~ ^[[:space:]]*\`\`\` ]]; then in_other=1
      fi
      continue
    fi
    if [[ $line =~ ^[[:space:]]*\`\`\`[[:space:]]*$ ]]; then
      in_sh=0 in_other=0
      continue
    fi
    [ $in_other -eq 1 ] && continue
    if [ -z "$cmd" ]; then
      [[ $line =~ ^[[:space:]]*(#|$) ]] && continue
      start=$n
    fi
    if [[ $line =~ \\$ ]]; then
      cmd+="${line%\\} "
      continue
    fi
    cmd+="$line"
    ran=$((ran + 1))
    log="$work/run/$(echo "$rel" | tr '/.' '__')-$start.log"
    (cd "$scratch" && PATH="$work/bin:$PATH" timeout "$timeout_s" bash -e -o pipefail -c "$cmd") >"$log" 2>&1
    status=$?
    if [ $status -eq 77 ] && grep -q 'viewer command skipped' "$log"; then
      skipped=$((skipped + 1))
    elif [ $status -ne 0 ]; then
      failed=$((failed + 1))
      why="exit status $status"
      [ $status -eq 124 ] && why="still running after ${timeout_s} s"
      failures+=("$rel:$start: $why: $cmd")
      echo "FAILED $rel:$start ($why): $cmd" >&2
      sed 's/^/    /' "$log" | tail -n 20 >&2
    fi
    cmd=""
  done <"$doc"
  [ $in_sh -eq 1 ] && { failures+=("$rel: a \`\`\`sh block is not closed"); failed=$((failed + 1)); }
done

echo "docs_examples: $ran commands from ${#docs[@]} documents, $failed failed, $skipped skipped"
if [ $ran -eq 0 ]; then
  echo "docs_examples: no command found in a \`\`\`sh block: nothing was checked" >&2
  exit 1
fi
if [ $failed -gt 0 ]; then
  printf '%s\n' "${failures[@]}" >&2
  exit 1
fi
[ $skipped -gt 0 ] && exit 77
exit 0
