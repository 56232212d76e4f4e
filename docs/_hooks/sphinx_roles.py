"""MkDocs hook: show the docstrings' Sphinx cross-reference roles as plain code.

The package's docstrings (numpydoc) cite other objects with Sphinx roles, e.g.
``:class:`~morphomove.robot.MorphoGearParams```. mkdocstrings renders them as the role's name
followed by the code span; this hook drops the role and applies the role's display rules: a
leading ``~`` shows only the last dotted component, ``title <target>`` shows the title.
"""

from __future__ import annotations

import re
from typing import Any

_ROLE = re.compile(r":(?:class|func|meth|mod|attr|data|exc|obj|const|pep):<code>([^<]*)</code>")
_TITLED = re.compile(r"^(?P<title>.*?)\s*&lt;[^&]*&gt;$")


def _display(target: str) -> str:
    titled = _TITLED.match(target)
    if titled:
        return titled.group("title")
    if target.startswith("~"):
        return target[1:].rsplit(".", 1)[-1]
    return target


def on_page_content(html: str, **kwargs: Any) -> str:
    """Replace every ``:role:<code>target</code>`` by ``<code>display</code>``."""
    return _ROLE.sub(lambda m: f"<code>{_display(m.group(1))}</code>", html)
