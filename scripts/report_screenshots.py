#!/usr/bin/env python3
"""Takes the report page's screenshots for README.md and docs/images/ in headless Chromium.

usage: scripts/report_screenshots.py REPORT_DIR OUT_DIR

REPORT_DIR is a `stencilref validate scenes --out REPORT_DIR` report (the bundled scenes).
Writes report-list.png (the list, 1440 x 900), report-detail.png (teapot's naive variant side
by side, regions marked), report-zoom.png (the same at its worst pixel, 1440 x 900) and
report-narrow.png (the list filtered to "teapot", 800 x 900). Needs chromium, chromedriver and
python3-selenium.
"""

import json
import os
import shutil
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    folder, out = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    with open(os.path.join(folder, "report.json")) as f:
        rows = json.load(f)["rows"]
    naive = next(i for i, r in enumerate(rows) if r["scene"] == "teapot" and r["variant"] == "naive")
    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--disable-background-networking", "--hide-scrollbars", "--window-size=1440,900"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
    page = "file://" + folder + "/index.html"

    def settle():
        time.sleep(1.0)

    try:
        driver.get(page)
        settle()
        driver.save_screenshot(os.path.join(out, "report-list.png"))
        driver.get(page + "#row=%d" % naive)
        settle()
        driver.save_screenshot(os.path.join(out, "report-detail.png"))
        ActionChains(driver).send_keys("w").perform()
        settle()
        driver.save_screenshot(os.path.join(out, "report-zoom.png"))
        driver.set_window_size(800, 900)
        driver.get(page)
        driver.execute_script("const t = document.getElementById('f-text'); t.value = 'teapot';"
                              "t.dispatchEvent(new Event('input'))")
        settle()
        driver.save_screenshot(os.path.join(out, "report-narrow.png"))
    finally:
        driver.quit()


if __name__ == "__main__":
    main()
