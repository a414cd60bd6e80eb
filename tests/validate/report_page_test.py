#!/usr/bin/env python3
"""Drives the report page (validate/report/) in headless Chromium through chromedriver.

usage: report_page_test.py HOSTILE_DIR CAUGHT_DIR

HOSTILE_DIR holds the writer's page for tests/validate/sample_report.h's hostileReport() (an
error, a pass and a fail row, hostile strings everywhere); CAUGHT_DIR an all-pass report of 40
rows, three in four breakages caught as expected (report_browser_test.cpp writes both). Prints
"ok NAME" per check that holds and "FAIL NAME: why" per one that does not; exits 1 on any
failure. The checks compare the page with facts of the reports (their rows, the marked pixel at
402,233, the images' 640 x 480 size), not with the page's own output.
"""

import math
import shutil
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

HOSTILE = "</script><img src=x onerror=alert(1)> \"q\" 'a' & ]]> | new\nline"
WIDTH, HEIGHT = 640, 480  # the test images
WORST = (402, 233)  # the failing row's worst pixel (metrics.maxX, maxY)

failures = []
START = time.monotonic()


def check(name, ok, why=""):
    print("%6.1f s" % (time.monotonic() - START), file=sys.stderr, flush=True)
    if ok:
        print("ok " + name, flush=True)
    else:
        print("FAIL " + name + ": " + why, flush=True)
        failures.append(name)


def browser(width, height):
    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--disable-background-networking", "--disable-dev-shm-usage",
                 "--window-size=%d,%d" % (width, height), "--hide-scrollbars"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)


def js(driver, script, *args):
    return driver.execute_script(script, *args)


def open_page(driver, folder, hash_=""):
    driver.get("file://" + folder + "/index.html" + hash_)
    js(driver, "return document.readyState")


def wait_for(driver, expression, seconds=3.0):
    """The value of `expression` once it is truthy, or its last value after `seconds`."""
    end = time.monotonic() + seconds
    while True:
        value = js(driver, "return " + expression)
        if value or time.monotonic() > end:
            return value
        time.sleep(0.05)


def keys(driver, text):
    ActionChains(driver).send_keys(text).perform()
    time.sleep(0.05)


def wait_images(driver):
    """Waits until every image of the detail view has loaded (or 5 s have passed)."""
    for _ in range(100):
        if js(driver, "return Array.from(document.querySelectorAll('#d-stage img'))"
                      ".every(i => i.complete && i.naturalWidth > 0 && i.dataset.full)"):
            return
        time.sleep(0.05)


def image_state(driver, index=0):
    """The first image of pane `index`: its rect, its pane's rect and the scale it is drawn at."""
    return js(driver, """
        const view = document.querySelectorAll('#d-stage .view')[arguments[0]];
        const img = view.querySelector('img');
        const r = img.getBoundingClientRect(), v = view.getBoundingClientRect();
        return {left: r.left - v.left, top: r.top - v.top, width: r.width, height: r.height,
                vw: v.width, vh: v.height, vx: v.left, vy: v.top,
                scale: r.width / img.naturalWidth};""", index)


def all_rows(driver, expression):
    """[data-i, expression(t)] for every row the list shows, in list order: the list draws only
    the rows near the window, so this scrolls from the top to the bottom, half a window at a time,
    and also returns the most rows that were in the document at once."""
    js(driver, "window.scrollTo(0, 0)")
    seen, order, most = set(), [], 0
    while True:
        time.sleep(0.05)
        drawn = js(driver, "return Array.from(document.querySelectorAll('#rows-body .row'))"
                           ".map(t => [t.dataset.i, " + expression + "])")
        most = max(most, len(drawn))
        for i, value in drawn:
            if i not in seen:
                seen.add(i)
                order.append([i, value])
        if js(driver, "const d = document.documentElement;"
                      "return window.scrollY + innerHeight >= d.scrollHeight - 1"):
            break
        js(driver, "window.scrollBy(0, innerHeight / 2)")
    js(driver, "window.scrollTo(0, 0)")
    time.sleep(0.05)
    return order, most


def hostile_checks(driver, folder):
    driver.set_window_size(1440, 900)
    open_page(driver, folder)
    order = js(driver, "return Array.from(document.querySelectorAll('#rows-body .row'))"
                       ".map(t => t.className)")
    check("rows", len(order) == 3 and "s-fail" in order[0] and "s-error" in order[1]
          and "s-pass" in order[2], repr(order))

    names = js(driver, "return Array.from(document.querySelectorAll('#rows-body .scene b'))"
                       ".map(b => b.textContent)")
    injected = js(driver, "return document.querySelectorAll('img[src=\"x\"], [onerror]').length")
    check("hostile-text", injected == 0 and len(names) == 3
          and all(n.endswith(HOSTILE) for n in names), "%r, %d injected" % (names, injected))

    # The failing row's diff path ends in '"><script>alert(1)</script>.png': percent-encoded in
    # the URL, and the file loads.
    diff = js(driver, """
        const img = document.querySelector('#rows-body .row.s-fail img.t-diff');
        return new Promise(done => {
          const report = () => done([img.getAttribute('src'), img.naturalWidth]);
          if (img.complete) report(); else { img.onload = report; img.onerror = report; }
        });""")
    check("image-urls", diff[0].endswith("%22%3E%3Cscript%3Ealert(1)%3C/script%3E.thumb.png")
          and diff[1] == 160, repr(diff))

    error = js(driver, "return document.querySelector('#rows-body .row.s-error').textContent")
    check("error-row", "error: the row could not be run" in error
          and "expected 3 positive numbers" in error and "0 of 0" not in error
          and "∞" not in error, error)

    def shown():
        return js(driver, "return Array.from(document.querySelectorAll('#rows-body .row'))"
                          ".filter(t => !t.hidden).length")

    status = driver.find_element(By.ID, "f-status")
    status.send_keys("fail")
    js(driver, "arguments[0].value = 'fail'; arguments[0].dispatchEvent(new Event('change'))",
       status)
    one = shown()
    js(driver, "const s = document.getElementById('f-status'); s.value = '';"
               "s.dispatchEvent(new Event('change'))")
    text = driver.find_element(By.ID, "f-text")
    text.send_keys("teapot")
    teapot = shown()
    text.send_keys(Keys.ESCAPE)
    js(driver, "document.getElementById('f-clear').click()")
    check("filter", one == 1 and teapot == 1 and shown() == 3, "%d %d %d" % (one, teapot, shown()))

    driver.find_element(By.CSS_SELECTOR, "#counts button[data-kind=error]").click()
    errors = shown()
    driver.find_element(By.CSS_SELECTOR, "#counts button[data-kind=error]").click()
    check("count-filter", errors == 1 and shown() == 3, "%d then %d" % (errors, shown()))

    # Open the failing row with a click; Back closes the detail view, Forward opens it again.
    driver.find_element(By.CSS_SELECTOR, "#rows-body .row.s-fail .scene").click()
    opened = wait_for(driver, "!document.getElementById('detail').hidden && location.hash")
    driver.back()
    closed = wait_for(driver, "document.getElementById('detail').hidden && location.hash === ''")
    driver.forward()
    again = wait_for(driver, "!document.getElementById('detail').hidden")
    check("back-forward", opened == "#row=2" and closed and again,
          "%r %r %r" % (opened, closed, again))
    wait_images(driver)

    outside = []
    for _ in range(40):
        keys(driver, Keys.TAB)
        if not js(driver, "return document.getElementById('detail')"
                          ".contains(document.activeElement)"):
            outside.append(js(driver, "return document.activeElement.outerHTML.slice(0, 80)"))
    check("focus-trap", not outside, repr(outside[:3]))

    # Zoom with the wheel at a point: the image pixel under it stays under it.
    js(driver, "document.activeElement.blur()")
    s0 = image_state(driver)
    # A MouseEvent's clientX and clientY are whole pixels.
    cx, cy = round(s0["vx"] + s0["vw"] * 0.3), round(s0["vy"] + s0["vh"] * 0.7)
    px, py = cx - s0["vx"], cy - s0["vy"]
    u0 = ((px - s0["left"]) / s0["scale"], (py - s0["top"]) / s0["scale"])
    for _ in range(4):
        js(driver, """const v = document.querySelectorAll('#d-stage .view')[0];
            v.dispatchEvent(new WheelEvent('wheel', {deltaY: -100, clientX: arguments[0],
              clientY: arguments[1], bubbles: true, cancelable: true}));""", cx, cy)
    s1 = image_state(driver)
    u1 = ((px - s1["left"]) / s1["scale"], (py - s1["top"]) / s1["scale"])
    check("zoom-at-cursor", s1["scale"] >= 3 and s1["scale"] == int(s1["scale"])
          and abs(u1[0] - u0[0]) < 0.5 and abs(u1[1] - u0[1]) < 0.5,
          "scale %s: %r -> %r" % (s1["scale"], u0, u1))

    # Drag to each side: every edge of the image reaches its pane's edge. One drag goes through
    # WebDriver's real pointer; the long ones are the same pointer events, sent by script.
    view = driver.find_elements(By.CSS_SELECTOR, "#d-stage .view")[0]
    before = image_state(driver)
    ActionChains(driver).move_to_element(view).click_and_hold().move_by_offset(-40, -30) \
        .release().perform()
    moved = image_state(driver)
    check("drag-pans", abs(moved["left"] - before["left"] + 40) < 1
          and abs(moved["top"] - before["top"] + 30) < 1, repr([before, moved]))

    def drag(dx, dy):
        js(driver, """const v = document.querySelectorAll('#d-stage .view')[0];
            const r = v.getBoundingClientRect(), x = r.left + r.width / 2, y = r.top + r.height / 2;
            const send = (type, cx, cy) => v.dispatchEvent(new PointerEvent(type, {clientX: cx,
              clientY: cy, button: 0, buttons: 1, pointerId: 1, pointerType: 'mouse',
              isPrimary: true, bubbles: true}));
            for (let k = 0; k < 40; ++k) {
              send('pointerdown', x, y);
              send('pointermove', x + arguments[0], y + arguments[1]);
              send('pointerup', x + arguments[0], y + arguments[1]);
            }""", dx, dy)
        return image_state(driver)

    right = drag(-150, 0)
    left = drag(150, 0)
    bottom = drag(0, -100)
    top = drag(0, 100)
    check("pan-every-edge", abs(left["left"]) < 1 and abs(right["left"] + right["width"]
          - right["vw"]) < 1 and abs(top["top"]) < 1
          and abs(bottom["top"] + bottom["height"] - bottom["vh"]) < 1,
          repr([left, right, top, bottom]))

    # The new user's steps: flip, four times +, then to the far left.
    keys(driver, "0f++++")
    flip = drag(150, 0)
    check("flip-zoom-left-edge", abs(flip["left"]) < 1 and flip["scale"] >= 3,
          repr(flip))

    keys(driver, "1")
    wait_images(driver)
    keys(driver, "w")
    s = image_state(driver, 2)
    centre = (math.floor((s["vw"] / 2 - s["left"]) / s["scale"]),
              math.floor((s["vh"] / 2 - s["top"]) / s["scale"]))
    check("worst-pixel", abs(centre[0] - WORST[0]) <= 1 and abs(centre[1] - WORST[1]) <= 1
          and s["scale"] >= 8 and s["scale"] == int(s["scale"]), "%r at %s" % (centre, s["scale"]))

    keys(driver, "x")
    where = js(driver, "return document.getElementById('d-where').textContent")
    keys(driver, "x")
    where2 = js(driver, "return document.getElementById('d-where').textContent")
    check("next-region", where.startswith("edge" + HOSTILE + " 1/3: 3,40") and
          where2.startswith("mirror_leak" + HOSTILE + " 2/3: 12,200"), repr([where, where2]))

    keys(driver, "0gg")
    gain = js(driver, """const img = document.querySelector('#d-stage img[alt=diff]');
        return [img.style.filter, img.closest('figure').querySelector('figcaption').textContent,
                document.getElementById('d-gain-out').textContent]""")
    check("diff-gain", gain[0] == "brightness(4)" and "× 40" in gain[1] and gain[2] == "×4",
          repr(gain))

    driver.find_element(By.ID, "d-gain").click()
    keys(driver, "s")
    mode = js(driver, "return document.querySelector('#d-modes button.on').dataset.mode")
    check("keys-after-slider", mode == "swipe", mode)

    # The wheel over the stage zooms; it never scrolls the list behind the detail view.
    js(driver, "window.scrollTo(0, 0)")
    for _ in range(3):
        js(driver, """const v = document.querySelector('#d-stage .view');
            v.dispatchEvent(new WheelEvent('wheel', {deltaY: 120, bubbles: true,
              cancelable: true}));""")
    ActionChains(driver).scroll_by_amount(0, 400).perform()
    check("wheel-stays", js(driver, "return window.scrollY") == 0, "scrolled")

    keys(driver, Keys.ESCAPE)
    closed = js(driver, "return document.getElementById('detail').hidden")
    summary = driver.find_element(By.CSS_SELECTOR, "#rows-body .row.s-fail details.cmds summary")
    js(driver, "arguments[0].focus()", summary)
    keys(driver, Keys.ENTER)
    state = js(driver, "return [document.getElementById('detail').hidden,"
                       "document.querySelector('#rows-body .row.s-fail details.cmds').open]")
    check("enter-on-cmds", closed and state == [True, True], repr([closed, state]))


def caught_checks(driver, folder):
    driver.set_window_size(1440, 900)
    open_page(driver, folder)
    help_ = js(driver, "return document.getElementById('help').textContent")
    ids, most = all_rows(driver, "t.textContent.indexOf('caught as expected') >= 0")
    caught = [int(i) for i, c in ids if c]
    # 40 rows at 900 px: not all of them are in the document at once, and scrolling reaches each
    # row once, caught rows first (report order within a kind), at the row count aria-rowcount
    # gives (the header row and the 40).
    caught_first = [c for _, c in ids] == sorted((c for _, c in ids), reverse=True)
    check("windowed-rows", len(ids) == 40 and len({i for i, _ in ids}) == 40 and most < 40
          and caught_first and caught == sorted(caught)
          and js(driver, "return document.getElementById('rows').getAttribute('aria-rowcount')")
          == "41", "%d rows, at most %d drawn, %r" % (len(ids), most, ids))
    check("caught-rows", len(caught) == 30 and "30 caught as expected" in help_,
          "%d caught; %s" % (len(caught), help_))
    # Class chips in the class map's colours (docs/compare.md): mirror_leak is cyan, expected
    # here (dashed, ticked); edge, not expected, is yellow.
    chips = js(driver, """return Array.from(document.querySelectorAll('#rows-body .row.caught')[0]
        .querySelectorAll('.chip')).map(c => [c.textContent, c.className,
                                              c.style.getPropertyValue('--c')])""")
    check("chips", chips == [["edge 212", "chip unexpected", "#ffff00"],
                             ["✓mirror_leak 9120", "chip expected", "#00ffff"],
                             ["✓double_blend 3814", "chip expected", "#ff0000"]], repr(chips))
    js(driver, "document.activeElement.blur()")
    visited = []
    for _ in range(3):
        keys(driver, "j")
        visited.append(js(driver, "return Number(document.activeElement.dataset.i)"))
    keys(driver, "k")
    back = js(driver, "return Number(document.activeElement.dataset.i)")
    check("jk-caught", visited == caught[:3] and back == caught[1], "%r %r" % (visited, back))

    # k from the first caught row wraps to the last, which is out of the window: the list
    # scrolls to it and draws it; j from there wraps to the first again.
    keys(driver, "k")
    keys(driver, "k")
    last = js(driver, """const a = document.activeElement, r = a.getBoundingClientRect();
        return [Number(a.dataset.i), r.top >= 0 && r.bottom <= innerHeight + 1]""")
    keys(driver, "j")
    first = js(driver, """const a = document.activeElement, r = a.getBoundingClientRect();
        return [Number(a.dataset.i), r.top >= 0 && r.bottom <= innerHeight + 1]""")
    check("jk-scrolls", last == [caught[-1], True] and first == [caught[0], True],
          "%r %r" % (last, first))

    # A filter that narrows the list to one row and back to all: the list is as tall as its rows
    # again, and the last row is drawn at the bottom of the page.
    text = driver.find_element(By.ID, "f-text")
    text.send_keys(js(driver, "return document.querySelector('#rows-body .row .scene b')"
                              ".textContent"))
    one = js(driver, "return document.querySelectorAll('#rows-body .row').length")
    text.send_keys(Keys.ESCAPE)
    js(driver, "document.getElementById('f-clear').click(); window.scrollTo(0, 1e6)")
    time.sleep(0.2)
    bottom = js(driver, """const rows = document.querySelectorAll('#rows-body .row');
        const last = rows[rows.length - 1], b = last.getBoundingClientRect().bottom;
        const body = document.getElementById('rows-body').getBoundingClientRect().bottom;
        return [Number(last.dataset.i), Math.abs(b - body) < 2]""")
    check("filter-and-back", one == 1 and bottom == [int(ids[-1][0]), True],
          "%d %r" % (one, bottom))

    js(driver, "window.scrollTo(0, 2000)")
    time.sleep(0.1)
    head = js(driver, "return document.querySelector('#rows .rhead').getBoundingClientRect().top")
    check("sticky-header", js(driver, "return window.scrollY") > 1000 and abs(head) < 1,
          "header at %s" % head)

    for width, name in ((1280, "layout-1280"), (800, "layout-800")):
        driver.set_window_size(width, 900)
        wait_for(driver, "window.innerWidth === %d" % width)
        time.sleep(0.2)
        sizes = js(driver, """const d = document.documentElement;
            const cls = document.querySelector('#rows-body .classes').getBoundingClientRect();
            const th = document.querySelector('#rows-body img.t-classes').getBoundingClientRect();
            return [d.scrollWidth, d.clientWidth, cls.right, th.right];""")
        check(name, sizes[0] <= sizes[1] and sizes[2] <= sizes[1] and sizes[3] <= sizes[1],
              repr(sizes))

    driver.set_window_size(1440, 900)
    open_page(driver, folder, "#row=0")
    wait_images(driver)
    panes = js(driver, """return Array.from(document.querySelectorAll('#d-stage .view'))
        .map(v => v.getBoundingClientRect().bottom <= window.innerHeight &&
                  v.getBoundingClientRect().right <= window.innerWidth)""")
    check("detail-1440", panes == [True] * 4, repr(panes))

    driver.set_window_size(2560, 1440)
    wait_for(driver, "window.innerWidth === 2560 && document.querySelector('#d-stage .view')"
                     ".getBoundingClientRect().width > 640")
    s = image_state(driver)
    check("detail-2560", s["scale"] >= 1 and s["scale"] == int(s["scale"])
          and s["width"] == WIDTH * s["scale"], repr(s))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    driver = browser(1440, 900)
    try:
        hostile_checks(driver, sys.argv[1])
        caught_checks(driver, sys.argv[2])
    finally:
        driver.quit()
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
