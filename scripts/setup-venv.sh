#!/usr/bin/env bash
# Creates .venv with the pinned fmpy (scripts/requirements.txt), from PyPI.
# Idempotent: an up-to-date venv is left alone.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="$root/.venv"
stamp="$venv/.requirements"
if [ -x "$venv/bin/python" ] && cmp -s "$root/scripts/requirements.txt" "$stamp"; then
  exit 0
fi
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$root/scripts/requirements.txt"
cp "$root/scripts/requirements.txt" "$stamp"
echo "venv ready: $venv ($("$venv/bin/python" -c 'import fmpy; print("fmpy", fmpy.__version__)'))"
