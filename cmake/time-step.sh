#!/bin/sh
# time-step.sh LOG KIND COMMAND...: runs COMMAND and appends one line to LOG: its start and
# end (s since the epoch), its CPU time (user + system, s), KIND and its output file (-o).
# The compiler and linker launcher of deploy/build-profile.sh.
log=$1
kind=$2
shift 2
tf=$(mktemp)
start=$(date +%s.%N)
/usr/bin/time -o "$tf" -f "%U %S" "$@"
rc=$?
end=$(date +%s.%N)
cpu=$(awk 'END { print $1 + $2 }' "$tf")
rm -f "$tf"
out=
prev=
for a in "$@"; do
  if [ "$prev" = "-o" ]; then out=$a; fi
  prev=$a
done
case $out in
  "") out=$(pwd) ;;
  /*) ;;
  *) out=$(pwd)/$out ;;
esac
printf '%s %s %s %s %s\n' "$start" "$end" "$cpu" "$kind" "$out" >>"$log"
exit $rc
