#!/bin/sh
# Compiler launcher that records the CPU time of each translation unit (scripts/tu_times.sh):
#   tu_cpu_launcher.sh LOG COMPILER ARGS...
# appends "user sys object" to LOG (user+sys of the compiler driver and cc1plus, from
# /usr/bin/time), then exits with the compiler's status. One short line per unit, appended with
# O_APPEND, so parallel jobs do not interleave.
log="$1"
shift
out=""
prev=""
for a in "$@"; do
  [ "$prev" = "-o" ] && out="$a"
  prev="$a"
done
exec /usr/bin/time -a -o "$log" -f "%U %S $out" "$@"
