#!/bin/sh
# Installs Debian's headless-capable Chromium when it is missing (used by
# `cargo xtask report-screenshot`). Needs root or sudo and the Debian package mirror.
set -eu
if command -v chromium >/dev/null 2>&1; then
    exit 0
fi
SUDO=""
if [ "$(id -u)" != "0" ]; then
    SUDO="sudo"
fi
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends chromium
