"""Numbers as the tables and the report print them: the one formatter of every Markdown table,
timing.md and report.html.

``fmt_number(x, digits)`` writes ``digits`` decimals (``style="g"``: significant digits;
``style="auto"``: decimals, or scientific notation with two where decimals would say little,
at |x| >= 1e5 or below 10^-digits); a missing value (None, NaN, infinity) is ``missing``,
"n/a" by default. ``fmt_pct(x)`` writes an improvement, "12.34 %".
"""

from __future__ import annotations

import math
import numbers
from typing import Any

MISSING = "n/a"


def is_missing(x: Any) -> bool:
    """None, NaN or an infinity: a value a table prints as missing."""
    return x is None or (isinstance(x, numbers.Real) and not math.isfinite(x))


def fmt_number(x: Any, digits: int = 3, *, style: str = "f", missing: str = MISSING) -> str:
    """x with ``digits`` decimals ("f"), significant digits ("g"), or decimals unless the value
    is too large or too small for them ("auto", see the module's doc); ``missing`` when x is
    None, NaN or infinite."""
    if is_missing(x):
        return missing
    if style == "auto":
        if x != 0 and (abs(x) >= 1e5 or abs(x) < 10 ** (-digits)):
            return f"{x:.2e}"
        style = "f"
    if style not in ("f", "g"):
        raise ValueError(f"style: expected 'f', 'g' or 'auto', got {style!r}")
    return f"{x:.{digits}{style}}"


def fmt_pct(x: Any) -> str:
    """An improvement as "12.34 %"; "n/a" when undefined."""
    return MISSING if is_missing(x) else f"{x:.2f} %"
