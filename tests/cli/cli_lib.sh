# Shared by the tests/cli/*.sh scripts: run a command, check its exit code and
# that its stderr/stdout contains every expected fragment. Prints one line per
# check and a closing "N passed, M failed" line; exits non-zero on failure.
passed=0
failed=0

# expect CODE "description" "fragment1|fragment2|..." -- command...
expect() {
  local code=$1 what=$2 fragments=$3
  shift 4
  local output rc
  output=$("$@" 2>&1) && rc=0 || rc=$?
  local ok=1
  if [[ $rc -ne $code ]]; then ok=0; fi
  local IFS='|'
  for f in $fragments; do
    [[ -z "$f" ]] && continue
    if [[ "$output" != *"$f"* ]]; then ok=0; fi
  done
  if [[ $ok -eq 1 ]]; then
    passed=$((passed + 1))
    echo "ok   $what (exit $rc)"
  else
    failed=$((failed + 1))
    echo "FAIL $what: exit $rc (want $code), expected fragments: $fragments"
    echo "---- output:"
    echo "$output" | head -20
    echo "----"
  fi
}

finish() {
  echo "$passed passed, $failed failed"
  [[ $failed -eq 0 ]]
}
