# Sourced by the CLI tests (set $exe first): a scratch folder $tmp (removed on exit) with an
# empty $tmp/out, a failure flag $fail, and two checks:
#   check NAME COMMAND...          passes when COMMAND exits 0 (its output shown on failure);
#   expect_error NAME NEEDLE -- ARGS...
#                                  passes when `$exe ARGS...` exits non-zero with exactly one
#                                  stderr line holding NEEDLE and leaves $tmp/out empty.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {
  local name=$1; shift
  if "$@" >"$tmp/check.log" 2>&1; then echo "ok: $name"; else echo "FAIL: $name"; cat "$tmp/check.log"; fail=1; fi
}
expect_error() {
  local name=$1 needle=$2; shift 3
  "$exe" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$? lines
  lines=$(wc -l <"$tmp/stderr")
  if [ $rc -ne 0 ] && [ "$lines" -eq 1 ] && grep -qF -- "$needle" "$tmp/stderr" && [ -z "$(ls -A "$tmp/out")" ]; then
    echo "ok: $name"
  else
    echo "FAIL: $name (rc=$rc, $lines stderr lines)"; cat "$tmp/stderr"; ls -A "$tmp/out"; fail=1
  fi
}
mkdir -p "$tmp/out"
