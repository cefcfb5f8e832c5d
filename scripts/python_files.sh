#!/usr/bin/env bash
# Every Python file of the workspace: *.py plus the extension-less node scripts in nodes/.
cd "$(dirname "${BASH_SOURCE[0]}")/.." || exit 1
{
  git ls-files --cached --others --exclude-standard -- '*.py'
  for f in $(git ls-files --cached --others --exclude-standard -- 'src/*/nodes/*' 'src/*/scripts/*'); do
    [ -f "$f" ] && head -n1 "$f" | grep -q python && echo "$f"
  done
} | sort -u
