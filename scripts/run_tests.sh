#!/usr/bin/env bash
# The test command: pytest over tests/ and every package's test/; no test collected is a failure.
set -uo pipefail
python -m pytest "$@"
code=$?
if [ "$code" -eq 5 ]; then
  echo "run_tests: pytest collected no tests: treating that as a failure" >&2
  exit 1
fi
exit "$code"
