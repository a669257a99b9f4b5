"""The one error type for bad input (files, command-line values, parameters).

Every layer raises :class:`ConfigError` for input a user can fix; the ``duv`` command line turns it into one
line on stderr and exit code 2. It lives here, in the bottom layer, so that every package may raise it.
"""

from __future__ import annotations


class ConfigError(ValueError):
    """Bad user input: names the source (file or option), the field and what is allowed.

    ``str(err)`` is the single line the command line prints, e.g.
    ``sim/params/x.toml: field 'mass.m_mr': must be in [1, 100] kg (got 250)``.
    """

    def __init__(self, source: str, field: str, allowed: str) -> None:
        self.source = source
        self.field = field
        self.allowed = allowed
        super().__init__(f"{source}: field '{field}': {allowed}")
