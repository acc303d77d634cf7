"""Headless Chromium for the viewer's tests and screenshots (selenium, Debian's chromium and
chromium-driver). Software WebGL: --use-gl=angle --use-angle=swiftshader."""

from __future__ import annotations

import io
import os
import shutil
import time

import numpy as np


def missing() -> str | None:
    for tool in ("chromium", "chromedriver"):
        if shutil.which(tool) is None:
            return f"{tool} is not installed (scripts/bootstrap.sh --test installs chromium and chromium-driver)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (scripts/bootstrap.sh --test installs it)"
    return None


def require():
    import pytest

    why = missing()
    if why:
        if os.environ.get("KINSTACK_REQUIRE_TEST_DEPS") == "1":
            pytest.fail(why, pytrace=False)
        pytest.skip(why)


def chrome(width=1200, height=800):
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    o = Options()
    for a in ("--headless=new", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
              f"--window-size={width},{height}", "--disable-dev-shm-usage", "--hide-scrollbars"):
        o.add_argument(a)
    o.binary_location = shutil.which("chromium")
    return webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=o)


def screenshot(driver) -> np.ndarray:
    from PIL import Image

    # The page's notifications (viser warns about software WebGL) are not part of the scene.
    driver.execute_script("document.querySelectorAll('.mantine-Notifications-root, .mantine-Notification-root')"
                          ".forEach(e => e.remove());")
    return np.asarray(Image.open(io.BytesIO(driver.get_screenshot_as_png())).convert("RGB"))


def orange(img: np.ndarray) -> np.ndarray:
    """Pixels of the robot's colour (kinstack.viewer.ROBOT_COLOR under the scene's shading)."""
    r, g, b = (img[..., i].astype(int) for i in range(3))
    return (r > 110) & (r - g > 50) & (g - b > 30)


def settled(feature):
    """A condition for :func:`wait_for`: the image's ``feature`` (a boolean mask) is not empty and
    is the same as in the previous screenshot."""
    last = []

    def condition(img):
        now = feature(img)
        same = bool(last) and now.sum() > 30 and np.array_equal(now, last[0])
        last[:] = [now]
        return same

    return condition


def wait_for(driver, condition, timeout=90.0, period=1.0):
    """Screenshots until ``condition(image)`` holds; returns the image (AssertionError on timeout)."""
    end = time.monotonic() + timeout
    while True:
        img = screenshot(driver)
        if condition(img):
            return img
        if time.monotonic() > end:
            raise AssertionError("the viewer's scene did not appear in time")
        time.sleep(period)
