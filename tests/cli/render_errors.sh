#!/usr/bin/env bash
# scanvdb render refuses bad input with a clear message on stderr, a non-zero exit and no
# output file.
set -uo pipefail
SCANVDB="$1"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

python3 -c "
import struct
open('$T/vol.raw', 'wb').write(struct.pack('<64f', *[i / 63 for i in range(64)]))"
"$SCANVDB" convert --raw 4,4,4 --type f32 "$T/vol.raw" -o "$T/vol.vdb" >/dev/null || fail "convert"

# expect_fail PATTERN ARGS...: fails, stderr's first line matches PATTERN, no out.png.
expect_fail() {
    local pattern="$1"; shift
    rm -f "$T/out.png"
    if "$SCANVDB" render "$@" 2> "$T/err.txt" >/dev/null; then fail "succeeded: $*"; fi
    [ -s "$T/err.txt" ] || fail "no message: $*"
    head -n 1 "$T/err.txt" | grep -qi -- "$pattern" || fail "message '$(head -n 1 "$T/err.txt")' lacks '$pattern': $*"
    [ "$(grep -c . "$T/err.txt")" -le 2 ] || fail "more than one message: $*"
    [ ! -e "$T/out.png" ] || fail "wrote output: $*"
}

echo "not a vdb" > "$T/bad.vdb"
expect_fail "bad.vdb" "$T/bad.vdb" -o "$T/out.png"
expect_fail "no such file" "$T/missing.vdb" -o "$T/out.png"
# A FIFO nobody writes would block the open for ever: refused at once (the timeout turns a
# hang into a failure here).
mkfifo "$T/fifo.vdb"
for cmd in render info; do
    timeout 20 "$SCANVDB" "$cmd" "$T/fifo.vdb" $([ "$cmd" = render ] && echo -o "$T/out.png") \
        2> "$T/err.txt" >/dev/null
    rc=$?
    [ "$rc" -ne 124 ] || fail "$cmd of a FIFO hangs"
    [ "$rc" -ne 0 ] || fail "$cmd of a FIFO succeeded"
    head -n 1 "$T/err.txt" | grep -q "fifo.vdb: is not a regular file" ||
        fail "$cmd of a FIFO: '$(head -n 1 "$T/err.txt")'"
done
expect_fail "nope" "$T/vol.vdb" -o "$T/out.png" --grid nope
expect_fail "directory" "$T/vol.vdb" -o "$T/no/such/dir/out.png"
expect_fail "format" "$T/vol.vdb" -o "$T/out.xyz"
expect_fail "size" "$T/vol.vdb" -o "$T/out.png" --size 0x5
expect_fail "size" "$T/vol.vdb" -o "$T/out.png" --size 12xabc
expect_fail "size" "$T/vol.vdb" -o "$T/out.png" --size nanxnan
expect_fail "elevation" "$T/vol.vdb" -o "$T/out.png" --elevation 95
expect_fail "fov" "$T/vol.vdb" -o "$T/out.png" --camera persp --fov 180
expect_fail "azimuth" "$T/vol.vdb" -o "$T/out.png" --azimuth nan
expect_fail "zoom" "$T/vol.vdb" -o "$T/out.png" --zoom inf
expect_fail "up" "$T/vol.vdb" -o "$T/out.png" --up 0,1,0
expect_fail "eye" "$T/vol.vdb" -o "$T/out.png" --eye 1,2
expect_fail "mode" "$T/vol.vdb" -o "$T/out.png" --mode bogus
expect_fail "index" "$T/vol.vdb" -o "$T/out.png" --mode slice --index 99
expect_fail "animation" "$T/vol.vdb" -o "$T/out.png" --frames 3 --sweep azimuth 0,90
expect_fail "sweep" "$T/vol.vdb" -o "$T/out.gif" --frames 3 --sweep depth 0,90

# An existing output survives without --force, and is replaced with it.
echo keep > "$T/old.png"
if "$SCANVDB" render "$T/vol.vdb" -o "$T/old.png" 2> "$T/err.txt"; then fail "overwrote"; fi
grep -q "force" "$T/err.txt" || fail "no hint at --force"
[ "$(cat "$T/old.png")" = "keep" ] || fail "existing output changed"
"$SCANVDB" render "$T/vol.vdb" -o "$T/old.png" --force 2>/dev/null || fail "--force"
[ "$(cat "$T/old.png")" != "keep" ] || fail "--force did not replace"
ls -a "$T" | grep -q '\.tmp' && fail "temporary file left behind"
echo "render_errors: ok"
