"""A headless Chromium for the page tests: Selenium driving the distribution's browser and
driver (.ci/run installs Debian's chromium and chromium-driver).

Nothing is downloaded: the driver's path is given (Selenium Manager is never asked to find
or fetch one) and SE_OFFLINE is set in case it is run at all. Where the browser, the driver
or selenium is missing (a developer's laptop), `unavailable()` says which, in one line, and
the tests skip with it.
"""

import base64
import io
import os
import shutil
from pathlib import Path
from typing import Optional

CHROMIUM = os.environ.get("DRAKE_POLISH_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = (os.environ.get("DRAKE_POLISH_CHROMEDRIVER") or shutil.which("chromedriver")
                or "/usr/bin/chromedriver")
# WebGL without a GPU (Meshcat is three.js on WebGL 2): ANGLE on SwiftShader, the CPU
# renderer that ships inside Chromium. --enable-unsafe-swiftshader: recent Chromium no
# longer falls back to it for WebGL by itself. Nothing else is reached for: no
# background updates, no first-run pages.
FLAGS = ("--headless=new", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--no-default-browser-check",
         "--disable-dev-shm-usage", "--hide-scrollbars", "--mute-audio")


def unavailable() -> Optional[str]:
    """Why no browser test can run here (one line), or None when one can."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install selenium)"
    for what, path in (("Chromium", CHROMIUM), ("chromedriver", CHROMEDRIVER)):
        if not (Path(path).is_file() and os.access(path, os.X_OK)):
            return f"no {what} at {path} (apt-get install chromium chromium-driver)"
    return None


def start(profile: Path, width: int = 1280, height: int = 900):
    """A headless Chromium with a fresh profile in `profile` (a new, empty folder)."""
    os.environ["SE_OFFLINE"] = "true"      # Selenium Manager: no downloads
    os.environ["SE_AVOID_STATS"] = "true"  # nor its usage statistics
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    options = Options()
    options.binary_location = CHROMIUM
    for flag in FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={profile}")
    options.add_argument(f"--window-size={width},{height}")
    driver = webdriver.Chrome(options=options, service=Service(executable_path=CHROMEDRIVER))
    driver.set_page_load_timeout(60)
    driver.set_script_timeout(60)
    return driver


def file_url(path: Path) -> str:
    return Path(path).resolve().as_uri()


def wait_for(driver, script: str, timeout: float = 30.0, *args):
    """Waits until `script` (a JavaScript expression's body: `return ...`) is truthy; its
    value."""
    from selenium.webdriver.support.ui import WebDriverWait
    return WebDriverWait(driver, timeout, poll_frequency=0.1).until(
        lambda d: d.execute_script(script, *args))


def image_of_data_url(url: str):
    """A PIL image of a `data:image/png;base64,...` URL (a canvas' toDataURL())."""
    from PIL import Image
    return Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB")


def colours(image) -> int:
    """How many different colours an image has (1: one flat colour)."""
    found = image.getcolors(maxcolors=1 << 24)
    return len(found) if found is not None else 1 << 24


def changed_fraction(a, b, threshold: int = 24) -> float:
    """The fraction of pixels that differ by more than `threshold` (0-255) in any channel."""
    from PIL import ImageChops
    diff = ImageChops.difference(a, b).convert("L").point(lambda v: 255 if v > threshold else 0)
    return sum(diff.histogram()[255:]) / (diff.width * diff.height)


# Meshcat's page (Drake's Meshcat.StaticHtml() and the live server's) keeps its three.js
# viewer in the global `viewer`; its Animator (viewer.animator: actions, duration, pause,
# seek) replays the recording. capture_image(w, h) renders the scene and reads the canvas
# back in the same call (toDataURL), so the drawing buffer need not be preserved.
MESHCAT_READY = """
return typeof viewer !== 'undefined' && !!viewer.renderer &&
       viewer.scene_tree.find(['drake']).object.children.length > 0;
"""
ANIMATION_READY = """
return typeof viewer !== 'undefined' && viewer.animator.actions.length > 0 &&
       viewer.animator.duration > 0;
"""


def meshcat_image(driver, t: Optional[float] = None, scene: bool = True, size=(640, 480)):
    """The Meshcat canvas rendered (at animation time t: paused there), as a PIL image;
    scene=False: with Drake's objects hidden, the background alone."""
    url = driver.execute_script("""
        const [t, scene, w, h] = arguments;
        const animator = viewer.animator;
        if (t !== null) { animator.pause(); animator.seek(t); }
        const drake = viewer.scene_tree.find(['drake']).object;
        const visible = drake.visible;
        drake.visible = scene;
        const url = viewer.capture_image(w, h);
        drake.visible = visible;
        viewer.set_dirty();
        return url;
    """, t, scene, size[0], size[1])
    return image_of_data_url(url)


def full_page_screenshot(driver, path: Path, width: int = 1280):
    """A PNG of the whole page, not only the window (Chrome's DevTools protocol)."""
    height = driver.execute_script("return document.documentElement.scrollHeight")
    shot = driver.execute_cdp_cmd("Page.captureScreenshot", {
        "format": "png", "captureBeyondViewport": True,
        "clip": {"x": 0, "y": 0, "width": width, "height": height, "scale": 1}})
    Path(path).write_bytes(base64.b64decode(shot["data"]))
