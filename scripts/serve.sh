#!/usr/bin/env bash
# Builds the dashboard (installing what is missing), then serves the repository root at
# http://127.0.0.1:8080 (PORT overrides the port) with http-server, pinned in package-lock.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build-web.sh
# shellcheck source=scripts/lib-setup.sh
. scripts/lib-setup.sh
setup_node
echo "Impedance Lab: http://127.0.0.1:${PORT:-8080}"
exec npx --no-install http-server . -a 127.0.0.1 -p "${PORT:-8080}" -c-1
