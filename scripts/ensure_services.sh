#!/usr/bin/env bash
# Make sure the binaries of the real services the tests start are installed:
#   * Redis      — /usr/bin/redis-server            (Debian package redis-server)
#   * PostgreSQL — /usr/lib/postgresql/<v>/bin/{initdb,pg_ctl,postgres}
#                                                    (Debian package postgresql-15 / postgresql)
#   * Chromium   — /usr/bin/chromium, /usr/bin/chromedriver (Debian packages chromium,
#                  chromium-driver) for the dashboard's browser tests (tests/ui/)
# Installs what is missing with apt-get (non-interactive; `apt-get update` only then).
# Idempotent, and a no-op taking milliseconds when everything is present.
#
# It never starts a server: the tests start their own throw-away servers on free loopback
# ports (tests/infra/). While installing, a temporary policy-rc.d keeps the packages'
# maintainer scripts from starting the Debian system services (unless the machine already
# has a policy-rc.d, which is then left alone).
set -euo pipefail

REDIS_SERVER=/usr/bin/redis-server
CHROMIUM=/usr/bin/chromium
CHROMEDRIVER=/usr/bin/chromedriver

have_postgres() {
    local bin
    for bin in /usr/lib/postgresql/*/bin; do
        if [ -x "$bin/initdb" ] && [ -x "$bin/pg_ctl" ] && [ -x "$bin/postgres" ]; then
            return 0
        fi
    done
    return 1
}

missing=()
[ -x "$REDIS_SERVER" ] || missing+=(redis-server)
have_postgres || missing+=(postgresql)
[ -x "$CHROMIUM" ] || missing+=(chromium)
[ -x "$CHROMEDRIVER" ] || missing+=(chromium-driver)
# psql (package postgresql-client-*) comes with the server package; runuser is util-linux.

if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
    echo "ensure_services: missing ${missing[*]}; run as root (or: sudo apt-get install -y ${missing[*]})" >&2
    exit 1
fi

export DEBIAN_FRONTEND=noninteractive
apt_opts=(-q -o DPkg::Lock::Timeout=300)

echo "ensure_services: installing ${missing[*]}" >&2
apt-get "${apt_opts[@]}" update -qq

packages=()
for name in "${missing[@]}"; do
    if [ "$name" = postgresql ]; then
        # Prefer PostgreSQL 15 (what docker-compose.yml deploys); else the distribution's.
        if apt-cache show postgresql-15 >/dev/null 2>&1; then
            packages+=(postgresql-15)
        else
            packages+=(postgresql)
        fi
    else
        packages+=("$name")
    fi
done

policy=/usr/sbin/policy-rc.d
if [ ! -e "$policy" ]; then
    # Exit code 101 = "action forbidden": invoke-rc.d then starts no service.
    printf '#!/bin/sh\nexit 101\n' >"$policy"
    chmod 755 "$policy"
    trap 'rm -f "$policy"' EXIT
fi

apt-get "${apt_opts[@]}" install -y -qq --no-install-recommends "${packages[@]}"

[ -x "$REDIS_SERVER" ] || { echo "ensure_services: $REDIS_SERVER still missing" >&2; exit 1; }
[ -x "$CHROMIUM" ] || { echo "ensure_services: $CHROMIUM still missing" >&2; exit 1; }
have_postgres || {
    echo "ensure_services: initdb/pg_ctl/postgres still missing in /usr/lib/postgresql/*/bin" >&2
    exit 1
}
