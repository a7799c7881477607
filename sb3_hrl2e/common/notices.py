"""Quiet a third-party notice that has nothing to do with our tasks.

gymnasium-robotics 1.2.1-1.4.2 prints (to stderr, not as a warning, so no warnings filter reaches
it) a notice from the ``farama_notifications`` package when it is imported: the Adroit hand tasks'
rewards changed. We import gymnasium-robotics only for its mazes (``envs.resolve_env_id``), and
the notice landed in front of our own ``error:`` lines.
"""

from __future__ import annotations


def drop_adroit_notice() -> None:
    """Remove gymnasium-robotics' Adroit notice from ``farama_notifications`` (call it before
    gymnasium-robotics is imported); other notices stay."""
    try:
        from farama_notifications import notifications
    except ImportError:
        return
    robotics = notifications.get("gymnasium_robotics", {})
    for version in [v for v, text in robotics.items() if "AdroitHand" in text]:
        del robotics[version]
