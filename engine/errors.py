# SPDX-License-Identifier: GPL-3.0-or-later
"""The engine's one error: bad input, raised before anything is changed."""


class BakeError(Exception):
    """Bad input, reported to the user as it is; raised before anything is changed."""
