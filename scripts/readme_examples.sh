#!/usr/bin/env bash
# The README's commands, run: every line of its ```sh blocks that starts with `ibsweep` or
# `cargo run` (a `\` continuation joined), in order, in a scratch folder that links the
# repository's results/, with `ibsweep` on PATH as the built binary (`cargo run --release --`
# is the same binary). The list is read from the README each time, not kept here.
#
# By default each command runs on a tiny case (--as-written: as the README has it):
#   * a sweep file `sweeps/NAME.toml` is a copy with each axis cut to its first two values
#     (linspace/logspace to their two ends), one `[[cases]]` entry, and t_end cut to 40 steps
#     of the case's dt (sample_dt to an eighth of that);
#   * `case` gets that t_end too (replacing the README's own --set t_end), `accuracy` --t-end 0.004 --samples 2,
#     `stability` --steps 20, `bench` one small grid, `bench --calibrate` its --smoke mode (a
#     few steps per run), into a scratch cache ($IBSWEEP_CALIBRATION), like `plan`'s probe.
# Exits non-zero at the first command that fails, naming it and showing its output's end.
# Usage: scripts/readme_examples.sh [--list] [--as-written] [--readme FILE]
#   IBSWEEP=path/to/ibsweep picks the binary (default target/release/ibsweep, built if absent).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
readme=$repo/README.md
list=false
tiny=true
while [ $# -gt 0 ]; do
  case "$1" in
    --list) list=true ;;
    --as-written) tiny=false ;;
    --readme) readme=$2; shift ;;
    *) echo "unknown option $1 (see the header of $0)" >&2; exit 2 ;;
  esac
  shift
done
commands=$(python3 - "$readme" <<'PY'
import sys
lines, block, cur = [], False, ""
for raw in open(sys.argv[1], encoding="utf-8"):
    line = raw.rstrip("\n")
    if line.strip().startswith("```"):
        block = line.strip() in ("```sh", "```bash", "```shell") and not block
        continue
    if not block:
        continue
    cur += line[:-1] + " " if line.endswith("\\") else line
    if line.endswith("\\"):
        continue
    cmd, cur = cur.strip(), ""
    if cmd.startswith("ibsweep ") or cmd == "ibsweep" or cmd.startswith("cargo run"):
        lines.append(cmd)
print("\n".join(lines))
PY
)
if [ -z "$commands" ]; then
  echo "no ibsweep or cargo run command in the sh blocks of $readme" >&2
  exit 1
fi
if $list; then
  printf '%s\n' "$commands"
  exit 0
fi
bin=${IBSWEEP:-$repo/target/release/ibsweep}
[ -x "$bin" ] || (cd "$repo" && cargo build --release)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ln -s "$repo/results" "$work/results"
mkdir "$work/bin" "$work/sweeps"
ln -s "$bin" "$work/bin/ibsweep"
export PATH="$work/bin:$PATH"
export IBSWEEP_CALIBRATION="$work/calibration.json"
if $tiny; then
  # the tiny copy of every sweep, made with the scenes' own dt
  "$bin" scenes --format json > "$work/scenes.json"
  python3 - "$repo/sweeps" "$work/sweeps" "$work/scenes.json" <<'PY'
import json, os, sys, tomllib
src, dst, scenes = sys.argv[1:4]
defaults = {s["name"]: {p["name"]: p["default"] for p in s["parameters"]}
            for s in json.load(open(scenes))["scenes"]}

def value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
    return repr(v)

def cut(v):
    if isinstance(v, list):
        return v[:2]
    if isinstance(v, dict):  # { linspace = [a, b, n] } / { logspace = … }
        return {k: [x[0], x[1], min(x[2], 2)] for k, x in v.items()}
    return v

for name in sorted(os.listdir(src)):
    if not name.endswith(".toml"):
        continue
    s = tomllib.load(open(os.path.join(src, name), "rb"))
    params = dict(s.get("params", {}))
    base = dict(defaults.get(s.get("scene"), {}))
    base.update(params)
    dt = float(base.get("dt", 1e-3))
    t_end = min(float(base.get("t_end", 1.0)), 40 * dt)
    params["t_end"] = t_end
    params["sample_dt"] = min(float(base.get("sample_dt", t_end)), t_end / 8)
    out = [f"{k} = {value(v)}" for k, v in s.items() if not isinstance(v, (dict, list))]
    out += ["[params]"] + [f"{k} = {value(v)}" for k, v in params.items()]
    out += ["[axes]"] + [f"{k} = {value(cut(v))}" for k, v in s.get("axes", {}).items()]
    for group, cols in s.get("zip", {}).items():
        out += [f"[zip.{group}]"] + [f"{k} = {value(cut(v))}" for k, v in cols.items()]
    for case in s.get("cases", [])[:1]:
        out += ["[[cases]]"] + [f"{k} = {value(v)}" for k, v in case.items()]
    open(os.path.join(dst, name), "w").write("\n".join(out) + "\n")
PY
else
  rmdir "$work/sweeps"
  ln -s "$repo/sweeps" "$work/sweeps"
fi

# The commands as run: `cargo run --release --` is the binary, the README's trailing `# …`
# remark dropped, and (tiny) an option the README gives replaced, one it lacks appended.
printf '%s\n' "$commands" > "$work/commands.txt"
runs=$(python3 - "$work/scenes.json" "$tiny" "$work/commands.txt" <<'PY'

import json, re, sys
scenes_file, tiny = sys.argv[1], sys.argv[2] == "true"
scenes = {}
if tiny:
    for s in json.load(open(scenes_file))["scenes"]:
        scenes[s["name"]] = {p["name"]: p["default"] for p in s["parameters"]}

def with_option(cmd, opt, val):
    pat = re.compile(rf"(^|\s){re.escape(opt)}(=|\s+)(\S+)")
    if val is None:  # a flag
        return cmd if re.search(rf"(^|\s){re.escape(opt)}(\s|$)", cmd) else f"{cmd} {opt}"
    if pat.search(cmd):
        return pat.sub(lambda m: f"{m.group(1)}{opt} {val}", cmd, count=1)
    return f"{cmd} {opt} {val}"

for cmd in open(sys.argv[3], encoding="utf-8").read().splitlines():
    cmd = re.sub(r"^cargo run( --release)? -- ", "ibsweep ", cmd)
    cmd = re.sub(r"\s+#(\s.*)?$", "", cmd)
    words = cmd.split()
    sub = words[1] if len(words) > 1 else ""
    if tiny and sub == "case" and len(words) > 2 and words[2] in scenes:
        t = 40 * float(scenes[words[2]]["dt"])
        # `case` refuses a key set twice: replace the README's own t_end/sample_dt
        for key, val in (("t_end", t), ("sample_dt", t / 8)):
            own = re.compile(rf"--set {key}=\S+")
            new = f"--set {key}={val:g}"
            cmd = own.sub(new, cmd, count=1) if own.search(cmd) else f"{cmd} {new}"
    elif tiny and sub == "accuracy":
        cmd = with_option(with_option(cmd, "--t-end", "0.004"), "--samples", "2")
    elif tiny and sub == "stability":
        cmd = with_option(cmd, "--steps", "20")
    elif tiny and sub == "bench" and "--calibrate" in words:
        cmd = with_option(cmd, "--smoke", None)
    elif tiny and sub == "bench":
        cmd = with_option(with_option(cmd, "--grids", "32x8"), "--seconds", "0.05")
    print(cmd)
PY
)

cd "$work"
n=0
total_start=$(date +%s)
while IFS= read -r run; do
  start=$(date +%s)
  if ! bash -c "$run" > "$work/last.log" 2>&1; then
    echo "FAILED: $run" >&2
    tail -20 "$work/last.log" >&2
    exit 1
  fi
  n=$((n + 1))
  echo "ok ($(( $(date +%s) - start )) s): $run"
done <<< "$runs"
echo "$n README commands ran ($($tiny && echo 'on tiny cases' || echo 'as written')) in $(( $(date +%s) - total_start )) s"
