#!/usr/bin/env bash
# Builds the dashboard, then serves the repository root at http://127.0.0.1:8080 (no caching).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build-web.sh
if [ ! -x node_modules/.bin/http-server ]; then
    npm ci
fi
echo "Impedance Lab: http://127.0.0.1:8080"
exec npx http-server . -a 127.0.0.1 -p "${PORT:-8080}" -c-1
