# Sourced by scripts/setup.sh and scripts/install_check.sh: runs a pip build verbosely, shows
# only the build's milestones (scikit-build-core's "***" lines and ninja's [n/N] compile lines,
# shortened to the source file) with the elapsed time, keeps the full log in a file and prints
# its tail when the build fails.
#   uf_build_with_progress LOGFILE CMD...
uf_build_with_progress() {
  local log="$1"; shift
  local start=$SECONDS
  mkdir -p "$(dirname "$log")"
  set +e
  "$@" >"$log" 2>&1 &
  local pid=$!
  # Follow the log while the build runs (tail exits with the build).
  tail -n +1 -f --pid="$pid" "$log" 2>/dev/null | while IFS= read -r line; do
    case "$line" in
      *"*** "*)
        printf '  [%4ds] %s\n' "$((SECONDS - start))" "${line#*\*\*\* }" ;;
      *"["[0-9]*"/"[0-9]*"] "*)
        local step="${line#*[}"; step="[${step%%]*}]"
        local src=""
        case "$line" in
          *"Building CXX object"*) src="${line##*CMakeFiles/}"; src="${src#*.dir/}"; src="${src%.o}"; src="compiling ${src}" ;;
          *"Linking"*) src="linking ${line##* }" ;;
          *) continue ;;
        esac
        printf '  [%4ds] %s %s\n' "$((SECONDS - start))" "$step" "$src" ;;
    esac
  done
  wait "$pid"
  local rc=$?
  set -e
  if [ "$rc" != 0 ]; then
    echo "urbanflight: the build failed (exit $rc); last lines of $log:" >&2
    tail -n 40 "$log" >&2
    return "$rc"
  fi
  echo "  done in $((SECONDS - start)) s (full log: $log)"
}
