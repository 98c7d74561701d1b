"""The built documentation site in headless Chromium (`make docs-check` runs this).

Every page of docs/_build/html is loaded over HTTP: each internal link
must resolve to a file of the site (and its #fragment to an element id
there), each image must load, and the index must render with the theme:
its screenshot is kept as docs/_build/screenshot-index.png.
Outside CI the tests skip without a built site or without chromium; in CI
(.ci/run builds the site first) either is a failure.
"""
import os

import pytest

from tests.docs import browser
from tests.paths import ROOT

SITE = ROOT / "docs" / "_build" / "html"
SCREENSHOT = ROOT / "docs" / "_build" / "screenshot-index.png"


@pytest.fixture(scope="module")
def site():
    if not (SITE / "index.html").is_file():
        if os.environ.get("CI"):
            pytest.fail(f"no built site at {SITE}: `make docs` first")
        pytest.skip(f"no built site at {SITE} (run `make docs`)")
    browser.need_browser()
    return SITE


@pytest.fixture(scope="module")
def driver(site):
    with browser.chromium() as d:
        yield d


@pytest.fixture(scope="module")
def served(site):
    with browser.serve(site) as base:
        yield base


@pytest.fixture(scope="module")
def pages(driver, site, served):
    return browser.crawl(driver, site, served)


def test_every_page_of_the_site_is_loaded(site, pages):
    assert len(pages) > 20  # the guide, the reference, the gallery...
    assert site / "gallery" / "roller_study.html" in pages


def test_every_internal_link_resolves(site, served, pages):
    assert browser.broken_links(site, served, pages) == []


def test_every_image_loads(site, pages):
    assert browser.broken_images(site, pages) == []
    # the gallery's figures are among them (the roller guide shows three)
    roller = pages[site / "guide" / "roller.html"]
    assert sum("sphx_glr_roller_study_" in src for src, _ in roller.images) == 3


def test_the_index_renders_with_the_theme(driver, served, site):
    from PIL import Image

    page = browser.read_page(driver, served + "index.html")
    assert page.title.startswith("bikemodels")
    heading = driver.find_element("css selector", "h1")
    assert heading.is_displayed() and heading.text.startswith("bikemodels")
    # the theme's stylesheet applied: furo's sidebar laid out beside the text
    sidebar = driver.find_element("css selector", ".sidebar-drawer")
    assert sidebar.is_displayed() and sidebar.size["width"] > 100
    toc = driver.find_elements("css selector", ".sidebar-tree a.reference.internal")
    assert len(toc) >= 10
    SCREENSHOT.unlink(missing_ok=True)
    assert driver.save_screenshot(str(SCREENSHOT))
    with Image.open(SCREENSHOT) as shot:
        colours = shot.convert("RGB").getcolors(maxcolors=1 << 16)
    assert colours is None or len(colours) > 50  # text and theme, not a blank page
