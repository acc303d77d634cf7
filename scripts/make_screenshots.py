"""Writes results/viewer/SCENARIO.png for every shipped scenario: the run, its replay served by
kinstack.viewer, and a screenshot of headless Chromium at 60 % of the run.

    .venv/bin/python scripts/make_screenshots.py [NAME ...]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "viewer"
sys.path.insert(0, str(ROOT / "tests" / "python"))

import browser  # noqa: E402
from PIL import Image  # noqa: E402

from kinstack import runner, scenario, viewer  # noqa: E402


def main(names):
    for name in names or scenario.list_scenarios():
        with tempfile.TemporaryDirectory() as out:
            _, summary = runner.run(name, out_dir=out, plots=False)
            v = viewer.view(out, port=0, block=False)
            driver = browser.chrome(1200, 750)
            try:
                driver.get(v.url)
                browser.wait_for(driver, lambda img: img.std() > 10)
                v.set_time(0.6 * summary["duration"])
                time.sleep(4.0)
                Image.fromarray(browser.screenshot(driver)).save(OUT / f"{name}.png", optimize=True)
                print(f"wrote {OUT / name}.png")
            finally:
                driver.quit()
                v.server.stop()


if __name__ == "__main__":
    main(sys.argv[1:])
