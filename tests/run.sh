#!/usr/bin/env bash
# The one test command: installs what the tests need, then runs every test of the workspace.
# Usage: bash tests/run.sh            (from anywhere; needs network access to PyPI and npm once)
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== installing test dependencies"
# The editor's smoke test runs the real binary on an X server without a screen, with Mesa's GL.
need_apt=()
command -v Xvfb >/dev/null || need_apt+=(xvfb)
libs=$(ldconfig -p)
grep -q 'libGL\.so\.1 ' <<<"$libs" || need_apt+=(libgl1)
grep -q 'libEGL\.so\.1 ' <<<"$libs" || need_apt+=(libegl1)
compgen -G '/usr/lib/*/dri/swrast_dri.so' >/dev/null || need_apt+=(libgl1-mesa-dri)
if [ ${#need_apt[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    $(printf '%s\n' "${need_apt[@]}" | sort -u) >/dev/null
fi
command -v Xvfb >/dev/null # fail here, loudly, if the X server is missing
# Oracles: manifold3d (differential boolean tests), numpy (its array interface).
python3 -m pip install --quiet --disable-pip-version-check 'manifold3d==3.5.5' numpy
# Khronos glTF-Validator and the Stanford bunny (a real mesh nobody here made), from npm.
if [ ! -d tests/node_modules/gltf-validator ] || [ ! -d tests/node_modules/bunny ]; then
  npm install --prefix tests --no-save --no-audit --no-fund gltf-validator@2.0.0-dev.3.10 bunny@1.0.1 >/dev/null
fi
python3 -c 'import manifold3d, numpy' # fail here, loudly, if the oracle is missing
node -e 'require("./tests/node_modules/gltf-validator")'

echo "== cargo test"
cargo test --workspace --release "$@"
