#!/usr/bin/env bash
# Nothing robot-specific lives in the code: every fact of an arm comes from its URDF, SRDF
# and robot YAML (deploy/robots). The roles' sources (tests aside) name no robot model but
# the default robot a generated scene uses (kDefaultRobotDescription).
set -euo pipefail
src=${1:?usage: robot_agnostic.sh SOURCE_DIR}
cd "$src"
hits=$(grep -rniE 'panda|franka|ur5e|robotiq' common world allocator agents deploy/src \
  --include='*.cpp' --include='*.h' --include='*.inc' --include='*.txt' |
  grep -v '/test/' |
  grep -v 'kDefaultRobotDescription\[\] = "mrtmp://robots/panda.urdf"' |
  grep -viE 'franka (emika )?arm' || true)
if [[ -n $hits ]]; then
  echo "robot-specific names in the code (they belong in deploy/robots/<robot>.yaml, .srdf or .urdf):"
  echo "$hits"
  exit 1
fi
echo "no robot-specific names in common, world, allocator, agents, deploy/src"
