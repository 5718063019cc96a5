#!/bin/sh
# Installs Node.js (from Debian if missing) and the ecosystem's official clients from npm
# (package.json) into DEST, next to the scripts that use them. Idempotent.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
dest=$1
if ! command -v npm >/dev/null 2>&1; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm
fi
mkdir -p "$dest"
cp "$here"/package.json "$here"/*.mjs "$dest/"
if [ ! -f "$dest/node_modules/.installed" ] || [ "$here/package.json" -nt "$dest/node_modules/.installed" ]; then
  (cd "$dest" && npm install --no-audit --no-fund --loglevel=error)
  touch "$dest/node_modules/.installed"
fi
