# Sourced by the script tests run as `TEST.sh SOURCE_DIR BUILD_DIR`: strict mode, SRC and BUILD as
# absolute paths, a WORK folder removed on exit, and fail MESSAGE.
set -euo pipefail
SRC=$(cd "$1" && pwd)
BUILD=$(cd "$2" && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
