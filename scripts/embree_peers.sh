#!/usr/bin/env bash
# Lucerna's ray tracer against Embree's own tutorial renderers (Debian package embree-tools:
# a measuring aid, not a dependency of the build or of CI) on the same triangles, the same
# camera and the same image size, run alternately N times in one session; prints each side's
# median and the ratio.
#
#   eyelight  Embree `viewer --shader eyelight` (one camera ray per pixel, shaded by N·D)
#             against `lucerna bench frame --method whitted --spp 1` on the scene with its
#             lights removed and its materials neither reflecting nor transmitting, so that
#             Lucerna too traces only the camera rays; both timed without loading or BVH build
#             (Embree: its --benchmark frame; Lucerna: the "trace" pass).
#   path      Embree `pathtracer --spp S --max-path-length D` against
#             `lucerna bench frame --method path --spp S --max-depth D` (Embree's scene: the
#             same triangles with the materials' diffuse colours and a point light at each of
#             Lucerna's lights; its path length counts the camera segment, so D + 1).
#
# The scene is exported with `lucerna export` and flattened into one world-space OBJ (+ MTL)
# for Embree, whose OBJ loader knows no object transforms.
#
# Usage: scripts/embree_peers.sh [--mode eyelight|path] [--scene SCENE] [--size WxH]
#          [--threads T] [--spp S] [--depth D] [-n N] [--lucerna BINARY]
#          [--export-with BINARY] [--keep DIR]
# --export-with: the lucerna that exports the scene (default --lucerna's), for a built-in scene
# that another build has; --keep DIR: the exported files stay there.
# Defaults: eyelight, builtin:atrium, 1280x720, 2 threads, spp 16, depth 6, N 5,
# build/release/apps/cli/lucerna.
set -euo pipefail

mode=eyelight scene=builtin:atrium size=1280x720 threads=2 spp=16 depth=6 n=5 keep=
lucerna=build/release/apps/cli/lucerna exporter=
while (($#)); do
  case $1 in
    --mode) mode=$2; shift 2 ;;
    --scene) scene=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    --depth) depth=$2; shift 2 ;;
    -n) n=$2; shift 2 ;;
    --lucerna) lucerna=$2; shift 2 ;;
    --export-with) exporter=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    -h|--help) sed -n '2,31p' "$0"; exit 0 ;;
    *) echo "embree_peers.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case $mode in eyelight) peer=viewer ;; path) peer=pathtracer ;;
  *) echo "embree_peers.sh: --mode must be eyelight or path, got '$mode'" >&2; exit 2 ;;
esac
if ! command -v "$peer" >/dev/null; then
  echo "embree_peers.sh: Embree's '$peer' tutorial is not installed: it comes with Debian's" \
       "embree-tools (apt-get install embree-tools), a measuring aid only" >&2
  exit 1
fi
[[ -x $lucerna ]] || { echo "embree_peers.sh: no lucerna binary at '$lucerna' (--lucerna)" >&2; exit 1; }
[[ $size =~ ^([0-9]+)x([0-9]+)$ ]] || { echo "embree_peers.sh: --size WxH, got '$size'" >&2; exit 2; }
width=${BASH_REMATCH[1]} height=${BASH_REMATCH[2]}

work=${keep:-$(mktemp -d)}
mkdir -p "$work"
[[ -n $keep ]] || trap 'rm -rf "$work"' EXIT
"${exporter:-$lucerna}" export "$scene" -o "$work/scene.toml" >/dev/null 2>&1 ||
  { echo "embree_peers.sh: lucerna export $scene failed" >&2; exit 1; }

# scene.toml → world.obj + world.mtl (Embree), flat.toml (Lucerna, eyelight), camera.args and
# lights.args (Embree's options).
python3 - "$work" "$mode" <<'PY'
import re, sys, tomllib, pathlib
work, mode = pathlib.Path(sys.argv[1]), sys.argv[2]
text = (work / "scene.toml").read_text()
s = tomllib.loads(text)
cams = s.get("cameras", [])
cam = cams[s.get("active_camera", 0)] if cams else None
if cam is None:
    sys.exit("embree_peers.sh: the scene has no camera")
v = lambda a: " ".join(f"{x:.9g}" for x in a)
(work / "camera.args").write_text(
    f"--vp {v(cam['eye'])} --vi {v(cam['target'])} --vu {v(cam['up'])} --fov {cam['fov']:.9g}\n")
lights = []
for l in s.get("lights", []):
    pos = l.get("position")
    if pos is None:
        continue
    c = [x * l.get("intensity", 1.0) for x in l.get("diffuse", [1, 1, 1])]
    lights.append(f"--pointlight {v(pos)} {v(c)}")
(work / "lights.args").write_text(" ".join(lights) + "\n")
mtl, out = [], ["mtllib world.mtl"]
for m in s.get("materials", []):
    kd = m.get("diffuse", [0.8, 0.8, 0.8])
    mtl += [f"newmtl {m['name']}", f"Kd {v(kd)}", f"Ka 0 0 0", f"Ks 0 0 0", ""]
base = 0
for o in s.get("objects", []):
    m = o.get("matrix", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
    vs, fs = [], []
    for line in (work / o["mesh"]).read_text().splitlines():
        if line.startswith("v "):
            x, y, z = map(float, line.split()[1:4])
            vs.append([m[r * 4] * x + m[r * 4 + 1] * y + m[r * 4 + 2] * z + m[r * 4 + 3]
                       for r in range(3)])
        elif line.startswith("f "):
            fs.append([int(t.split("/")[0]) for t in line.split()[1:]])
    out.append(f"o {o.get('name', 'object')}")
    if o.get("material"):
        out.append(f"usemtl {o['material']}")
    out += [f"v {v(p)}" for p in vs]
    out += ["f " + " ".join(str(base + i) for i in f) for f in fs]
    base += len(vs)
(work / "world.obj").write_text("\n".join(out) + "\n")
(work / "world.mtl").write_text("\n".join(mtl) + "\n")
# Lucerna's scene for eyelight: no lights, nothing mirrored or transmitted.
kept, skipping = [], False
for line in text.splitlines():
    if line.startswith("["):  # a table header (values' arrays never start a line)
        skipping = line.strip() == "[[lights]]"
    if not skipping:
        kept.append(line)
flat = "\n".join(kept) + "\n"
flat = re.sub(r"(?m)^reflectivity = .*$", "reflectivity = 0", flat)
flat = re.sub(r"(?m)^opacity = .*$", "opacity = 1", flat)
(work / "flat.toml").write_text(flat)
PY

read -r -a camera <"$work/camera.args"
read -r -a lights <"$work/lights.args"
if [[ $mode == eyelight ]]; then
  peer_cmd=(viewer -i "$work/world.obj" "${camera[@]}" --righthanded --size "$width" "$height"
            --threads "$threads" --shader eyelight --benchmark 1 3)
  lucerna_cmd=("$lucerna" bench frame "$work/flat.toml" --method whitted --spp 1
               --size "$size" --threads "$threads" --frames 1 --json "$work/lucerna.json")
else
  peer_cmd=(pathtracer -i "$work/world.obj" "${camera[@]}" "${lights[@]}" --righthanded
            --size "$width" "$height" --threads "$threads" --spp "$spp"
            --max-path-length $((depth + 1)) --benchmark 1 3)
  lucerna_cmd=("$lucerna" bench frame "$work/scene.toml" --method path --spp "$spp"
               --max-depth "$depth" --size "$size" --threads "$threads" --frames 1
               --json "$work/lucerna.json")
fi
echo "embree:  ${peer_cmd[*]}"
echo "lucerna: ${lucerna_cmd[*]}"

median() { sort -g | awk '{a[NR] = $1} END {if (NR == 0) print "nan";
  else if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
embree_ms=() lucerna_ms=() lucerna_error=
for ((i = 1; i <= n; ++i)); do
  fps=$("${peer_cmd[@]}" 2>&1 | awk '/^BENCHMARK_RENDER_AVG /{print $2}')
  [[ -n $fps ]] || { echo "embree_peers.sh: $peer printed no BENCHMARK_RENDER_AVG" >&2; exit 1; }
  embree_ms+=("$(awk -v f="$fps" 'BEGIN {printf "%.3f", 1000 / f}')")
  last=failed
  if [[ -z $lucerna_error ]]; then
    if log=$("${lucerna_cmd[@]}" 2>&1); then
      last=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["passes_median_ms"]["trace"])' "$work/lucerna.json")
      lucerna_ms+=("$last")
    else
      lucerna_error=$log
    fi
  fi
  echo "run $i: embree ${embree_ms[-1]} ms  lucerna $last ms"
done
e=$(printf '%s\n' "${embree_ms[@]}" | median)
echo "embree $peer ($mode): median $e ms per frame over $n runs"
if [[ -n $lucerna_error ]]; then
  echo "lucerna: failed: $lucerna_error"
  exit 0
fi
l=$(printf '%s\n' "${lucerna_ms[@]}" | median)
echo "lucerna ($mode): median $l ms trace pass over $n runs"
awk -v l="$l" -v e="$e" 'BEGIN {printf "ratio lucerna / embree: %.2f\n", l / e}'
