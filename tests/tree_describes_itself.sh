#!/usr/bin/env bash
# The tracked files describe the project as it is, not how it was made: no
# numbered work sessions, rounds or issues, and no path of a developer's
# machine (home folders, root's home, the work area). CTest:
# Tree.DescribesItself. Each hit is printed as FILE:LINE: TEXT.
#
#   tests/tree_describes_itself.sh SOURCE_DIR
#
# Files: `git ls-files` in a git checkout; otherwise every file under
# SOURCE_DIR except build*/ and .git/. Binary files are skipped (grep -I).
set -euo pipefail

src=${1:?usage: tree_describes_itself.sh SOURCE_DIR}
cd "$src"

# Spelled with a bracket in each word, so that this file does not match.
# (?<!--): `--rounds 5` is an option of pathview bench, not a round of work.
words='(?<!--)\b(sessio[n]|roun[d]|issu[e])s? #?[0-9]+'
paths='/(wor[k]|roo[t]|hom[e])/'
pattern="$words|$paths"

# The pattern must find what it is for, or the check would pass by accident
# (a grep without -P, a pattern that no longer matches).
for probe in "after sessio""n 3" "see issu""e #12" "in roun""d 2" "cd /wor""k/main" "/hom""e/me/x"; do
  if ! printf '%s\n' "$probe" | grep -qiP -- "$pattern"; then
    echo "tree_describes_itself: the pattern misses '$probe'" >&2
    exit 2
  fi
done
for probe in "bench --round""s 5" "rounding 3 ways"; do
  if printf '%s\n' "$probe" | grep -qiP -- "$pattern"; then
    echo "tree_describes_itself: the pattern matches '$probe'" >&2
    exit 2
  fi
done

files=$(mktemp)
trap 'rm -f "$files"' EXIT
if [ "$(git rev-parse --show-toplevel 2>/dev/null)" = "$(pwd -P)" ]; then
  git ls-files -z >"$files"
else
  find . \( -path './build*' -o -path ./.git \) -prune -o -type f -print0 | sed -z 's|^\./||' >"$files"
fi
count=$(tr -cd '\0' <"$files" | wc -c)
if [ "$count" -lt 10 ] || ! tr '\0' '\n' <"$files" | grep -qx README.md; then
  echo "tree_describes_itself: found $count files in $src and no README.md: not the source tree?" >&2
  exit 2
fi

set +e
hits=$(xargs -0 grep -nIiP --no-messages -- "$pattern" <"$files")
status=$?
set -e
# xargs: 0 when every grep found a hit, 123 when one found none (or failed:
# the probes above show the pattern works); anything else is xargs failing.
if [ -n "$hits" ]; then
  echo "$hits"
  echo "tree_describes_itself: $(echo "$hits" | wc -l) lines speak of how the project was made or of a developer's machine" >&2
  echo "(say what is, in the present tense; use relative paths)" >&2
  exit 1
fi
if [ $status -ne 0 ] && [ $status -ne 123 ]; then
  echo "tree_describes_itself: grep failed (status $status)" >&2
  exit 2
fi
echo "tree_describes_itself: $count files, no hit"
