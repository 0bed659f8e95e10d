#!/usr/bin/env bash
# Symbol-version audit of shared libraries: fails unless every library
#   - links (DT_NEEDED) to nothing beyond libc, libm, libpthread, libdl, librt, libgcc_s and the
#     dynamic loader, and
#   - needs no glibc symbol version above 2.17 (its version-needs section and its dynamic symbols)
#     and no libgcc_s version above GCC_4.8.0 (manylinux2014's baseline for both).
#
#   bash tests/portability/audit_libs.sh LIB.so...        (one line per library, exit 1 on any fault)
set -euo pipefail
trap 'echo "audit_libs.sh: failed at line $LINENO" >&2' ERR

MAX_GLIBC=2.17
MAX_GCC=4.8.0
ALLOWED_NEEDED="libc.so.6 libm.so.6 libpthread.so.0 libdl.so.2 librt.so.1 libgcc_s.so.1 ld-linux-x86-64.so.2"

# true when version $1 is above version $2 (dotted decimals)
above() { [ "$1" != "$2" ] && [ "$(printf '%s\n%s\n' "$1" "$2" | sort -V | tail -n 1)" = "$1" ]; }

[ $# -gt 0 ] || { echo "usage: $0 LIB.so..." >&2; exit 2; }
faults=0
for lib in "$@"; do
  bad=()
  [ -f "$lib" ] || { echo "FAIL $lib: no such file"; faults=$((faults + 1)); continue; }
  # (grep without -q reads to the end: no SIGPIPE for readelf under pipefail)
  readelf -h "$lib" | grep 'Type:.*DYN' > /dev/null || bad+=("not a shared object")
  needed=$(readelf -d "$lib" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
  for n in $needed; do
    case " $ALLOWED_NEEDED " in
      *" $n "*) ;;
      *) bad+=("links to $n") ;;
    esac
  done
  # the version needs: every GLIBC_x.y any symbol of the library requires
  versions=$(readelf -V "$lib" | sed -n 's/.*Name: GLIBC_\([0-9.]*\).*/\1/p' | sort -uV)
  for v in $versions; do
    above "$v" "$MAX_GLIBC" && bad+=("needs GLIBC_$v")
  done
  for v in $(readelf -V "$lib" | sed -n 's/.*Name: GCC_\([0-9.]*\).*/\1/p' | sort -uV); do
    above "$v" "$MAX_GCC" && bad+=("needs GCC_$v")
  done
  # the undefined dynamic symbols and their versions, named in the report
  while read -r sym ver; do
    above "$ver" "$MAX_GLIBC" && bad+=("$sym@GLIBC_$ver")
  done < <(objdump -T "$lib" | awk '$0 ~ /\*UND\*/ && $0 ~ /GLIBC_[0-9]/ {
             v = $0; sub(/.*GLIBC_/, "", v); sub(/[^0-9.].*/, "", v); print $NF, v }')
  top=$(printf '%s\n' $versions | tail -n 1)
  if [ ${#bad[@]} -eq 0 ]; then
    echo "ok   $lib: needs [$(echo $needed)], highest glibc symbol version GLIBC_${top:-none}"
  else
    echo "FAIL $lib: ${bad[*]}"
    faults=$((faults + 1))
  fi
done
[ "$faults" -eq 0 ] || exit 1
