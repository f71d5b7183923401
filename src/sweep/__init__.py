"""railsweep orchestration layer: configs, dispatch, stores, analysis and the CLI."""

from models import __version__

__all__ = ["__version__"]
