#!/usr/bin/env bash
# Makes `import arenite` work for Debian's /usr/bin/python3 from any directory: writes
# arenite.pth (one line, the absolute path of the build's python/ folder, which holds the
# package arenite/ with its extension) into that interpreter's site directory
# (/usr/local/lib/python3.X/dist-packages as root, the user's site directory otherwise, or
# $ARENITE_SITE_DIR). The build stays where it is; rebuilding updates the module in place.
# Usage: scripts/install-python.sh [BUILD/python]   (make build calls it)
set -euo pipefail

dir=${1:-build/release/python}
if [ ! -f "$dir/arenite/__init__.py" ]; then
  echo "install-python: no Python module in $dir (not built); skipped"
  exit 0
fi
dir=$(cd "$dir" && pwd)
py=/usr/bin/python3
site=${ARENITE_SITE_DIR:-}
if [ -n "$site" ]; then
  mkdir -p "$site"
else
  site=$("$py" -c 'import site; print(site.getsitepackages()[0])')
  if ! mkdir -p "$site" 2>/dev/null || [ ! -w "$site" ]; then
    site=$("$py" -m site --user-site)
    mkdir -p "$site"
  fi
fi
if [ "$(cat "$site/arenite.pth" 2>/dev/null)" != "$dir" ]; then
  printf '%s\n' "$dir" > "$site/arenite.pth.tmp"
  mv "$site/arenite.pth.tmp" "$site/arenite.pth"
fi
echo "install-python: $py imports arenite from $dir ($site/arenite.pth)"
