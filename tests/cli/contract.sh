# Sourced by the command-line contract tests (tests/cli/cli_test.sh, tests/ros/bag_cli_test.sh),
# with `relief` set to the command: a scratch folder, counters, and the two checks.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0 passed=0
check() {  # name, then a condition that must hold
  local name=$1; shift
  if "$@"; then passed=$((passed + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
# expect_error NAME TEXT ARGS...: exits non-zero and stderr names TEXT, in one message
expect_error() {
  local name=$1 text=$2; shift 2
  if "$relief" "$@" > "$work/out" 2> "$work/err"; then
    echo "FAIL: $name: exit status 0"; failures=$((failures + 1)); return
  fi
  if ! grep -qF -- "$text" "$work/err"; then
    echo "FAIL: $name: stderr lacks '$text':"; cat "$work/err"; failures=$((failures + 1)); return
  fi
  if [[ $(wc -l < "$work/err") -gt 3 ]]; then
    echo "FAIL: $name: more than one message:"; cat "$work/err"; failures=$((failures + 1)); return
  fi
  passed=$((passed + 1))
}
