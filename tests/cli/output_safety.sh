#!/usr/bin/env bash
# Nothing lost, nothing damaged: full disks (a file-size limit), outputs that are not regular
# files, two runs racing for one output, interrupted and killed runs, several outputs of one
# run (all or none), and animations that stream their frames instead of keeping them.
set -uo pipefail
exe=$1
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fail=1; }
check() { # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then ok "$name"; else bad "$name"; fi
}
# Nothing in DIR but the files named after it.
only() { # only DIR NAME...
  local dir=$1; shift
  [ "$(cd "$dir" && ls -A | sort | tr '\n' ' ')" = "$(printf '%s\n' "$@" | sed '/^$/d' | sort | tr '\n' ' ')" ]
}
[ -r "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
"$exe" convert "$den" -o "$tmp/head.vdb" >/dev/null || { echo "FAIL: convert of the sample"; exit 1; }
vdb=$tmp/head.vdb

# expect_clean_failure NAME NEEDLE DIR KEEP... -- ARGS: non-zero exit by error (not a signal),
# one stderr line holding NEEDLE, and DIR holds only KEEP afterwards.
expect_clean_failure() {
  local name=$1 needle=$2 dir=$3; shift 3
  local keep=()
  while [ "$1" != "--" ]; do keep+=("$1"); shift; done
  shift
  "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  if [ $rc -ne 0 ] && [ $rc -lt 128 ] && [ "$(wc -l <"$tmp/stderr")" -eq 1 ] &&
     grep -qF -- "$needle" "$tmp/stderr" && only "$dir" "${keep[@]}"; then
    ok "$name"
  else
    bad "$name (rc=$rc; left: $(ls -A "$dir" | tr '\n' ' '))"; cat "$tmp/stderr"
  fi
}

# --- 1. A full disk (here: a file-size limit, which needs no root) is an error, not a short file.
full=$tmp/full; mkdir "$full"
for c in blosc none; do
  expect_clean_failure "convert --compression $c past the file-size limit" "d.vdb: write failed" "$full" -- \
    bash -c "ulimit -f 64; exec '$exe' convert '$den' --compression $c -o '$full/d.vdb'"
done
for f in r.png r.jpg r.gif r.exr r.tif; do
  expect_clean_failure "render $f past the file-size limit" "$f: write failed" "$full" -- \
    bash -c "ulimit -f 2; exec '$exe' render '$vdb' --size 300x300 -o '$full/$f'"
done
expect_clean_failure "an animated gif past the file-size limit" "a.gif: write failed" "$full" -- \
  bash -c "ulimit -f 2; exec '$exe' render '$vdb' --mode mip --size 200x200 --frames 3 --sweep azimuth 0,90 -o '$full/a.gif'"
# The same run without the limit works: the limit, not the run, failed above.
check "the same render without the limit writes the file" \
  bash -c "'$exe' render '$vdb' --size 300x300 -o '$full/r.png' && [ -s '$full/r.png' ]"
rm -f "$full/r.png"

# --- 2. Outputs that exist and are not regular files are never replaced, --force or not.
odd=$tmp/odd; mkdir "$odd"
mkfifo "$odd/fifo.vdb"
cp "$vdb" "$odd/real.vdb"
ln -s real.vdb "$odd/link.vdb"
for force in "" --force; do
  expect_clean_failure "a FIFO output is refused ${force:-without --force}" "not a regular file" "$odd" fifo.vdb real.vdb link.vdb -- \
    "$exe" convert "$den" $force -o "$odd/fifo.vdb"
  expect_clean_failure "a symlink output is refused ${force:-without --force}" "is a symbolic link" "$odd" fifo.vdb real.vdb link.vdb -- \
    "$exe" convert "$den" $force -o "$odd/link.vdb"
done
check "the FIFO is still a FIFO" test -p "$odd/fifo.vdb"
check "the link is still a link to an unchanged file" \
  bash -c "[ -L '$odd/link.vdb' ] && cmp -s '$odd/real.vdb' '$vdb'"
# (Devices are refused the same way; tests/core/OutputSetTest.cpp checks /dev/null without
# ever running a command that could replace it.)

# --- 3. Two runs to one output without --force: one wins, the other fails, none is lost.
race=$tmp/race; mkdir "$race"
for i in 1 2; do
  rm -f "$race/r.vdb"
  "$exe" convert "$den" -o "$race/r.vdb" >/dev/null 2>"$race/.e1" & p1=$!
  "$exe" convert "$den" -o "$race/r.vdb" >/dev/null 2>"$race/.e2" & p2=$!
  wait $p1; r1=$?; wait $p2; r2=$?
  wins=$(( (r1 == 0) + (r2 == 0) ))
  check "race $i: exactly one of two simultaneous runs wins (rc $r1, $r2)" [ $wins -eq 1 ]
  check "race $i: the loser says why in one line" \
    bash -c "cat '$race/.e1' '$race/.e2' | grep -Eq 'r.vdb: (already exists|appeared while)' && [ \$(cat '$race/.e1' '$race/.e2' | wc -l) -eq 1 ]"
  check "race $i: the output is whole" "$exe" info "$race/r.vdb" >/dev/null
  rm -f "$race/.e1" "$race/.e2"
  check "race $i: no temporaries" only "$race" r.vdb
done

# --- 4. Interrupted runs remove their temporaries; killed runs' are removed by the next run.
# Python starts the run, so that SIGINT is not ignored as it is for bash's background jobs.
sig=$tmp/sig; mkdir "$sig"
interrupt() { # interrupt SIGNAL: signals a run once its first frame is on disk; prints its exit code
  "$py" - "$exe" "$vdb" "$sig/a.gif" "$1" <<'PY'
import glob, os, signal, subprocess, sys, time
exe, vdb, out, name = sys.argv[1:5]
p = subprocess.Popen([exe, "render", vdb, "-o", out, "--mode", "mip", "--size", "256x256",
                      "--frames", "400", "--sweep", "azimuth", "0,359"],
                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
pattern = os.path.join(os.path.dirname(out), ".*")  # any hidden temporary, however named
deadline = time.time() + 60
seen = False
while time.time() < deadline and p.poll() is None and not seen:
    temps = glob.glob(pattern)
    seen = bool(temps) and os.path.getsize(temps[0]) > 0   # a frame is on disk
    time.sleep(0.05)
if not seen:   # frames that do not stream, or a run that ended: nothing was tested
    p.kill(); p.wait(); print("no-frame-on-disk"); sys.exit()
p.send_signal(getattr(signal, name))
try:
    print(p.wait(timeout=60))
except subprocess.TimeoutExpired:
    p.kill(); print("hung")
PY
}
for s in SIGINT SIGTERM SIGHUP SIGKILL; do
  rc=$(interrupt $s)
  check "$s ends the run by the signal (exit $rc)" bash -c "[[ '$rc' =~ ^-[0-9]+$ ]]"
  if [ $s = SIGKILL ]; then
    check "kill -9 leaves its temporary behind (nothing can run)" \
      bash -c "ls -A '$sig' | grep -q '^\.a\.gif\.[0-9]*\.[0-9]*\.scanvdb-tmp$'"
    check "the next run to the same target removes the dead run's temporary" \
      bash -c "'$exe' render '$vdb' --mode mip --size 64x64 --frames 2 --sweep azimuth 0,9 -o '$sig/a.gif' 2>/dev/null"
    check "after it, only the output is left" only "$sig" a.gif
  else
    check "$s removes the temporary and leaves no output" only "$sig"
  fi
done

# --- 5. Every output name is checked before any work; a run that fails leaves none of them.
multi=$tmp/multi; mkdir "$multi"
expect_clean_failure "render -o b.png --aov b2.png: refused before b.png is written" "b2.png: an AOV file must be an OpenEXR file" "$multi" -- \
  "$exe" render "$vdb" -o "$multi/b.png" --aov "$multi/b2.png"
expect_clean_failure "render -o a.exr --aov a.exr: one file for two outputs" "named twice as an output" "$multi" -- \
  "$exe" render "$vdb" -o "$multi/a.exr" --aov "$multi/a.exr"
expect_clean_failure "convert -o x.vdb --nanovdb x.vdb: refused before anything is written" "x.vdb" "$multi" -- \
  "$exe" convert "$den" -o "$multi/x.vdb" --nanovdb "$multi/x.vdb"
expect_clean_failure "convert --mesh m.obj --nanovdb m.obj: refused" "m.obj" "$multi" -- \
  "$exe" convert "$den" -o "$multi/x.vdb" --levelset 0.3 --mesh "$multi/m.obj" --nanovdb "$multi/m.obj"
expect_clean_failure "convert -o x.nvdb: the wrong extension is refused" "must be a .vdb file" "$multi" -- \
  "$exe" convert "$den" -o "$multi/x.nvdb"
expect_clean_failure "a later output that fails takes the earlier ones with it" "big.exr: write failed" "$multi" -- \
  bash -c "ulimit -f 40; exec '$exe' render '$vdb' --size 256x256 -o '$multi/small.png' --aov '$multi/big.exr'"
# One existing output stops the run before the others are touched.
cp "$vdb" "$multi/x.obj"
expect_clean_failure "an existing second output stops the run before any work" "already exists" "$multi" x.obj -- \
  "$exe" convert "$den" -o "$multi/new.vdb" --nanovdb "$multi/x.nvdb" --levelset 0.3 --mesh "$multi/x.obj"

# --- 6. Animations stream: memory does not grow with the number of frames.
anim=$tmp/anim; mkdir "$anim"
peak() { # peak FRAMES: the run's maximum resident set in KiB
  # Under AddressSanitizer, freed blocks wait in its quarantine (256 MiB by default) instead of
  # being reused: without it the resident set measures what the run keeps, as in Release.
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}quarantine_size_mb=0" "$py" - "$exe" "$vdb" "$anim/f_###.png" "$1" <<'PY'
import resource, subprocess, sys
exe, vdb, out, frames = sys.argv[1:5]
r = subprocess.run([exe, "render", vdb, "-o", out, "--force", "--mode", "mip", "--step", "2",
                    "--size", "256x256", "--frames", frames, "--sweep", "azimuth", "0,90"],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss if r.returncode == 0 else -1)
PY
}
few=$(peak 2); many=$(peak 20)
# A 256x256 frame holds about 3.2 MB of film: 18 more frames kept would add about 58 MB.
check "20 frames use no more memory than 2 (+$(( (many - few) / 1024 )) MiB)" \
  bash -c "[ $few -gt 0 ] && [ $many -gt 0 ] && [ $(( many - few )) -lt 24576 ]"
check "all 20 numbered frames were written" bash -c "[ \$(ls '$anim' | grep -c '^f_[0-9][0-9][0-9].png$') -eq 20 ]"

# --- 7. Inputs are never replaced, not even with --force (by name, or by another name of the
# same file); sizes a format cannot hold and values beyond a float stop the run before work.
keep=$tmp/keep; mkdir "$keep"
"$exe" convert "$den" -o "$keep/a.vdb" >/dev/null
ln "$keep/a.vdb" "$keep/b.vdb"
before=$(sha256sum <"$keep/a.vdb")
expect_clean_failure "merge -o onto its own input is refused, even with --force" "is also an input" "$keep" a.vdb b.vdb -- \
  "$exe" merge "$keep/a.vdb" -o "$keep/a.vdb" --force
expect_clean_failure "merge -o onto a hard link of its input is refused" "is also an input" "$keep" a.vdb b.vdb -- \
  "$exe" merge "$keep/a.vdb" -o "$keep/b.vdb" --force
"$exe" render "$vdb" --size 16x16 -o "$keep/f.gif" >/dev/null
expect_clean_failure "gif -o onto one of its frames is refused" "is also an input" "$keep" a.vdb b.vdb f.gif -- \
  "$exe" gif "$keep/f.gif" -o "$keep/f.gif" --force
check "the inputs are unchanged" bash -c "[ \"\$(sha256sum <'$keep/a.vdb')\" = '$before' ]"
# OpenImageIO's GIF writer crashed on 4096x4200 (4097x4097 wrote).
expect_clean_failure "a GIF frame over 4096x4096 pixels is refused before rendering" "at most 4096x4096" "$keep" a.vdb b.vdb f.gif -- \
  "$exe" render "$vdb" --size 4096x4097 -o "$keep/big.gif"
expect_clean_failure "--scale that leaves a float's range is refused" "leaves a float's range (--scale/--offset)" "$keep" a.vdb b.vdb f.gif -- \
  "$exe" convert "$den" --scale 1e38 -o "$keep/inf.vdb"

exit $fail
