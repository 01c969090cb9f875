#!/usr/bin/env bash
# The test command: pytest over tests/ and every package's test/, the files side by side in
# PUSH_TEST_WORKERS pytest-xdist workers (default 4: on 2 cores the ROS tests' waits leave room
# for twice as many workers as cores, now that a graph at rest costs little (bench_idle_graph);
# `-n 0` among the arguments runs them in this process), each file's
# tests in one worker (conftest.py's groups); the 20 slowest are listed. No test collected is a
# failure, and so is any process a test left running (found by a marker in its environment,
# which the workers and their children inherit).
set -uo pipefail
# Bytecode is cached (__pycache__, git-ignored) even where the environment turns that off: else
# every worker and every node process compiles the sources (and pytest rewrites the tests) again.
unset PYTHONDONTWRITEBYTECODE
marker="push-tests-$$-$RANDOM"
export PUSH_TEST_RUN=$marker
python -m pytest -n "${PUSH_TEST_WORKERS:-4}" --dist loadgroup --no-loadscope-reorder --durations=20 "$@"
code=$?
if [ "$code" -eq 5 ]; then
  echo "run_tests: pytest collected no tests: treating that as a failure" >&2
  code=1
fi
sleep 1
left=()
for proc in /proc/[0-9]*; do            # the list is taken before any grep below starts
  pid=${proc#/proc/}
  [ "$pid" = "$$" ] && continue
  grep -qa "PUSH_TEST_RUN=$marker" "$proc/environ" 2>/dev/null && left+=("$pid")
done
if [ "${#left[@]}" -gt 0 ]; then
  echo "run_tests: tests left ${#left[@]} processes behind:" >&2
  for pid in "${left[@]}"; do ps -o pid=,args= -p "$pid" >&2 || true; kill -9 "$pid" 2>/dev/null || true; done
  [ "$code" -eq 0 ] && code=1
fi
exit "$code"
