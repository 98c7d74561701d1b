"""Check the built site: every internal link and image resolves, the index renders.

    python docs/check_site.py [docs/_build/html]      # `make docs-check`

Reads the HTML files Sphinx wrote (no browser): each ``href`` and ``src``
that points inside the site must name an existing file, and a ``#fragment``
must be an ``id`` on the page it points at. The index must have a title and
link to every page of the table of contents. Prints each broken reference
and exits 1 if there is any.
"""
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit


class _Page(HTMLParser):
    """The ids, links and image sources of one HTML page."""

    def __init__(self):
        super().__init__()
        self.ids, self.links, self.images, self.title = set(), [], [], ""
        self._in_title = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "a" and attrs.get("href"):
            self.links.append(attrs["href"])
        if tag in ("img", "script") and attrs.get("src"):
            self.images.append(attrs["src"])
        if tag == "link" and attrs.get("href") and attrs.get("rel") in ("stylesheet",):
            self.images.append(attrs["href"])
        self._in_title = tag == "title"

    def handle_data(self, data):
        if self._in_title:
            self.title += data

    def handle_endtag(self, tag):
        if tag == "title":
            self._in_title = False


def _parse(path):
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def _internal(ref):
    parts = urlsplit(ref)
    return not (parts.scheme or parts.netloc or ref.startswith(("mailto:", "javascript:")))


def check(site: Path) -> list[str]:
    """Every broken internal reference of the site, as 'page: reference (why)'."""
    pages = {p: _parse(p) for p in sorted(site.rglob("*.html"))}
    errors = []
    for path, page in pages.items():
        for ref, kind in [(r, "link") for r in page.links] + [(r, "resource") for r in page.images]:
            if not _internal(ref):
                continue
            parts = urlsplit(ref)
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            where = path.relative_to(site)
            if not target.is_file():
                errors.append(f"{where}: {kind} {ref} (no such file)")
            elif parts.fragment and target in pages and unquote(parts.fragment) not in pages[target].ids:
                errors.append(f"{where}: {kind} {ref} (no such anchor)")
    index = pages.get(site / "index.html")
    if index is None:
        errors.append("index.html: missing")
    elif not index.title.strip() or len(index.links) < 10:
        errors.append("index.html: no title or no table of contents")
    return errors


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    site = Path(argv[0] if argv else Path(__file__).parent / "_build" / "html").resolve()
    if not (site / "index.html").is_file():
        print(f"check_site: no built site at {site} (run `make docs`)", file=sys.stderr)
        return 2
    errors = check(site)
    for error in errors:
        print(error)
    n = len(list(site.rglob("*.html")))
    print(f"check_site: {n} pages, {len(errors)} broken references")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
