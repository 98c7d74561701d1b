"""Headless Chromium over a built Sphinx site, for tests/docs (selenium + chromedriver).

The site is served over HTTP from a local thread, as a reader's browser
gets it; each page is loaded once and what the browser made of it read
back: the links as it resolves them, the ids of its elements, and whether
each image decoded (``naturalWidth > 0``).
"""
from __future__ import annotations

import os
import shutil
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

#: Debian's chromium and chromium-driver (the Makefile's docs-check installs them).
CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")

# every image eager (a lazy one below the fold would never load), then wait
# until each has loaded or failed
_READ_PAGE = """
const images = Array.from(document.images);
images.forEach(i => { i.loading = "eager"; });
return Promise.all(images.map(i => i.complete ? null
                              : new Promise(done => { i.onload = i.onerror = done; })))
  .then(() => ({
    title: document.title,
    links: Array.from(document.querySelectorAll("a[href]"), a => a.href),
    ids: Array.from(document.querySelectorAll("[id]"), e => e.id),
    images: images.map(i => [i.currentSrc || i.src, i.complete && i.naturalWidth > 0]),
  }));
"""


@dataclass
class Page:
    """One loaded page: its title, resolved link URLs, element ids, and
    each image's URL with whether it loaded."""
    title: str
    links: list[str]
    ids: set[str]
    images: list[tuple[str, bool]]


def need_browser():
    """Skip (outside CI) or fail (in CI, which must install them) without chromium."""
    if CHROMIUM and CHROMEDRIVER:
        return
    missing = "chromium and chromium-driver (Debian: apt-get install chromium chromium-driver)"
    if os.environ.get("CI"):
        pytest.fail(f"CI needs {missing}")
    pytest.skip(f"needs {missing}")


@contextmanager
def chromium(width=1280, height=900):
    """A headless Chromium WebDriver session."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
                f"--window-size={width},{height}"):  # no sandbox: CI runs as root
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    try:
        driver.set_script_timeout(30)
        yield driver
    finally:
        driver.quit()


class _Quiet(SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@contextmanager
def serve(site: Path):
    """Serve ``site`` on a free local port; yields its base URL."""
    server = ThreadingHTTPServer(("127.0.0.1", 0), partial(_Quiet, directory=str(site)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


def read_page(driver, url) -> Page:
    """Load ``url`` and read back what the browser made of it."""
    driver.get(url)
    got = driver.execute_script(_READ_PAGE)
    return Page(got["title"], got["links"], set(got["ids"]),
                [(src, bool(ok)) for src, ok in got["images"]])


def crawl(driver, site: Path, base: str) -> dict[Path, Page]:
    """Every .html page of the site, loaded from ``base``."""
    return {path: read_page(driver, base + path.relative_to(site).as_posix())
            for path in sorted(site.rglob("*.html"))}


def target_file(site: Path, base: str, url: str) -> Path | None:
    """The file of the site an internal URL names (a folder: its index.html);
    None for a URL outside the site."""
    if not url.startswith(base):
        return None
    path = site / unquote(urlsplit(url).path).lstrip("/")
    return path / "index.html" if path.is_dir() else path


def broken_links(site: Path, base: str, pages: dict[Path, Page]) -> list[str]:
    """Every internal link that names no file, or an id its page lacks."""
    errors = []
    for path, page in pages.items():
        for url in page.links:
            target = target_file(site, base, url)
            if target is None:
                continue
            where = path.relative_to(site)
            fragment = unquote(urlsplit(url).fragment)
            if not target.is_file():
                errors.append(f"{where}: link {url} (no such file)")
            elif fragment and target in pages and fragment not in pages[target].ids:
                errors.append(f"{where}: link {url} (no element with id {fragment!r})")
    return errors


def broken_images(site: Path, pages: dict[Path, Page]) -> list[str]:
    """Every image that did not load (naturalWidth 0), page by page."""
    return [f"{path.relative_to(site)}: image {src}"
            for path, page in pages.items() for src, ok in page.images if not ok]
