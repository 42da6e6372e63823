"""Messages for people: one line, and bounded (a hostile input can make an
error's text huge; what is printed or stored of it is not)."""

from __future__ import annotations

# The longest line of an error the package prints, and the longest error it
# stores (a sweep table's error column).
MAX_MESSAGE = 300
ELLIPSIS = "…"


def capped(text: str, limit: int = MAX_MESSAGE) -> str:
    """``text`` cut to at most ``limit`` characters, ending in an ellipsis
    when cut."""
    text = str(text)
    return text if len(text) <= limit else text[:max(limit - 1, 0)] + ELLIPSIS


def one_line(text: str, limit: int = MAX_MESSAGE) -> str:
    """``text`` on one line (runs of whitespace, newlines included, as one
    space), at most ``limit`` characters."""
    return capped(" ".join(str(text).split()), limit)
