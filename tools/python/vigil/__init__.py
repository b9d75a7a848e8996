"""vigil: visually-guided humanoid locomotion.

The compiled core lives in :mod:`vigil._core` (Rust, built by maturin); this package adds the
``vigil`` command line, plotting and video helpers on top of it.
"""

from vigil import _core

__version__ = _core.__version__

__all__ = ["__version__"]
