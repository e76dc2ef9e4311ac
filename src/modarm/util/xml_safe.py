"""Secure XML parsing for URDF: no entity expansion, no DTD, no network."""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from modarm.errors import ModuleFormatError

_PARSER = etree.XMLParser(
    resolve_entities=False,
    no_network=True,
    load_dtd=False,
    dtd_validation=False,
    huge_tree=False,
    remove_comments=True,
    remove_blank_text=True,
)


def parse_xml(data: bytes, *, source: str) -> etree._Element:
    """Parse XML bytes into an element, refusing DTDs and entities.

    Raises:
        ModuleFormatError: malformed XML (with the parser's line number), or a DOCTYPE /
            entity declaration (never expanded).
    """
    try:
        root = etree.fromstring(data, _PARSER)
    except etree.XMLSyntaxError as err:
        line = err.lineno if err.lineno else None
        raise ModuleFormatError(f"malformed XML: {err.msg}", source=source, line=line) from err
    tree = root.getroottree()
    if tree.docinfo.internalDTD is not None or tree.docinfo.doctype:
        raise ModuleFormatError("DOCTYPE and entity declarations are not allowed", source=source)
    for el in root.iter():
        if isinstance(el, etree._Entity):
            raise ModuleFormatError(
                f"entity reference '{el.text}' is not allowed", source=source, line=el.sourceline
            )
    return root


def parse_xml_file(path: Path) -> etree._Element:
    """Read and parse an XML file (see :func:`parse_xml`)."""
    return parse_xml(Path(path).read_bytes(), source=str(path))
