#!/usr/bin/env bash
# setup.sh - what the browser test needs, installed if missing (idempotent):
# Debian's Chromium (browser downloads do not work here; as root, from the distribution's
# packages) and the pinned npm packages of package-lock.json (playwright-core drives Chromium).
set -euo pipefail
cd "$(dirname "$0")"
if [[ ! -x /usr/bin/chromium ]]; then
  [[ $(id -u) -eq 0 ]] || { echo "setup.sh: install Chromium first: sudo apt-get install chromium" >&2; exit 1; }
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq chromium >/dev/null
fi
if [[ ! -d node_modules/playwright-core || ! -d node_modules/pngjs ]]; then
  npm ci --silent --no-audit --no-fund
fi
