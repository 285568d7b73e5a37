#!/usr/bin/env bash
# The one test command: installs what the tests need, then runs every test of the workspace.
# Usage: bash tests/run.sh            (from anywhere; needs network access to PyPI and npm once)
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== installing test dependencies"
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
