#!/usr/bin/env bash
# Test of `ibsweep report` in a real browser (issue 18): Debian's chromium, headless.
#
# Runs a tiny 4-case sweep, writes its report.html, then loads the page three ways:
#  1. with a small check script injected at the top of <head> (a copy of the page, the
#     report itself has no script): it records every error event (script errors and
#     resources that fail, captured) and console.error call, checks at the load event that
#     every <img> decoded (naturalWidth > 0), and writes the results into the DOM; `--dump-dom` prints it. The test
#     asserts no error, every image decoded with naturalWidth > 0, and every section there;
#  2. the original page with chromium's console logging on: no console error line;
#  3. a screenshot of the original page: its pixel variance must be above a threshold
#     (a blank or one-colour page fails).
#
# Runs only as root with CI set (it installs a system package); elsewhere it prints why it
# skipped and exits 0. REPORT_TEST_KEEP=1 keeps the temporary directory.
set -euo pipefail

skip() {
  echo "test_report_browser: SKIPPED: $*"
  exit 0
}
[ "$(id -u)" = 0 ] || skip "not root (installs Debian's chromium)"
[ -n "${CI:-}" ] || skip "CI is not set (this test installs a system package; run as root with CI=1)"
command -v apt-get >/dev/null || skip "no apt-get (needs Debian's chromium package)"

ROOT=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d /tmp/ibsweep-report-test.XXXXXX)
cleanup() {
  local rc=$?
  if [ "$rc" != 0 ]; then
    echo "test_report_browser: FAILED (exit $rc); files kept in $W"
  elif [ -n "${REPORT_TEST_KEEP:-}" ]; then
    echo "test_report_browser: files kept in $W"
  else
    rm -rf "$W"
  fi
  exit "$rc"
}
trap cleanup EXIT

if ! command -v chromium >/dev/null; then
  apt-get update -q >"$W/apt.log" 2>&1 || { cat "$W/apt.log"; exit 1; }
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium \
    >>"$W/apt.log" 2>&1 || { tail -n 40 "$W/apt.log"; exit 1; }
fi
echo "test_report_browser: $(chromium --version 2>/dev/null || echo chromium)"

(cd "$ROOT" && cargo build --quiet)
IBSWEEP="$ROOT/target/debug/ibsweep"
cat >"$W/tiny.toml" <<'TOML'
scene = "two_filaments_shear"
[params]
nx = 64
ny = 16
N = 10
kernel = "peskin"
kernel_sigma = 0.0
spacing_filter = 8.0
scheme = "implicit_cn"
dt = 2.0e-4
t_end = 0.2
[axes]
L = [0.2, 0.3]
Kb = [0.1, 1.0]
TOML
"$IBSWEEP" run "$W/tiny.toml" --out "$W/run" --jobs 2 >"$W/run.log" 2>&1 || { cat "$W/run.log"; exit 1; }
"$IBSWEEP" report "$W/run" --out "$W/report.html"

# Browser flags: root needs --no-sandbox; no GPU in CI; fixed window for the screenshot.
CHROME=(chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run
  --disable-extensions --window-size=1300,2400)

# ---- 1. errors, images and sections, recorded by an injected script --------------------
cat >"$W/check.js" <<'JS'
<script>
(function () {
  var errors = [];
  window.addEventListener('error', function (e) {
    var t = e.target && e.target !== window ? (e.target.tagName + ' ' + (e.target.src || '').slice(0, 40)) : '';
    errors.push('error event: ' + (e.message || t));
  }, true);
  var origError = console.error;
  console.error = function () { errors.push('console.error: ' + Array.from(arguments).join(' ')); origError.apply(console, arguments); };
  window.addEventListener('load', function () {
    // At the load event every image has loaded or failed: naturalWidth 0 means undecodable.
    var imgs = Array.from(document.images);
    var broken = imgs.filter(function (img) { return !(img.complete && img.naturalWidth > 0); }).length;
    var sections = Array.from(document.querySelectorAll('section')).map(function (s) { return s.id; }).join(',');
    var out = document.createElement('pre');
    out.id = 'browser-check';
    out.textContent = 'CHECK images=' + imgs.length + ' broken=' + broken + ' errors=' + errors.length +
      ' sections=' + sections + (errors.length ? ' first=' + errors[0] : '');
    document.body.appendChild(out);
  });
})();
</script>
JS
python3 - "$W/report.html" "$W/check.js" "$W/checked.html" <<'PY'
import sys

html, js = (open(p, encoding="utf-8").read() for p in sys.argv[1:3])
assert "<head>" in html, "report.html has no <head>"
open(sys.argv[3], "w", encoding="utf-8").write(html.replace("<head>", "<head>\n" + js, 1))
PY
"${CHROME[@]}" --virtual-time-budget=10000 --dump-dom "file://$W/checked.html" >"$W/dom.html" 2>"$W/dom.log" ||
  { tail -n 20 "$W/dom.log"; exit 1; }
line=$(grep -o 'CHECK images=[0-9][^<]*' "$W/dom.html" || true)
echo "test_report_browser: $line"
[ -n "$line" ] || { tail -n 20 "$W/dom.log"; echo "test_report_browser: the check script did not report"; exit 1; }
images=$(sed -n 's/.*images=\([0-9]*\).*/\1/p' <<<"$line")
broken=$(sed -n 's/.*broken=\([0-9]*\).*/\1/p' <<<"$line")
errors=$(sed -n 's/.*errors=\([0-9]*\).*/\1/p' <<<"$line")
[ "$images" -ge 3 ] || { echo "test_report_browser: expected at least 3 embedded figures, got $images"; exit 1; }
[ "$broken" = 0 ] || { echo "test_report_browser: $broken of $images images did not decode"; exit 1; }
[ "$errors" = 0 ] || { echo "test_report_browser: $errors errors on the page"; exit 1; }
for s in sweep status time regime heatmaps convergence surrogate failures cases; do
  grep -q "sections=.*\b$s\b" <<<"$line" || { echo "test_report_browser: section $s missing"; exit 1; }
done

# ---- 2. the original page: no console message in chromium's own log ---------------------
"${CHROME[@]}" --enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom \
  "file://$W/report.html" >"$W/plain.html" 2>"$W/console.log" || { tail -n 20 "$W/console.log"; exit 1; }
# The report has no script of its own: any console message at all is a failure.
if grep -E ':CONSOLE|Failed to load resource' "$W/console.log"; then
  echo "test_report_browser: console errors (above)"
  exit 1
fi

# ---- 3. a screenshot that is not blank ---------------------------------------------------
(cd "$W" && "${CHROME[@]}" --virtual-time-budget=5000 --screenshot="$W/shot.png" "file://$W/report.html" \
  >"$W/shot.log" 2>&1) || { tail -n 20 "$W/shot.log"; exit 1; }
[ -s "$W/shot.png" ] || { tail -n 20 "$W/shot.log"; echo "test_report_browser: no screenshot"; exit 1; }
python3 - "$W/shot.png" <<'PY'
import struct, sys, zlib

# A small PNG reader (8-bit RGB/RGBA, non-interlaced: what chromium writes), no PIL needed.
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "screenshot is not a PNG"
pos, idat, w = 8, b"", 0
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
        assert depth == 8 and ctype in (2, 6) and interlace == 0, f"unexpected PNG format {depth}/{ctype}"
        bpp = 3 if ctype == 2 else 4
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
raw = zlib.decompress(idat)
stride = w * bpp
prev = bytearray(stride)
grey = []
for y in range(h):
    f = raw[y * (stride + 1)]
    line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b = prev[i]
        c = prev[i - bpp] if i >= bpp else 0
        if f == 1:
            line[i] = (line[i] + a) & 255
        elif f == 2:
            line[i] = (line[i] + b) & 255
        elif f == 3:
            line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    prev = line
    if y % 4 == 0:  # every 4th row and column is plenty for a variance
        grey.extend((line[i] + line[i + 1] + line[i + 2]) / 3 for i in range(0, stride, 4 * bpp))
mean = sum(grey) / len(grey)
var = sum((g - mean) ** 2 for g in grey) / len(grey)
dark = sum(g < 128 for g in grey) / len(grey)
print(f"test_report_browser: screenshot {w}×{h}, grey mean {mean:.1f}, variance {var:.1f}, dark fraction {dark:.3f}")
if var < 200:
    sys.exit(f"test_report_browser: the screenshot looks blank (variance {var:.1f} < 200)")
PY
echo "test_report_browser: PASSED"
