#!/usr/bin/env python3
"""Open `oaca paper`'s report.html in headless Chromium, as a reader would, and check it.

    scripts/check_report.py REPORT.html [--screenshot OUT.png] [--chromium PATH]

Checks that
- the page refers to nothing outside itself: every src/href is a data: URL or a
  fragment, and no CSS url() (read from the file, then again from the loaded DOM);
- the page loads and its scripts run (a copy of it, with a check script added before
  </body>, is loaded with --dump-dom; the script writes its findings into the DOM);
- every figure (img) decodes and has a non-zero natural size;
- the browser fetched no resource at all (Resource Timing lists none);
- it has as many tables and figures as the file (the parser lost none).

Then takes a screenshot of the unmodified page, the whole page tall (--screenshot,
default: report.png beside the report). Exit 0: pass, 1: a check failed, 2: Chromium
missing or not working. Python 3 standard library only.
"""

import argparse
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
]
WIDTH = 1200
# The DOM pass: virtual time per try, and tries.
BUDGET_MS = 30000
ATTEMPTS = 3
# Chromium draws at most this many pixels in one screenshot dimension.
MAX_HEIGHT = 16384

CHECK = """<script>
(async () => {
  const out = {images: [], bad: [], external: [], fetched: [], tables: 0, height: 0};
  const imgs = Array.from(document.images);
  await Promise.all(imgs.map((img, i) => img.decode().then(
    () => {
      out.images.push([img.naturalWidth, img.naturalHeight]);
      if (!(img.naturalWidth > 0 && img.naturalHeight > 0))
        out.bad.push(`figure ${i + 1}: natural size ${img.naturalWidth}x${img.naturalHeight}`);
    },
    (e) => out.bad.push(`figure ${i + 1} (${(img.alt || '').slice(0, 40)}): does not decode: ${e}`))));
  for (const el of document.querySelectorAll('[src], [href]')) {
    for (const a of ['src', 'href']) {
      const v = el.getAttribute(a);
      if (v !== null && !v.startsWith('data:') && !v.startsWith('#'))
        out.external.push(`<${el.tagName.toLowerCase()} ${a}="${v.slice(0, 80)}">`);
    }
  }
  for (const sheet of document.styleSheets)
    for (const rule of sheet.cssRules)
      if (/url\\((?!\\s*['"]?data:)/.test(rule.cssText)) out.external.push(rule.cssText.slice(0, 80));
  out.fetched = performance.getEntriesByType('resource')
    .map((e) => e.name).filter((n) => !n.startsWith('data:')).map((n) => n.slice(0, 80));
  out.tables = document.querySelectorAll('table').length;
  out.headings = document.querySelectorAll('h1, h2, h3').length;
  out.height = document.documentElement.scrollHeight;
  const pre = document.createElement('pre');
  pre.id = 'oaca-check';
  pre.textContent = 'OACA-CHECK' + JSON.stringify(out) + 'OACA-CHECK';
  document.body.appendChild(pre);
})();
</script>
"""


def chromium(binary, profile, *args, timeout=120):
    cmd = [binary, *FLAGS, f"--user-data-dir={profile}", *args]
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired) as e:
        print(f"check_report: cannot run {cmd[0]}: {e}", file=sys.stderr)
        sys.exit(2)


def static_refs(text):
    """References to other files or addresses in the HTML text."""
    refs = []
    for m in re.finditer(r"""\b(src|href)\s*=\s*("[^"]*"|'[^']*'|[^\s>]+)""", text):
        value = m.group(2).strip("\"'")
        if not value.startswith(("data:", "#")):
            refs.append(f'{m.group(1)}="{value[:80]}"')
    for m in re.finditer(r"url\(\s*([^)]*)\)", text):
        if not m.group(1).strip("\"' ").startswith("data:"):
            refs.append(f"url({m.group(1)[:80]})")
    return refs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report", type=Path)
    ap.add_argument("--screenshot", type=Path)
    ap.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = ap.parse_args()
    report = args.report.resolve()
    shot = (args.screenshot or report.with_name("report.png")).resolve()
    if not os.access(args.chromium, os.X_OK):
        print(f"check_report: no Chromium at {args.chromium} (apt-get install chromium)", file=sys.stderr)
        return 2
    text = report.read_text(encoding="utf-8")
    failures = [f"refers outside the page: {r}" for r in static_refs(text)]
    n_img = len(re.findall(r"<img\b", text))
    n_table = len(re.findall(r"<table\b", text))
    if "</body>" not in text:
        failures.append("no </body>")

    with tempfile.TemporaryDirectory(prefix="oaca-report-check-") as tmp:
        tmp = Path(tmp)
        probe = tmp / "probe.html"
        probe.write_text(text.replace("</body>", CHECK + "</body>", 1), encoding="utf-8")
        # The figures decode on the browser's own threads, outside its virtual time, so
        # --dump-dom may come before the check script's end: seen once in five runs with a
        # 5 s budget. A longer budget and a fresh try make that a non-event; a page that
        # never finishes still fails.
        for attempt in range(1, ATTEMPTS + 1):
            run = chromium(args.chromium, tmp / f"profile-dom-{attempt}", "--dump-dom",
                           f"--virtual-time-budget={BUDGET_MS}", probe.as_uri())
            if run.returncode != 0:
                print(f"check_report: Chromium exited {run.returncode}; stderr:\n"
                      f"{run.stderr[-3000:]}", file=sys.stderr)
                return 2
            m = re.search(r'<pre id="oaca-check">OACA-CHECK(.*?)OACA-CHECK</pre>',
                          run.stdout, re.S)
            if m:
                break
        found = {"images": [], "bad": [], "external": [], "fetched": [], "tables": 0,
                 "headings": 0, "height": 0}
        if m:
            found = json.loads(html.unescape(m.group(1)))
        else:
            failures.append(f"the page did not finish loading and running the check in "
                            f"{ATTEMPTS} tries of {BUDGET_MS / 1000:g} s of virtual time "
                            f"(a resource that never loads?)")
        failures += found["bad"]
        failures += [f"refers outside the page: {r}" for r in found["external"]]
        failures += [f"fetched: {r}" for r in found["fetched"]]
        if len(found["images"]) + len(found["bad"]) != n_img or n_img == 0:
            failures.append(f"{n_img} <img> in the file, {len(found['images'])} decoded")
        if found["tables"] != n_table or n_table == 0:
            failures.append(f"{n_table} <table> in the file, {found['tables']} in the DOM")

        height = max(600, min(int(found["height"]) or MAX_HEIGHT, MAX_HEIGHT))
        shot.parent.mkdir(parents=True, exist_ok=True)
        run = chromium(args.chromium, tmp / "profile-shot", f"--screenshot={shot}",
                       f"--window-size={WIDTH},{height}", report.as_uri())
        ok_shot = run.returncode == 0 and shot.is_file() and shot.stat().st_size > 0
        if not ok_shot:
            failures.append(f"no screenshot (Chromium exited {run.returncode}): {run.stderr[-1000:]}")

    sizes = ", ".join(f"{w}x{h}" for w, h in found["images"])
    print(f"{report}: opened in {args.chromium}; {len(found['images'])}/{n_img} figures decode "
          f"({sizes}); {found['tables']} tables, {found['headings']} headings; "
          f"{len(found['external']) + len(found['fetched'])} external references or fetches")
    if ok_shot:
        print(f"screenshot: {shot} ({WIDTH}x{height} px of {found['height']})")
    for f in failures:
        print(f"FAIL: {f}")
    print("report check: " + ("passed" if not failures else f"{len(failures)} problems"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
