"""report.html and summary.html in headless Chromium (Debian's `chromium`: `make browser`, which
`make test` and so .ci/run run first, installs it).

Each page is opened as a file, as a student or TA opens it, with a checking script appended to
a copy: after the load event it lists every image that did not decode, every element whose box
ends right of the viewport (outside a scrollable container) and every clipped box, then writes
the findings into the DOM, which `chromium --dump-dom` prints.
"""
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# One worker (xdist) runs the file: its module fixture is built once, and one Chromium runs at a time.
pytestmark = [pytest.mark.skipif(CHROMIUM is None and not os.environ.get("CI"),
                                 reason="chromium is not installed (make browser)"),
              pytest.mark.xdist_group("browser")]

CHECK_SCRIPT = """<script>
window.addEventListener("load", () => {
  const width = document.documentElement.clientWidth;
  const scrolls = el => {
    for (let p = el.parentElement; p && p !== document.body; p = p.parentElement) {
      const o = getComputedStyle(p).overflowX;
      if (o === "auto" || o === "scroll") return true;
    }
    return false;
  };
  const label = el => el.tagName.toLowerCase() + (el.className && el.className.baseVal === undefined
      ? "." + el.className : "") + (el.id ? "#" + el.id : "");
  const images = [...document.images].map(img => ({
    alt: img.alt, loaded: img.complete && img.naturalWidth > 0,
    shown: img.getBoundingClientRect().width > 0 || img.closest("details:not([open])") !== null}));
  const outside = [], clipped = [];
  for (const el of document.body.querySelectorAll("*")) {
    const box = el.getBoundingClientRect();
    if (box.width === 0 && box.height === 0) continue;   // not rendered (a closed <details>)
    if (box.right > width + 1 && !scrolls(el)) outside.push(label(el));
    const style = getComputedStyle(el);
    if ((style.overflowX === "hidden" || style.overflowX === "clip") && el.scrollWidth > el.clientWidth + 1)
      clipped.push(label(el));
  }
  const wraps = [...document.querySelectorAll(".wrap")].filter(w => w.scrollWidth > w.clientWidth + 1).length;
  const svgs = [...document.querySelectorAll("svg")].map(s => s.getBoundingClientRect().width);
  const pre = document.createElement("pre");
  pre.id = "robograde-check";
  pre.textContent = JSON.stringify({images, outside, clipped, wraps, svgs, width,
                                    pageWidth: document.documentElement.scrollWidth});
  document.body.appendChild(pre);
});
</script>"""


def inspect_page(page, tmp_path, width):
    """Open a copy of `page` (with the checking script) in headless Chromium at `width` px."""
    copy = tmp_path / f"check-{width}-{page.parent.name}-{page.name}"
    copy.write_text(page.read_text().replace("</body>", CHECK_SCRIPT + "</body>"))
    run = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
         "--hide-scrollbars", f"--window-size={width},1000", "--virtual-time-budget=10000",
         "--dump-dom", copy.as_uri()],
        capture_output=True, text=True, timeout=120)
    found = re.search(r'<pre id="robograde-check">(.*?)</pre>', run.stdout, re.S)
    assert found, f"chromium printed no findings: {run.stderr[-800:]}"
    text = found.group(1).replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")
    return json.loads(text)


@pytest.fixture(scope="module")
def graded_class(tmp_path_factory):
    """A real ik batch: a partly wrong, a crashing and a copied submission, and one whose name
    is long and full of HTML: its reports (with real figures) and the class summary."""
    tmp = tmp_path_factory.mktemp("browser")
    folder = tmp / "class"
    partly_wrong, crashing = ROOT / "tests" / "partly_wrong_ik", ROOT / "examples" / "ik" / "crashing"
    for source, name in [(partly_wrong, "partly_wrong"), (crashing, "crashing"),
                         (partly_wrong, 'a_very_long_name_<b>&"quoted"_' + "x" * 60)]:
        shutil.copytree(source, folder / name)
    out = tmp / "out"
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", "ik", str(folder),
                          "--out", str(out), "--jobs", "2"], capture_output=True, text=True,
                         cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=900)
    assert run.returncode == 0, run.stderr
    return out


@pytest.mark.parametrize("width", [1280, 420])
def test_report_images_load_and_nothing_is_cut_off(graded_class, tmp_path, width):
    found = inspect_page(graded_class / "partly_wrong" / "report.html", tmp_path, width)
    grading = json.loads((graded_class / "partly_wrong" / "grading.json").read_text())
    pictured = [e for e in grading["scenarios"] if not e["hidden"] or e["score"] < e["points"]]
    assert len(pictured) >= 8 and len(found["images"]) >= len(pictured)   # public, and hidden that lost
    assert all(image["loaded"] and image["shown"] for image in found["images"]), found["images"]
    assert found["outside"] == [] and found["clipped"] == []
    assert found["pageWidth"] <= found["width"]


@pytest.mark.parametrize("width", [1280, 420])
def test_summary_renders_whole_at_desktop_and_phone_width(graded_class, tmp_path, width):
    found = inspect_page(graded_class / "summary.html", tmp_path, width)
    assert found["outside"] == [] and found["clipped"] == []
    assert found["pageWidth"] <= found["width"]
    assert found["svgs"] and all(w > 100 for w in found["svgs"])   # the histogram is drawn
    if width == 1280:
        assert found["wraps"] == 0     # every table fits a desktop screen without scrolling


def test_summary_links_open_the_reports_of_odd_names(graded_class):
    text = (graded_class / "summary.html").read_text()
    links = set(re.findall(r'href="([^"]+)"', text))
    assert len(links) == 3
    for link in links:
        assert (graded_class / unquote(link)).is_file(), link
    assert "<b>&" not in text            # the name is escaped, never markup
