"""Text from a client or a file, shown inside a markdown element: escaped plain text, one line, bounded.

Why: viser post-processes every markdown string on the server before sending it
(``viser/_gui_handles.py: _parse_markdown``): each match of ``\\!\\[([^]]*)\\]\\(([^]]*)\\)`` -- i.e. ``![alt](path)``
-- is replaced by the file at ``path`` *read on the server* and inlined as base64. So an echoed preset name
``![x](/srv/secret.png)`` would send that file to every viewer. The same regex is quadratic on many ``![`` without a
closing ``](`` (a 30 KB payload froze the event loop for 7 s).

``plain`` backslash-escapes every ASCII punctuation character (CommonMark renders ``\\!`` as ``!``, ``\\[`` as ``[``, and
so on), so every ``[`` in the result is preceded by a backslash: the two characters ``![`` never occur, viser's
regex can never match, and its scan stays linear. Control and bidi-override characters become spaces (no line
breaks, headings or reordered text), and the text is cut to ``max_chars`` *before* anything else is done with it.
"""
from __future__ import annotations

import re

MAX_CHARS = 200  # why: a refusal message or a name; anything longer is cut (and the markdown stays small)
_PUNCTUATION = re.compile(r"""([!"#$%&'()*+,\-./:;<=>?@\[\\\]^_`{|}~])""")  # CommonMark's escapable set
_HTML_UNSAFE = re.compile(r"""[&<>"'!\[\]()\\`]""")  # markup, escapes, and viser's image regex
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029\u200b-\u200f\u202a-\u202e\u2066-\u2069]+")


def plain(text, max_chars: int = MAX_CHARS) -> str:
    """``text`` (any object: str() of it) as markdown that renders as exactly that text, at most ``max_chars``
    characters of it (then "…")."""
    s = text if isinstance(text, str) else str(text)
    if len(s) > max_chars:
        s = s[:max_chars] + "…"
    s = _CONTROL.sub(" ", s)
    return _PUNCTUATION.sub(r"\\\1", s)


def plain_html(text, max_chars: int = MAX_CHARS) -> str:
    """``text`` as HTML text (inside an HTML block of a markdown element, where backslash escapes do not apply):
    cut and cleaned as in :func:`plain`, then written as numeric character references where a character could
    start markup (``& < > " '``), a backslash or code escape (``\\ ` ``), or viser's image regex (``! [ ] ( )``):
    no tag or entity of the client's survives, and ``![`` never occurs."""
    s = text if isinstance(text, str) else str(text)
    if len(s) > max_chars:
        s = s[:max_chars] + "…"
    s = _CONTROL.sub(" ", s)
    return _HTML_UNSAFE.sub(lambda m: f"&#{ord(m.group(0))};", s)


def shown(value, max_chars: int = 40) -> str:
    """A short repr of a client's value for a refusal message (not yet escaped: ``plain`` does that where it is
    shown). Bounded before repr() can walk a huge list."""
    if isinstance(value, (list, tuple)) and len(value) > 8:
        value = list(value[:8]) + ["…"]
    if isinstance(value, dict) and len(value) > 8:
        value = dict(list(value.items())[:8])
    if isinstance(value, str) and len(value) > max_chars:
        value = value[:max_chars]
    r = repr(value)
    return r if len(r) <= max_chars else r[:max_chars] + "…"
