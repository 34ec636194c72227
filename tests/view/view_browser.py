"""`scanvdb view` in a real browser: headless Chromium driven by Selenium opens the page on
the MRI head, presses u and d, drags, and checks the picture and the status line.

It fails (never skips) when Chromium, its driver or Selenium is missing: scripts/setup.sh
installs them. Everything runs on 127.0.0.1; every wait is bounded.

Usage: view_browser.py SCANVDB MOSAIC WORKDIR [SCREENSHOT.png]
"""

import json
import os
import re
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from viewtest import Viewer, fail, read_png  # noqa: E402

exe, mosaic, work = sys.argv[1], sys.argv[2], sys.argv[3]
screenshot = sys.argv[4] if len(sys.argv) > 4 else None

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
except ImportError as e:
    fail("python3-selenium is missing (run scripts/setup.sh): %s" % e)
for tool in ("/usr/bin/chromium", "/usr/bin/chromedriver"):
    if not os.access(tool, os.X_OK):
        fail("%s is missing (run scripts/setup.sh: chromium, chromium-driver)" % tool)

# What the page draws, reduced to numbers in the page itself: the frame's pixel sum and the
# number of pixels that are not black, from the decoded image.
DIGEST_JS = """
const img = document.getElementById('frame');
const c = document.createElement('canvas');
c.width = img.naturalWidth; c.height = img.naturalHeight;
const g = c.getContext('2d');
g.drawImage(img, 0, 0);
const d = g.getImageData(0, 0, c.width, c.height).data;
let sum = 0, lit = 0;
for (let i = 0; i < d.length; i += 4) {
  const s = d[i] + d[i + 1] + d[i + 2];
  sum += s; if (s > 0) lit++;
}
return [c.width, c.height, sum, lit];
"""


def wait(driver, cond, what, timeout=60):
    deadline = time.time() + timeout
    while time.time() < deadline:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    fail("timed out waiting for %s (status: %r)" % (what, status(driver)))


def status(driver):
    return driver.find_element(By.ID, "status").text


def last(driver):
    return driver.execute_script("return window.scanvdbView && window.scanvdbView.last")


def settled_after(driver, seq):
    """Waits for a full-size frame newer than @a seq with nothing pending; returns it."""
    def ok():
        l = last(driver)
        return l if l and l["full"] and l["seq"] > seq else None
    l = wait(driver, ok, "a full-size frame after seq %d" % seq)
    time.sleep(0.4)  # a settle frame may still follow
    return wait(driver, ok, "the settled frame")


def field(text, name):
    m = re.search(r"\b%s (-?[0-9.e+-]+)" % name, text)
    if not m:
        fail("no %r in the status line %r" % (name, text))
    return float(m.group(1))


AZ0, EL0, ISO0 = 180, 89, 0.15
# Started beside the mosaic, so the command box names it without a folder.
v = Viewer(exe, [os.path.basename(mosaic), "--tile", "128x128", "--slices", "84"],
           cwd=os.path.dirname(os.path.abspath(mosaic)))
profile = os.path.join(work, "chromium-profile")
downloads = os.path.join(work, "downloads")
os.makedirs(downloads, exist_ok=True)
opts = webdriver.ChromeOptions()
opts.binary_location = "/usr/bin/chromium"
for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--user-data-dir=" + profile,
          "--window-size=1000,900", "--disable-dev-shm-usage", "--no-first-run",
          "--disable-background-networking", "--disable-extensions"):
    opts.add_argument(a)
opts.add_experimental_option("prefs", {"download.default_directory": downloads,
                                       "download.prompt_for_download": False})
driver = None
try:
    try:
        driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    except Exception as e:  # noqa: BLE001
        fail("cannot start headless Chromium: %s" % str(e).splitlines()[0])
    driver.set_page_load_timeout(60)
    driver.set_script_timeout(60)
    # The head is stored in sagittal slices (world z runs left to right, the top of the head
    # at -y): looking down z with azimuth 180 shows it in profile, upright.
    driver.get(v.url + "#az=%g&el=%g&iso=%g" % (AZ0, EL0, ISO0))
    first = settled_after(driver, 0)
    s0 = status(driver)
    d0 = driver.execute_script(DIGEST_JS)
    if d0[0] != 512 or d0[3] < 0.05 * 512 * 512:
        fail("the first frame shows too little of the head: %r" % d0)
    for part in ("iso %g" % ISO0, "mode phong", "frame 512x512", "ms/frame", "Mrays/s"):
        if part not in s0:
            fail("status line %r lacks %r" % (s0, part))
    step = field(s0, "step")
    print("first frame:", s0)
    cmd0 = wait(driver, lambda: driver.find_element(By.ID, "command").get_attribute("value"),
                "the command box")
    if not cmd0.startswith("scanvdb convert") or "--iso %g" % ISO0 not in cmd0:
        fail("command box %r" % cmd0)
    if screenshot:
        driver.save_screenshot(screenshot)
        print("screenshot:", screenshot)

    body = driver.find_element(By.TAG_NAME, "body")
    body.send_keys("u")
    after_u = settled_after(driver, first["seq"])
    s1, d1 = status(driver), driver.execute_script(DIGEST_JS)
    if abs(field(s1, "iso") - (ISO0 + step)) > 1e-6:
        fail("u: iso %g, expected %g (%r)" % (field(s1, "iso"), ISO0 + step, s1))
    if d1 == d0:
        fail("u: the picture did not change")
    body.send_keys("d")
    after_d = settled_after(driver, after_u["seq"])
    s2, d2 = status(driver), driver.execute_script(DIGEST_JS)
    if abs(field(s2, "iso") - ISO0) > 1e-6:
        fail("d: iso %g, expected %g" % (field(s2, "iso"), ISO0))
    if d2 != d0:
        fail("u then d did not give back the same picture: %r vs %r" % (d2, d0))

    # Drag 100 pixels to the right in small moves: the azimuth falls by 0.4 degrees per pixel.
    frames_before = driver.execute_script("return window.scanvdbView.frames")
    t0 = time.time()
    vp = driver.find_element(By.ID, "viewport")
    chain = ActionChains(driver, duration=20).move_to_element(vp).click_and_hold()
    for _ in range(25):
        chain.move_by_offset(4, 0)
    chain.release().perform()
    drag_s = time.time() - t0
    drag_frames = driver.execute_script("return window.scanvdbView.frames") - frames_before
    after_drag = settled_after(driver, after_d["seq"])
    s3, d3 = status(driver), driver.execute_script(DIGEST_JS)
    if abs(field(s3, "az") - (AZ0 - 40)) > 1e-6:
        fail("drag: azimuth %g, expected %g (%r)" % (field(s3, "az"), AZ0 - 40, s3))
    if d3 == d0:
        fail("drag: the picture did not change")
    cmd = driver.find_element(By.ID, "command").get_attribute("value")
    if "--azimuth %g" % (AZ0 - 40) not in cmd or "--iso %g" % ISO0 not in cmd:
        fail("command box %r does not follow the view" % cmd)
    print("after the drag:", s3)
    # Frames taken while the view moved come from the coarse copy (the server renders lod=1).
    coarse = driver.execute_script("return window.scanvdbView.coarse")
    if coarse < 1:
        fail("no coarse-level frame arrived while the view moved")
    print("coarse-level frames while moving: %d" % coarse)

    # m cycles the modes (phong -> slice), x picks the slice axis and centres the slice, the
    # arrows and PageUp/PageDown move it, r resets the camera.
    from selenium.webdriver.common.keys import Keys
    seq = after_drag["seq"]
    nx = 128  # the mosaic's slices are 128x128, 84 of them: index x runs 0..127

    def press(key):
        global seq
        body.send_keys(key)
        seq = settled_after(driver, seq)["seq"]
        return status(driver)

    s = press("m")
    if "mode slice" not in s:
        fail("m: %r" % s)
    dslice = driver.execute_script(DIGEST_JS)
    s = press("x")
    if "slice x=%d" % ((nx - 1) // 2) not in s and "slice x=%d" % (nx // 2) not in s:
        fail("x: %r" % s)
    centre = int(re.search(r"slice x=(\d+)", s).group(1))
    if driver.execute_script(DIGEST_JS) == dslice:
        fail("x: the slice picture did not change")
    for key, want in ((Keys.ARROW_UP, centre + 1), (Keys.PAGE_DOWN, centre - 9),
                      (Keys.ARROW_LEFT, centre - 10), (Keys.PAGE_UP, centre)):
        s = press(key)
        if "slice x=%d" % want not in s:
            fail("slice key: %r, expected x=%d" % (s, want))
    s = press("r")
    if "az 0 el 0 zoom 1" not in s:
        fail("r: %r" % s)
    # Progressive: the first frame while input is active is reduced (the page has no cost
    # estimate yet), and every wait above ended on a full-size one.
    reduced = driver.execute_script("return window.scanvdbView.reduced")
    if reduced < 1:
        fail("no reduced-size frame arrived while input was active")
    print("keys ok; reduced-size frames received while input was active: %d" % reduced)

    # Save full resolution: the downloaded PNG holds the served full-size frame of this view.
    driver.find_element(By.ID, "save").click()
    saved = os.path.join(downloads, "scanvdb-view-%s.png" % "slice")
    wait(driver, lambda: os.path.exists(saved) and os.path.getsize(saved) > 0, "the saved PNG")
    time.sleep(0.3)
    state = driver.execute_script("return window.scanvdbView.state")
    params = {"mode": state["mode"], "iso": state["iso"], "w": state["size"], "h": state["size"],
              "axis": state["axis"], "slice": state["slice"], "az": state["az"], "el": state["el"],
              "zoom": state["zoom"], "format": "png"}
    st, h, served = v.get("/api/frame", params)
    if st != 200 or read_png(open(saved, "rb").read()) != read_png(served):
        fail("the saved PNG is not the full-size frame of the view")
    print("saved", saved)

    # The window box: a window typed and confirmed changes the slice, shows in the status line
    # and in the command box.
    st, h, body = v.get("/api/info")
    vinfo = json.loads(body)
    lo_v, hi_v = vinfo["min"], vinfo["max"]
    typed = "%g,%g" % ((lo_v + hi_v) / 2, (hi_v - lo_v) / 4)
    before = driver.execute_script(DIGEST_JS)
    box = driver.find_element(By.ID, "window")
    box.clear()
    box.send_keys(typed + Keys.ENTER)
    seq = settled_after(driver, seq)["seq"]
    if "window %s" % typed not in status(driver):
        fail("window box: status %r" % status(driver))
    if driver.execute_script(DIGEST_JS) == before:
        fail("window box: the slice picture did not change")
    wait(driver, lambda: "--window %s" % typed in
         driver.find_element(By.ID, "command").get_attribute("value"), "the window in the command box")
    print("window box ok:", typed)
    print("drag: %d frames in %.2f s (%.1f frames/s, as the browser received them)" %
          (drag_frames, drag_s, drag_frames / max(drag_s, 1e-6)))

finally:
    if driver:
        driver.quit()
    code = v.stop()
    shutil.rmtree(profile, ignore_errors=True)
if code != 0:
    fail("scanvdb view exited %d after SIGTERM" % code)
print("ok")
