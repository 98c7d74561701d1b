"""The browser checks of tests/docs find what is broken: a small made-up
site with a missing page, a missing anchor and an image that does not load."""
import pytest

from tests.docs import browser

GOOD_PNG = bytes.fromhex(  # 1 x 1 pixel
    "89504e470d0a1a0a0000000d4948445200000001000000010806000000"
    "1f15c4890000000d49444154789c6360f8cfc0f01f0005000201a5f6"
    "45400000000049454e44ae426082")


@pytest.fixture(scope="module")
def made_up(tmp_path_factory):
    browser.need_browser()
    site = tmp_path_factory.mktemp("site")
    (site / "sub").mkdir()
    (site / "good.png").write_bytes(GOOD_PNG)
    (site / "bad.png").write_bytes(b"not a png")
    (site / "index.html").write_text(
        '<html><head><title>t</title></head><body><h1 id="top">t</h1>'
        '<a href="sub/page.html#here">ok</a> <a href="#top">ok</a> <a href="sub/">ok</a>'
        '<a href="missing.html">no file</a> <a href="sub/page.html#nowhere">no anchor</a>'
        '<a href="https://example.org/x">outside</a>'
        '<img src="good.png"><img src="bad.png"><img src="absent.png"></body></html>')
    (site / "sub" / "page.html").write_text('<html><body><p id="here">x</p></body></html>')
    (site / "sub" / "index.html").write_text('<html><body>sub</body></html>')
    with browser.chromium() as driver, browser.serve(site) as base:
        yield site, base, browser.crawl(driver, site, base)


def test_a_missing_page_and_a_missing_anchor_are_found(made_up):
    site, base, pages = made_up
    errors = browser.broken_links(site, base, pages)
    assert len(errors) == 2
    assert "missing.html (no such file)" in errors[0]
    assert "#nowhere (no element with id 'nowhere')" in errors[1]


def test_an_image_that_does_not_load_is_found(made_up):
    site, _, pages = made_up
    errors = browser.broken_images(site, pages)
    assert sorted(e.rsplit("/", 1)[1] for e in errors) == ["absent.png", "bad.png"]
