#!/usr/bin/env bash
# The built FMUs on an old Linux: a Debian 11 (bullseye, glibc 2.31) root file system made with
# debootstrap from Debian's archive, the unpacked FMUs copied in, fmi2_ctypes_host.py run there
# with chroot and bullseye's own python3, its outputs compared with the same run on this machine
# to 1e-12.
#
#   bash tests/portability/debian11_load.sh ROVER_DIR TERRAIN_DIR [ROVER3_DIR TERRAIN3_DIR]
#
# (the FMI 3.0 pair through fmi3_ctypes_host.py)
#
# The root file system is cached between runs in $MARS_ROVER_ROOTFS_CACHE (default
# /var/cache/mars-rover), keyed by ROOTFS_KEY; the first run takes a few minutes. Needs root (for
# debootstrap and chroot): without it, says so and skips.
set -euo pipefail
trap 'echo "debian11_load.sh: failed at line $LINENO" >&2' ERR
here=$(cd "$(dirname "$0")" && pwd)
rover=$(cd "$1" && pwd)
terrain=$(cd "$2" && pwd)
# The FMI 3.0 pair (optional arguments 3 and 4).
rover3=${3:+$(cd "$3" && pwd)}
terrain3=${4:+$(cd "$4" && pwd)}

ROOTFS_KEY=bullseye-minbase-python3-v1
cache=${MARS_ROVER_ROOTFS_CACHE:-/var/cache/mars-rover}
rootfs=$cache/$ROOTFS_KEY

if [ "$(id -u)" != 0 ]; then
  echo "not root: skipping the Debian 11 chroot load test (debootstrap and chroot need root)"
  exit 0
fi

if [ ! -f "$rootfs/.complete" ]; then
  if ! command -v debootstrap > /dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap > /dev/null
  fi
  echo "making the Debian 11 root file system in $rootfs (cached for later runs)"
  rm -rf "$rootfs.partial"
  mkdir -p "$cache"
  debootstrap --variant=minbase --include=python3 bullseye "$rootfs.partial" \
    http://deb.debian.org/debian > "$cache/$ROOTFS_KEY.log" 2>&1 || {
      tail -n 20 "$cache/$ROOTFS_KEY.log" >&2
      echo "debootstrap failed (log: $cache/$ROOTFS_KEY.log)" >&2
      exit 1
    }
  rm -rf "$rootfs"
  mv "$rootfs.partial" "$rootfs"
  touch "$rootfs/.complete"
fi

# sed, not head: it reads to the end, so ldd never dies of SIGPIPE under pipefail
glibc=$(chroot "$rootfs" /usr/bin/ldd --version | sed -n 1p)
python=$(chroot "$rootfs" /usr/bin/python3 --version)
echo "chroot: $glibc; $python"

work=$rootfs/opt/fmu-load-test
rm -rf "$work"
mkdir -p "$work"
cp -r "$rover" "$work/MarsRover"
cp -r "$terrain" "$work/Terrain"
cp "$here/fmi2_ctypes_host.py" "$here/fmi3_ctypes_host.py" "$work/"
chroot "$rootfs" /usr/bin/python3 /opt/fmu-load-test/fmi2_ctypes_host.py \
  /opt/fmu-load-test/MarsRover /opt/fmu-load-test/Terrain > "$work/old.json"
python3 "$here/fmi2_ctypes_host.py" "$rover" "$terrain" > "$work/new.json"
pairs=("$work/old.json" "$work/new.json")
if [ -n "$rover3" ]; then
  cp -r "$rover3" "$work/MarsRover-fmi3"
  cp -r "$terrain3" "$work/Terrain-fmi3"
  chroot "$rootfs" /usr/bin/python3 /opt/fmu-load-test/fmi3_ctypes_host.py \
    /opt/fmu-load-test/MarsRover-fmi3 /opt/fmu-load-test/Terrain-fmi3 > "$work/old3.json"
  (cd "$here" && python3 fmi3_ctypes_host.py "$rover3" "$terrain3") > "$work/new3.json"
  pairs+=("$work/old3.json" "$work/new3.json")
fi

for ((i = 0; i < ${#pairs[@]}; i += 2)); do
python3 - "${pairs[i]}" "${pairs[i + 1]}" <<'EOF'
import json, sys
old, new = (json.load(open(p)) for p in sys.argv[1:3])
worst, n = 0.0, 0
for fmu in ("rover", "terrain"):
    assert old[fmu]["guid"] == new[fmu]["guid"], fmu
    assert old[fmu]["samples"].keys() == new[fmu]["samples"].keys(), fmu
    for step, row in new[fmu]["samples"].items():
        for name, want in row.items():
            got = old[fmu]["samples"][step][name]
            err = abs(got - want) / max(1.0, abs(want))
            worst, n = max(worst, err), n + 1
            if not err <= 1e-12:
                sys.exit(f"{fmu}.{name} at step {step}: Debian 11 gives {got!r}, "
                         f"this machine {want!r}")
which = "FMI 3.0" if sys.argv[1].endswith("3.json") else "FMI 2.0"
print(f"{which}: Debian 11 (python {old['python']}) and this machine (python {new['python']}) "
      f"agree on {n} outputs of both FMUs: largest difference {worst:.1e} (relative, limit 1e-12)")
EOF
done
