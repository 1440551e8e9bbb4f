#!/bin/sh
# Runs a command in a private network namespace whose only interface is lo, brought up.
# Nothing the command sends can leave this host. Root uses `unshare --net`; other users
# get a user namespace as well (needs unprivileged user namespaces).
#   deploy/run-isolated.sh COMMAND [ARGS...]
set -e
if [ "$#" -eq 0 ]; then
  echo "usage: $0 COMMAND [ARGS...]" >&2
  exit 2
fi
user_ns=""
[ "$(id -u)" -eq 0 ] || user_ns="--map-root-user"
# The inner shell brings lo up, then becomes the command.
exec unshare --net $user_ns -- sh -c 'ip link set lo up && exec "$@"' sh "$@"
