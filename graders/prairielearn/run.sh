#!/usr/bin/env bash
# PrairieLearn's external grader runs this (info.json: "externalGradingOptions": {"image": …,
# "entrypoint": "/grade/tests/run.sh"}). virtwork reads tests/problem.json (and
# tests/exercise.json, tests/secret if present) and data/data.json (submitted_answers, params),
# and always writes results/results.json, creating results/. The root is /grade;
# VIRTWORK_GRADE_ROOT moves it, VIRTWORK_BIN names the binary.
set -u
ROOT="${VIRTWORK_GRADE_ROOT:-/grade}"
BIN="${VIRTWORK_BIN:-virtwork}"
if ! command -v "$BIN" >/dev/null 2>&1 && [ -x "$ROOT/tests/bin/virtwork" ]; then
  BIN="$ROOT/tests/bin/virtwork"
fi
if "$BIN" grade prairielearn --root "$ROOT"; then
  exit 0
fi
mkdir -p "$ROOT/results"
printf '%s\n' '{"succeeded": false, "message": "The grader could not run virtwork: tell the instructor."}' \
  > "$ROOT/results/results.json"
# PrairieLearn reads results.json only when the grader exits 0
exit 0
