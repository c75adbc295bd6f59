#!/usr/bin/env bash
# The Python environment of the feeder comparison: a venv at bench_out/venv (gitignored) from
# Debian's python3 (3.11), with PyBullet and MuJoCo from PyPI. All four have cp311 manylinux
# (or pure-Python) wheels: nothing compiles, about 15 s with a warm network.
#
#   test/bench/feeder/setup_venv.sh            # then:
#   bench_out/venv/bin/python test/bench/feeder/compare.py
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
VENV="${FEEDER_VENV:-$ROOT/bench_out/venv}"   # FEEDER_VENV overrides, e.g. for a trial
PY=/usr/bin/python3

# Pinned: the versions the README's numbers were measured with.
PACKAGES=(
  "pybullet==3.2.7"       # Bullet 3.2x; wheel pybullet-3.2.7-cp311-cp311-manylinux_2_17_x86_64
  "mujoco==4.0.1"         # pulls mujoco-core / mujoco-studio 4.0.1 (binary wheels)
  "numpy==2.4.6"
  "matplotlib==3.11.2"
)

if ! "$PY" -c "import venv, ensurepip" 2>/dev/null; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv
  else
    echo "python3-venv is missing: sudo apt-get install python3-venv" >&2
    exit 1
  fi
fi

if [ ! -x "$VENV/bin/python" ]; then
  mkdir -p "$(dirname "$VENV")"
  "$PY" -m venv "$VENV"
fi
"$VENV/bin/pip" install -q --upgrade pip
# Wheels only: if one were missing for this Python, fail here rather than build from source.
"$VENV/bin/pip" install -q --only-binary=:all: "${PACKAGES[@]}"
"$VENV/bin/python" - <<'EOF'
import matplotlib, mujoco, numpy, pybullet
print("venv ready: pybullet (API %s), mujoco %s, numpy %s, matplotlib %s"
      % (pybullet.getAPIVersion(), mujoco.__version__, numpy.__version__, matplotlib.__version__))
EOF
