# Shared by the tests/cli/*.sh scripts (and tests/pipeline/pipeline_cli.sh):
# take the arguments the .cmake wrapper passes and start in a fresh scratch
# directory; run a command, check its exit code and that its stderr/stdout
# contains every expected fragment. Prints one line per check and a closing
# "N passed, M failed" line; exits non-zero on failure.
# A script starts with
#   source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.sh"
#   cli_setup tool scratch src -- "$@"
passed=0
failed=0

# cli_setup NAME... -- "$@": the script's arguments into the variables NAME...
# in order (a NAME ending in '?' is optional: empty when not given); then
# $scratch (one of the NAMEs) is made afresh and empty and becomes the working
# directory, so no run sees the files of an earlier one. A missing argument is
# a usage error (exit 2) that names the script and its arguments.
cli_setup() {
  local _cli_names=() _cli_name
  while [[ $# -gt 0 && $1 != -- ]]; do _cli_names+=("$1"); shift; done
  shift  # the --
  for _cli_name in "${_cli_names[@]}"; do
    if [[ $_cli_name == *'?' ]]; then
      printf -v "${_cli_name%'?'}" '%s' "${1:-}"
      [[ $# -gt 0 ]] && shift
    elif [[ $# -gt 0 ]]; then
      printf -v "$_cli_name" '%s' "$1"
      shift
    else
      echo "usage: $(basename "$0") ${_cli_names[*]}: missing $_cli_name" >&2
      exit 2
    fi
  done
  rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch" || exit 2
}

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
