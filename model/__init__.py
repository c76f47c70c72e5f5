# SPDX-License-Identifier: MIT
"""Golden model of the two-AABB traversal-and-intersection unit.

The package imports no simulator; the benches in tb/ import it, never the reverse.
"""
