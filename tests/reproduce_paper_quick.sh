#!/usr/bin/env bash
# Smoke test of the paper reproduction: runs `scripts/reproduce_paper.sh --quick` into a temporary
# folder and checks that every figure's data file and picture exists and is not empty, that
# paper_summary.json is valid JSON with the figures' numbers, and that index.html shows every
# picture and links only relative paths to existing files.
#
#   bash tests/reproduce_paper_quick.sh        (from the repository root, or anywhere)
#
# Exit 0 all checks pass, 1 a check failed, 77 /usr/bin/python3 has no numpy or matplotlib
# (CTest SKIP_RETURN_CODE). KEEP=1 keeps the temporary folder and prints its path.
set -uo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
PY=/usr/bin/python3

if ! "$PY" -c 'import numpy, matplotlib' 2>/dev/null; then
    echo "SKIP: $PY has no numpy or matplotlib" >&2
    exit 77
fi

TMP="$(mktemp -d "${TMPDIR:-/tmp}/psos_paper_quick.XXXXXX")" || exit 1
if [ "${KEEP:-0}" = 1 ]; then
    echo "keeping $TMP"
else
    trap 'rm -rf "$TMP"' EXIT
fi
OUT="$TMP/paper"

FAIL=0
fail() { echo "FAIL: $*" >&2; FAIL=1; }

start=$(date +%s)
if ! bash "$ROOT/scripts/reproduce_paper.sh" --quick -o "$OUT" --jobs 2 > "$TMP/stdout.txt" 2>&1; then
    fail "scripts/reproduce_paper.sh --quick exited with an error"
    tail -n 40 "$TMP/stdout.txt" >&2
fi
echo "reproduce_paper.sh --quick took $(( $(date +%s) - start )) s"

for name in fig3a_shoulder_belt_force fig3b_lap_belt_force fig3c_head_acceleration \
            fig4_impact_speed fig5_occupant_size fig6_hysteresis; do
    for ext in png svg; do
        [ -s "$OUT/$name.$ext" ] || fail "$name.$ext missing or empty"
    done
done
for f in fig3_spread.csv fig3_cases.csv fig4.csv fig5.csv fig6_loops.csv; do
    if [ ! -s "$OUT/$f" ]; then
        fail "$f missing or empty"
    elif [ "$(wc -l < "$OUT/$f")" -lt 2 ]; then
        fail "$f has no data rows"
    fi
done
for f in paper_summary.json index.html; do
    [ -s "$OUT/$f" ] || fail "$f missing or empty"
done

# Contents: the summary's numbers and the page's links.
if [ -s "$OUT/paper_summary.json" ] && [ -s "$OUT/index.html" ]; then
    "$PY" - "$OUT" <<'EOF' || FAIL=1
import html, json, os, re, sys
out = sys.argv[1]
bad = []
s = json.load(open(os.path.join(out, "paper_summary.json"), encoding="utf-8"))
if s.get("mode") != "quick":
    bad.append("paper_summary.json: mode is not 'quick'")
hic = (s.get("fig3") or {}).get("hic36_range") or {}
if not all(isinstance(hic.get(k), (int, float)) for k in ("min", "max", "nominal")):
    bad.append("paper_summary.json: fig3 hic36_range incomplete")
for fid in ("fig4", "fig5"):
    if not (s.get(fid) or {}).get("viscous_minus_standard"):
        bad.append(f"paper_summary.json: {fid} has no standard/viscous comparison")
for belt in ("standard", "viscous"):
    e = ((s.get("fig6") or {}).get(belt) or {}).get("loop_energy_J")
    if not isinstance(e, (int, float)):
        bad.append(f"paper_summary.json: fig6 {belt} loop_energy_J missing")
if not s.get("claims"):
    bad.append("paper_summary.json: no claims")
text = open(os.path.join(out, "index.html"), encoding="utf-8").read()
refs = [html.unescape(r) for r in re.findall(r'(?:src|href)="([^"]*)"', text)]
for r in refs:
    if r.startswith("#"):
        continue
    if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", r) or r.startswith("/") or r.startswith("//"):
        bad.append(f"index.html: {r} is not a relative link")
    elif not os.path.isfile(os.path.join(out, r)):
        bad.append(f"index.html: {r} does not exist")
    elif os.path.getsize(os.path.join(out, r)) == 0:
        bad.append(f"index.html: {r} is empty")
imgs = set(re.findall(r'<img src="([^"]*)"', text))
for name in ("fig3a_shoulder_belt_force", "fig3b_lap_belt_force", "fig3c_head_acceleration",
             "fig4_impact_speed", "fig5_occupant_size", "fig6_hysteresis"):
    if f"{name}.png" not in imgs:
        bad.append(f"index.html does not show {name}.png")
for b in bad:
    print("FAIL: " + b, file=sys.stderr)
sys.exit(1 if bad else 0)
EOF
fi

if [ "$FAIL" = 0 ]; then
    echo "PASS: reproduce_paper.sh --quick wrote every figure, data file, summary and index.html"
fi
exit "$FAIL"
