"""A strict parser of the HTML reports (:mod:`analysis.report.html`) for the tests: sections,
their headings, images, attributes, first-level table rows per section, and tag nesting."""

from __future__ import annotations

from html.parser import HTMLParser

VOID = {"meta", "img", "br", "hr", "link", "input"}


class ReportDoc(HTMLParser):
    """Collects sections, headings, images, all attribute values and checks tag nesting."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.sections: list[str] = []
        self.h2_in: dict[str, int] = {}
        self.imgs: list[str] = []
        self.attrs: list[tuple[str, str]] = []
        self.meta: dict[str, str] = {}
        self.tags: set[str] = set()
        self.errors: list[str] = []
        self.text: list[str] = []
        self.tables: dict[str, list[list[str]]] = {}
        self._row: list[str] | None = None
        self._cell: list[str] | None = None

    def _section(self) -> str | None:
        return self.sections[-1] if "section" in self.stack else None

    def handle_starttag(self, tag, attrs):
        d = dict(attrs)
        self.tags.add(tag)
        self.attrs += [(k, v or "") for k, v in attrs]
        if tag == "section":
            self.sections.append(d.get("id", ""))
        if tag == "h2" and self._section():
            self.h2_in[self._section()] = self.h2_in.get(self._section(), 0) + 1
        if tag == "img":
            self.imgs.append(d.get("src", ""))
        if tag == "meta" and "name" in d:
            self.meta[d["name"]] = d.get("content", "")
        if tag == "tr" and self.stack.count("table") == 1:
            self._row = []
        if tag in ("td", "th") and self._row is not None and self.stack.count("table") == 1:
            self._cell = []
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1:] or 'nothing'}")
            return
        self.stack.pop()
        if tag in ("td", "th") and self._cell is not None and self.stack.count("table") == 1:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        if tag == "tr" and self._row is not None and self.stack.count("table") == 1:
            self.tables.setdefault(self._section() or "", []).append(self._row)
            self._row = None

    def handle_data(self, data):
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)


def parse(doc: str) -> ReportDoc:
    p = ReportDoc()
    p.feed(doc)
    p.close()
    assert not p.errors, p.errors[:3]
    assert p.stack == [], p.stack
    return p
