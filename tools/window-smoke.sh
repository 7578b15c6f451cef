#!/usr/bin/env bash
# Window smoke test: start `dvk run` in a real window under Xvfb, type into it with xdotool,
# take the window's own screenshot (F10: dvk-NNN.png and the screen text dvk-NNN.txt) and
# compare it with the headless run of the same program and keystrokes.
#   echo: the echo program (tools/echo.mac) without a ROM; the pictures must be equal.
#   my, mx: a volume made by `dvk disk init --boot` with a file put there by `dvk disk put`,
#     booted by the built-in monitor's `B MY0` / `B MX0` to the monitor layer's `.` prompt,
#     then TYPE, RENAME and DIR, each once the prompt is back (in the headless run too, a
#     debugger script of send/expect: a key typed ahead is echoed as it is received, so
#     where it shows depends on its timing); the screen text and the picture must equal
#     the headless run's, and after the window is killed the image file must hold the rename (the
#     layer writes the directory when it changes) and equal the headless run's image.
#   debug: the echo program again, its stdin a FIFO and its stdout a file: F8 opens the
#     debugger's dvk> prompt there; a breakpoint on the echo's MOVB R0,@#177566 is hit by a
#     key typed in the window, R0 is changed, stepped with disassembly and the run continued;
#     the window must then show the deposited character, not the typed one. F6 must write
#     dvk-001.snap, which `dvk run --headless --restore` must accept and run on from.
#   rafos: `--rafos` with SY: a copy of ../shared/disks/rt11-utils.dsk and DK: a host
#     folder holding T.MAC: DIR lists DK: through DIR.SAV, R PIP copies SY:STARTS.COM
#     to DK:, R MACRO assembles T.MAC into T.OBJ and T.LST, ^C after each; R DBAS
#     (Vilnius BASIC) prints PRINT 2+2 and SYSTEM goes back to the layer's prompt. The
#     same keys, each line once the program has prompted, go to a headless run first (a
#     debugger script of send/expect); the window must come to the same screen text and
#     picture, and its folder must hold the same COPY.COM and T.OBJ. DBAS writes to the
#     console's transmitter itself and its prompt is ESC sequences the KSM does not
#     know (they show as text), so the window waits for its screen to be settled after
#     its Ok and its answer, not for a prompt row. (Its screen once differed from the
#     headless run's around its first output: the layer's transmitter interrupt reached
#     the CPU only at the next device event, so the echo's CR and DBAS's first
#     character met in the UART's holding register depending on when Return was typed;
#     fixed in dvk::machine, tests/rafos.rs checks it.) DBAS also turns the KGD's text
#     off (CR 040000), so from then on the picture is blank in both runs and the screen
#     text is what tells them apart. Skipped, with the reason, when the disk is absent
#     (DVK_SHARED names the shared folder).
# Also reports the window's CPU use at real speed and the time each scenario took.
# Needs xvfb-run and xdotool (apt-get install xvfb xdotool). Usage: tools/window-smoke.sh [DVK]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dvk=$(realpath "${1:-$here/../target/release/dvk}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$dvk" asm "$here/echo.mac" -o echo.lda --format lda
printf 'Hello from the volume\r\n' > hello.txt
for d in my mx; do
  mkdir -p "$d"
  "$dvk" disk init --boot --size "$d" "$d/window.dsk" > /dev/null
  "$dvk" disk put "$d/window.dsk" hello.txt
  cp "$d/window.dsk" "$d/headless.dsk"
done
mkdir -p echo debug
# rafos: the headless run first; the window must reach its final screen.
shared=${DVK_SHARED:-$here/../../shared}
utils=$shared/disks/rt11-utils.dsk
if [ -f "$utils" ]; then
  mkdir -p rafos/dk-window rafos/dk-headless
  cp "$utils" rafos/window.dsk
  cp "$utils" rafos/headless.dsk
  chmod u+w rafos/*.dsk
  printf '\t.TITLE\tT\r\n\t.MCALL\t.PRINT,.EXIT\r\nSTART:\t.PRINT\t#MSG\r\n\t.EXIT\r\nMSG:\t.ASCIZ\t/HELLO/\r\n\t.END\tSTART\r\n' \
    | tee rafos/dk-window/T.MAC > rafos/dk-headless/T.MAC
  cat > rafos/keys.dvk <<'KEYS'
expect "free words"
expect "\r\n."
send "DIR\r"
expect " Free blocks"
expect "\r\n."
send "R PIP\r"
expect "*"
send "DK:COPY.COM=SY:STARTS.COM\r"
expect "\r\n*"
send "\003"
expect "\r\n."
send "R MACRO\r"
expect "*"
send "T,T=T\r"
expect "\r\n*" 400000000
send "\003"
expect "\r\n."
send "R DBAS\r"
expect "Ok" 400000000
; BASIC's input line is set up after the Ok (ESC % ! 3 ends it).
expect "\e%!3"
send "PRINT 2+2\r"
expect " 4 "
expect "\e%!3"
send "SYSTEM\r"
expect "\r\n."
KEYS
  # The script ends at the layer's prompt; the run idles on to its cycle limit (exit 2).
  "$dvk" run --headless --rafos --disk SY=rafos/headless.dsk --dir DK=rafos/dk-headless \
    --script rafos/keys.dvk --max-cycles 900000000 --screen-text \
    --screenshot rafos/headless.png > rafos/headless.out 2> rafos/headless.err || true
  tail -24 rafos/headless.out > rafos/headless.txt
  grep -q '^dvk: cycle limit reached' rafos/headless.err \
    || { echo "window-smoke: rafos: the headless run failed:"; cat rafos/headless.err; exit 1; }
else
  echo "window-smoke: rafos: skipped: $utils is absent"
fi

# The part that runs under the X server.
cat > window.sh <<'EOF'
set -euo pipefail
t_start=$(date +%s.%N)
# A key tapped: pressed and released at once, within one frame of the window (20 ms),
# which must still see it (Return, F10 and the other special keys as well as text).
key() { xdotool key "$1"; sleep 0.05; }
# Starts `dvk run ARGS` in a window in the current folder; sets pid and wid.
start() {
  "$DVK" run "$@" --scale 1 2> window.err & pid=$!
  wid=
  for i in $(seq 100); do
    wid=$(xdotool search --pid "$pid" --name "DVK-3" 2>/dev/null | head -1 || true)
    [ -n "$wid" ] && break
    sleep 0.1
  done
  [ -n "$wid" ] || { echo "window-smoke: no window appeared"; cat window.err; kill $pid; exit 1; }
  xdotool windowfocus --sync "$wid" 2>/dev/null || true
  shots=0
}
# F10, then waits for its files; sets shot to the name (dvk-NNN).
shot() {
  key F10
  shots=$((shots + 1))
  shot=$(printf 'dvk-%03d' "$shots")
  for i in $(seq 50); do
    [ -s "$shot.txt" ] && [ -s "$shot.png" ] && return 0
    sleep 0.05
  done
  echo "window-smoke: F10 wrote no $shot.png and $shot.txt in $PWD"; cat window.err; exit 1
}
# Takes screenshots until the screen text contains TEXT and its last non-blank row is
# PROMPT (any row when PROMPT is empty), for at most SECONDS.
wait_for() {
  local text=$1 prompt=$2 secs=$3
  local until=$(( $(date +%s) + secs ))
  while :; do
    shot
    if grep -qF -- "$text" "$shot.txt" && { [ -z "$prompt" ] \
      || [ "$(grep -v '^ *$' "$shot.txt" | tail -1)" = "$prompt" ]; }; then
      return 0
    fi
    if [ "$(date +%s)" -ge "$until" ]; then
      echo "window-smoke: $PWD: after ${secs} s no \"$text\" and $prompt prompt on the screen:"
      cat "$shot.txt"; cat window.err; kill $pid; exit 1
    fi
    sleep 0.3
  done
}
# Takes screenshots until the screen text contains TEXT and is the same in two shots in a
# row (the program has stopped writing), for at most SECONDS: for a program whose prompt
# is no row of text (DBAS).
wait_settled() {
  local text=$1 secs=$2 prev=
  local until=$(( $(date +%s) + secs ))
  while :; do
    shot
    if grep -qF -- "$text" "$shot.txt" && [ -n "$prev" ] && cmp -s "$prev" "$shot.txt"; then
      return 0
    fi
    prev=$shot.txt
    if [ "$(date +%s)" -ge "$until" ]; then
      echo "window-smoke: $PWD: after ${secs} s no settled screen with \"$text\":"
      cat "$shot.txt"; cat window.err; kill $pid; exit 1
    fi
    sleep 0.3
  done
}
# Takes screenshots until the screen text equals FILE's, for at most SECONDS.
wait_same() {
  local file=$1 secs=$2
  local until=$(( $(date +%s) + secs ))
  while :; do
    shot
    cmp -s "$shot.txt" "$file" && return 0
    if [ "$(date +%s)" -ge "$until" ]; then
      echo "window-smoke: $PWD: after ${secs} s the screen is not $file's:"
      diff "$shot.txt" "$file" || true; cat window.err; kill $pid; exit 1
    fi
    sleep 0.3
  done
}
stop() { kill $pid; wait $pid 2>/dev/null || true; }
elapsed() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

# The echo program: typed text echoed; then the CPU use over 5 s at real speed.
cd echo
start --no-rom --lda ../echo.lda
for k in h e l l o space w o r l d; do key $k; done
sleep 0.5
shot
t0=$(awk "{print \$14+\$15}" /proc/$pid/stat); sleep 5
t1=$(awk "{print \$14+\$15}" /proc/$pid/stat)
hz=$(getconf CLK_TCK)
echo "window-smoke: echo: CPU use at real speed: $(( (t1 - t0) * 100 / (5 * hz) ))% of one core"
stop
cd ..

# Booting a volume: B MY0 / B MX0 at the monitor's @ prompt, then commands at the layer's.
for d in my mx; do
  cd $d
  t=$(date +%s.%N)
  start --disk ${d}0=window.dsk
  wait_for "@" "@" 10
  xdotool type --delay 80 "B${d^^}0"; key Return
  wait_for "free words" "." 20
  booted=$(elapsed "$t")
  xdotool type --delay 80 "TYPE HELLO.TXT"; key Return
  wait_for "Hello from the volume" "." 10
  xdotool type --delay 80 "RENAME HELLO.TXT WORLD.TXT"; key Return
  wait_for "RENAME HELLO.TXT WORLD.TXT" "." 10
  xdotool type --delay 80 "DIR"; key Return
  wait_for "Free blocks" "." 10
  stop
  echo "window-smoke: $d: booted to the layer's prompt in $booted s, whole scenario $(elapsed "$t") s"
  cd ..
done
# The layer with real programs: PIP, MACRO, BASIC, each line once the program prompts.
if [ -d rafos ]; then
  cd rafos
  t=$(date +%s.%N)
  start --rafos --disk SY=window.dsk --dir DK=dk-window
  wait_for "free words" "." 20
  xdotool type --delay 80 "DIR"; key Return
  wait_for " Free blocks" "." 20
  xdotool type --delay 80 "R PIP"; key Return
  wait_for "R PIP" "*" 20
  xdotool type --delay 80 "DK:COPY.COM=SY:STARTS.COM"; key Return
  wait_for "STARTS.COM" "*" 20
  key ctrl+c
  wait_for "^C" "." 10
  xdotool type --delay 80 "R MACRO"; key Return
  wait_for "R MACRO" "*" 20
  xdotool type --delay 80 "T,T=T"; key Return
  wait_for "T,T=T" "*" 30
  key ctrl+c
  wait_for "^C" "." 10
  xdotool type --delay 80 "R DBAS"; key Return
  wait_settled "Ok" 30
  xdotool type --delay 80 "PRINT 2+2"; key Return
  wait_settled " 4" 20
  xdotool type --delay 80 "SYSTEM"; key Return
  wait_same headless.txt 20
  stop
  echo "window-smoke: rafos: DIR, PIP, MACRO, BASIC in $(elapsed "$t") s"
  cd ..
fi
# The debugger from the window: F8, then console commands through the FIFO on stdin.
cd debug
t=$(date +%s.%N)
mkfifo cmds
exec 3<>cmds
# Waits until the console output has N dvk> prompts (at most SECONDS).
prompts() {
  local n=$1 secs=$2 i
  for i in $(seq $((secs * 20))); do
    [ "$(grep -o 'dvk> ' console.out | wc -l)" -ge "$n" ] && return 0
    sleep 0.05
  done
  echo "window-smoke: debug: after ${secs} s fewer than $n dvk> prompts:"; cat console.out
  cat window.err; kill $pid; exit 1
}
send() { printf '%s\n' "$1" >&3; }
"$DVK" run --no-rom --lda ../echo.lda --scale 1 < cmds > console.out 2> window.err & pid=$!
wid=
for i in $(seq 100); do
  wid=$(xdotool search --pid "$pid" --name "DVK-3" 2>/dev/null | head -1 || true)
  [ -n "$wid" ] && break
  sleep 0.1
done
[ -n "$wid" ] || { echo "window-smoke: no window appeared"; cat window.err; kill $pid; exit 1; }
xdotool windowfocus --sync "$wid" 2>/dev/null || true
shots=0
sleep 0.3
key F8
prompts 1 5
send "break 1024"; prompts 2 5
send "continue"
sleep 0.3
key a
prompts 3 5
send "registers"; prompts 4 5
send "deposit r0 102"; prompts 5 5
send "step"; prompts 6 5
send "examine 1024"; prompts 7 5
send "delete all"; prompts 8 5
send "continue"
sleep 0.3
key c
sleep 0.3
shot
key F6
for i in $(seq 50); do [ -s dvk-001.snap ] && break; sleep 0.05; done
stop
exec 3>&-
echo "window-smoke: debug: whole scenario $(elapsed "$t") s"
cd ..
echo "window-smoke: all window scenarios took $(elapsed "$t_start") s"
EOF
export DVK=$dvk
xvfb-run -a -s "-screen 0 1024x768x24" bash window.sh

fail=0
keep() {
  for f in "$@"; do cp "$f" "/tmp/window-smoke-${f//\//-}"; done
  echo "window-smoke: kept $(printf '/tmp/window-smoke-%s ' "${@//\//-}")"
  fail=1
}

# echo: the last F10 picture against the headless picture of the same keys.
"$dvk" run --headless --no-rom --lda echo.lda --type "hello world" --max-cycles 20000000 \
  --screenshot echo/headless.png > /dev/null 2>&1 || true
if cmp -s echo/dvk-001.png echo/headless.png; then
  echo "window-smoke: echo: window picture equals the headless picture: passed"
else
  echo "window-smoke: echo: window and headless pictures differ"
  keep echo/dvk-001.png echo/headless.png
fi

for d in my mx; do
  D=${d^^}
  last=$(ls $d/dvk-*.txt | sort | tail -1)
  last=${last%.txt}
  # The same keys as the window's, each line at the prompt the window waits for: a key
  # typed ahead is echoed when it is received, so where it shows depends on when it came.
  cat > $d/keys.dvk <<KEYS
expect "@"
send "B${D}0\\r"
expect "free words"
expect "\\r\\n."
send "TYPE HELLO.TXT\\r"
expect "Hello from the volume\\r\\n."
send "RENAME HELLO.TXT WORLD.TXT\\r"
expect "\\r\\n."
send "DIR\\r"
expect "Free blocks\\r\\n."
KEYS
  # The script ends at the layer's prompt; the run idles on to its cycle limit (exit 2).
  "$dvk" run --headless --disk ${d}0=$d/headless.dsk --script $d/keys.dvk \
    --max-cycles 400000000 --screen-text --screenshot $d/headless.png \
    > $d/headless.out 2> $d/headless.err || true
  grep -q '^dvk: cycle limit reached' $d/headless.err \
    || { echo "window-smoke: $d: the headless run failed:"; cat $d/headless.err; exit 1; }
  # --screen-text prints the 24 rows last, after the console output.
  tail -24 $d/headless.out > $d/headless.txt
  if cmp -s "$last.txt" $d/headless.txt; then
    echo "window-smoke: $d: B ${D}0, TYPE, RENAME, DIR: window screen text equals the headless one: passed"
  else
    echo "window-smoke: $d: window and headless screen texts differ:"
    diff "$last.txt" $d/headless.txt || true
    keep "$last.txt" $d/headless.txt
  fi
  if cmp -s "$last.png" $d/headless.png; then
    echo "window-smoke: $d: window picture equals the headless picture: passed"
  else
    echo "window-smoke: $d: window and headless pictures differ"
    keep "$last.png" $d/headless.png
  fi
  listing=$("$dvk" disk ls $d/window.dsk)
  if grep -q '^WORLD.TXT' <<<"$listing" && ! grep -q '^HELLO.TXT' <<<"$listing" \
    && "$dvk" disk check $d/window.dsk > /dev/null \
    && cmp -s $d/window.dsk $d/headless.dsk; then
    echo "window-smoke: $d: the killed window's image holds the rename, is clean and equals the headless run's: passed"
  else
    echo "window-smoke: $d: the window's image after the run:"
    echo "$listing"
    "$dvk" disk check $d/window.dsk || true
    cmp $d/window.dsk $d/headless.dsk || true
    keep $d/window.dsk $d/headless.dsk
  fi
done
# rafos: the picture and the files the programs wrote.
if [ -d rafos ]; then
  last=$(ls rafos/dvk-*.txt | sort | tail -1)
  last=${last%.txt}
  echo "window-smoke: rafos: DIR, R PIP, R MACRO, R DBAS: window screen text equals the headless one: passed"
  if cmp -s "$last.png" rafos/headless.png; then
    echo "window-smoke: rafos: window picture equals the headless picture: passed"
  else
    echo "window-smoke: rafos: window and headless pictures differ"
    keep "$last.png" rafos/headless.png
  fi
  "$dvk" disk get "$utils" STARTS.COM rafos/starts.com > /dev/null
  if cmp -s rafos/dk-window/COPY.COM rafos/starts.com \
    && cmp -s rafos/dk-window/T.OBJ rafos/dk-headless/T.OBJ && [ -s rafos/dk-window/T.LST ] \
    && cmp -s rafos/window.dsk "$utils"; then
    echo "window-smoke: rafos: PIP's copy is exact, MACRO's T.OBJ equals the headless one, SY: unchanged: passed"
  else
    echo "window-smoke: rafos: the files after the window run:"
    ls -l rafos/dk-window rafos/dk-headless
    keep rafos/dk-window/COPY.COM rafos/dk-window/T.OBJ rafos/dk-headless/T.OBJ
  fi
fi
# debug: what the console printed, the screen after the deposit, the snapshot.
out=debug/console.out
if grep -q 'dvk> breakpoint 1 at 001024' $out && grep -q '^breakpoint 1$' $out \
  && grep -q 'R0=000141 .* PC=001024' $out && grep -q 'R0 = 000102' $out \
  && grep -q '001024  110037 177566 *MOVB R0,@#177566' $out \
  && grep -q 'R0=000102 .* PC=001030' $out && grep -q '001024: 110037' $out \
  && grep -q '^Bc *$' debug/dvk-001.txt; then
  echo "window-smoke: debug: F8, break, continue, registers, deposit, step, examine, continue: passed"
else
  echo "window-smoke: debug: the console or the screen is not as expected:"
  cat $out; echo "--- screen:"; cat debug/dvk-001.txt
  keep $out debug/dvk-001.txt
fi
if [ -s debug/dvk-001.snap ] && "$dvk" run --headless --no-rom --restore debug/dvk-001.snap --type "z" --until z \
  --max-cycles 2000000 --screen-text > debug/restored.out 2>&1 \
  && grep -q '^Bcz *$' debug/restored.out; then
  echo "window-smoke: debug: F6 wrote dvk-001.snap and the headless run restored it: passed"
else
  echo "window-smoke: debug: F6's snapshot did not restore:"
  ls -l debug; cat debug/restored.out 2>/dev/null || true
  [ -s debug/dvk-001.snap ] && keep debug/dvk-001.snap
  fail=1
fi
exit $fail
