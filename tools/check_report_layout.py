"""Check a campaign report in a real browser: every figure and table fits the page width.

    python tools/check_report_layout.py DIR/report.html [--width 1280] [--screenshot F.png]

Headless Chromium (Debian's ``chromium``; ``apt-get install chromium``) loads a copy of
the page with a small script that, once the page and its figures have loaded, measures
the page and each figure and table as laid out in a window ``--width`` pixels wide. It
prints one JSON object on the last line and exits 1 when anything sticks out past the
window's right edge (or a figure did not load), 2 when no browser is found.
"""

from __future__ import annotations

import argparse
import html
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

PROBE = """<script>
window.addEventListener('load', function () {
  var w = document.documentElement.clientWidth, out = {window: w,
    page: document.documentElement.scrollWidth, items: []};
  document.querySelectorAll('img, table').forEach(function (e) {
    var r = e.getBoundingClientRect();
    out.items.push({tag: e.tagName.toLowerCase(), src: e.getAttribute('src') || '',
      right: Math.round(r.right), width: Math.round(r.width),
      loaded: e.tagName !== 'IMG' || (e.complete && e.naturalWidth > 0)});
  });
  var pre = document.createElement('pre'); pre.id = 'layout-check';
  pre.textContent = JSON.stringify(out); document.body.appendChild(pre);
});
</script>"""

BROWSERS = ("chromium", "chromium-browser", "google-chrome")


def measure(page: Path, width: int, screenshot: Path | None) -> dict[str, object]:
    browser = next((b for b in BROWSERS if shutil.which(b)), None)
    if browser is None:
        print(f"check_report_layout: no browser found ({', '.join(BROWSERS)});"
              " apt-get install chromium", file=sys.stderr)
        sys.exit(2)
    text = page.read_text()
    with tempfile.TemporaryDirectory() as tmp:
        probe = page.parent / f".layout-check-{Path(tmp).name}.html"
        probe.write_text(text.replace("</body>", PROBE + "</body>"))
        common = [browser, "--headless", "--no-sandbox", "--disable-gpu",
                  f"--user-data-dir={tmp}", f"--window-size={width},900",
                  "--virtual-time-budget=10000", "--hide-scrollbars"]
        try:
            dom = subprocess.run([*common, "--dump-dom", probe.as_uri()], capture_output=True,
                                 text=True, timeout=120, check=True).stdout
            if screenshot is not None:
                subprocess.run([*common, f"--screenshot={screenshot.resolve()}",
                                page.resolve().as_uri()], capture_output=True, timeout=120,
                               check=True)
        finally:
            probe.unlink()
    m = re.search(r"<pre id=\"layout-check\">(.*?)</pre>", dom, re.S)
    if m is None:
        print("check_report_layout: the page's measurements did not come back",
              file=sys.stderr)
        sys.exit(1)
    result: dict[str, object] = json.loads(html.unescape(m.group(1)))
    return result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("page", type=Path)
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--screenshot", type=Path)
    args = ap.parse_args()
    if not args.page.is_file():
        print(f"check_report_layout: no such page: {args.page}", file=sys.stderr)
        return 2
    res = measure(args.page, args.width, args.screenshot)
    win = int(str(res["window"]))
    items = res["items"]
    assert isinstance(items, list)
    over = [i for i in items if i["right"] > win or not i["loaded"]]
    res.update(overflowing=over, ok=not over and int(str(res["page"])) <= win)
    for i in over:
        print(f"{i['tag']} {i['src']}: right edge at {i['right']} px of {win}"
              + ("" if i["loaded"] else " (did not load)"), file=sys.stderr)
    print(json.dumps(res))
    return 0 if res["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
