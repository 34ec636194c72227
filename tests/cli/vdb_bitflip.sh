#!/usr/bin/env bash
# Bit-flip test: seeded corruptions of the sample .vdb files (the MRI head as a fog volume and
# as a level set, Blosc-compressed and uncompressed) go through `scanvdb info`, `info --quick`
# (the outline read of large files: structure only) and `scanvdb render` under a memory limit and a timeout. Each file is tried twice: as scanvdb
# wrote it (its checksum catches any flip) and with the checksum disabled (the UUID it names
# changed), where the structural checks of the file stand alone, as for files other programs
# wrote. Every run must exit 0 or 1, within the time limit, with at most one stderr line that
# names the file when it fails: a signal, a hang, a bare exception or a multi-line error fails.
#
# Usage: vdb_bitflip.sh SCANVDB MAKE_SAMPLES [N]
#   N corruptions per file, variant and command (default: $BITFLIP_N, else 4 in CI);
#   BITFLIP_KEEP=DIR keeps each corrupted file that fails there.
#   Longer run, as in docs/FUZZING.md:  bash tests/cli/vdb_bitflip.sh build/scanvdb build/make_samples 200
set -uo pipefail
exe=$1
maker=${BITFLIP_MAKER:-$exe} # the scanvdb that writes the samples (to try an older one on them)
n=${3:-${BITFLIP_N:-4}}
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
[ -f "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Limits: address space under a normal build; under AddressSanitizer (which reserves terabytes
# of address space) its own RSS and allocation limits instead.
# A sanitized executable holds AddressSanitizer's entry point, whether the runtime is linked
# in (clang) or a shared library (gcc); grep reads the file itself, so no pipeline can fail.
if grep -q __asan_init "$exe"; then
  export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}hard_rss_limit_mb=3000:max_allocation_size_mb=2000:allocator_may_return_null=1"
  limit_kb=unlimited
  secs=60
else
  limit_kb=$((3 * 1024 * 1024))
  secs=30
fi

"$maker" convert "$den" -o "$tmp/fog.vdb" >/dev/null &&
  "$maker" convert "$den" --compression none -o "$tmp/fog-none.vdb" >/dev/null &&
  "$maker" convert "$den" --levelset 0.3 -o "$tmp/ls.vdb" >/dev/null &&
  "$maker" convert "$den" --levelset 0.3 --compression none -o "$tmp/ls-none.vdb" >/dev/null ||
  { echo "FAIL: cannot make the sample .vdb files"; exit 1; }

# flip FILE OFFSET BIT: xor one bit in place.
flip() {
  local b
  b=$(od -An -tu1 -j "$2" -N1 "$1" | tr -d ' ')
  printf "$(printf '\\%03o' $((b ^ (1 << $3))))" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none
}
# nochecksum SRC DST: DST is SRC with the checksum's recorded UUID changed, so it no longer
# applies (as after another program rewrote the file) and only the structural checks remain.
nochecksum() {
  cp "$1" "$2"
  local at
  at=$(grep -boa scanvdb_checksum "$2" | head -1 | cut -d: -f1)
  [ -n "$at" ] || return 1
  flip "$2" $((at + 16 + 4 + 6 + 4)) 0 # name, type "string", its length, then the value
}

runs=0 rejected=0 accepted=0 signals=0 hangs=0 bad=0
for base in fog fog-none ls ls-none; do
  nochecksum "$tmp/$base.vdb" "$tmp/$base-nock.vdb" || { echo "FAIL: no checksum in $base.vdb"; exit 1; }
  for variant in "$base" "$base-nock"; do
    size=$(stat -c %s "$tmp/$variant.vdb")
    for ((s = 1; s <= n; s++)); do
      RANDOM=$((s * 7919 + ${#variant}))
      f=$tmp/c.vdb
      cp "$tmp/$variant.vdb" "$f"
      # Odd seeds flip inside the first 32 KiB (header, metadata, topology), even ones anywhere;
      # one or two bits.
      span=$size
      ((s % 2)) && ((span > 32768)) && span=32768
      for ((b = 0; b < 1 + s % 2; b++)); do
        flip "$f" $(((RANDOM << 15 | RANDOM) % span)) $((RANDOM % 8))
      done
      for cmd in info quick render; do
        args=(info "$f")
        [ $cmd = quick ] && args=(info --quick "$f") # the structure alone, as for a large file
        [ $cmd = render ] && args=(render "$f" --size 48x48 --force -o "$tmp/r.png")
        (ulimit -v "$limit_kb"; timeout -s KILL "$secs" "$exe" "${args[@]}") >/dev/null 2>"$tmp/err"
        rc=$?
        runs=$((runs + 1))
        lines=$(wc -l <"$tmp/err")
        what=""
        if [ $rc -eq 137 ]; then hangs=$((hangs + 1)); what="hang or kill (over ${secs}s)"
        elif [ $rc -gt 1 ]; then signals=$((signals + 1)); what="exit $rc"
        elif [ "$lines" -gt 1 ]; then bad=$((bad + 1)); what="$lines stderr lines"
        elif grep -qE 'std::|bad_alloc|terminate' "$tmp/err"; then bad=$((bad + 1)); what="bare exception"
        elif [ $rc -eq 1 ] && ! grep -qF "$f" "$tmp/err"; then bad=$((bad + 1)); what="error not naming the file"
        elif [ $rc -eq 1 ]; then rejected=$((rejected + 1))
        else accepted=$((accepted + 1))
        fi
        if [ -n "$what" ]; then
          echo "FAIL: $cmd of $variant.vdb seed $s: $what"
          head -3 "$tmp/err"
          [ -n "${BITFLIP_KEEP:-}" ] && cp "$f" "$BITFLIP_KEEP/$cmd-$variant-$s.vdb"
        fi
      done
    done
  done
done
echo "bit-flip: $runs runs: $rejected rejected with one line, $accepted accepted," \
  "$signals signals, $hangs hangs, $bad bad messages"
[ $((signals + hangs + bad)) -eq 0 ] && [ $runs -gt 0 ] && [ $rejected -gt 0 ]
