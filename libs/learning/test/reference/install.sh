#!/bin/sh
# Test set-up: installs the independent reference implementations (Debian packages) the
# cross-check tests run against; does nothing when they are there.
set -e
pkgs="python3-pomegranate python3-sklearn python3-scipy"
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
sudo=""
[ "$(id -u)" -ne 0 ] && sudo=sudo
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get install -y -qq --no-install-recommends $missing || {
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends $missing
}
/usr/bin/python3 -c "import pomegranate, sklearn"
