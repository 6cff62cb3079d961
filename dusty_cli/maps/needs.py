"""The maps extra: scipy, scikit-image and Pillow, imported only when a map is read."""

from __future__ import annotations

from types import ModuleType

from dusty_cli.errors import DustyError

INSTALL_HINT = "pip install 'dusty[maps]'"


class MissingMapsExtra(DustyError):
    """scipy, scikit-image or Pillow is not installed."""


class MapError(DustyError):
    """A map file cannot be read, or holds nothing dusty can make rooms of (exit code 1)."""


def ndimage() -> ModuleType:
    """``scipy.ndimage``, or the one-line install hint."""
    return skimage_or_scipy("scipy.ndimage")


def skimage(name: str) -> ModuleType:
    """``skimage.NAME`` (``segmentation``, ``measure``), or the one-line install hint."""
    return skimage_or_scipy(f"skimage.{name}")


def skimage_or_scipy(module: str) -> ModuleType:
    """The module ``module`` of the maps extra, or the one-line install hint."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingMapsExtra(f"reading a map needs the maps extra; install it with {INSTALL_HINT}") from None


def pillow() -> ModuleType:
    """``PIL.Image``, or the one-line install hint."""
    try:
        from PIL import Image
    except ImportError:
        raise MissingMapsExtra(f"reading a PNG map needs the maps extra; install it with {INSTALL_HINT}") from None
    return Image
