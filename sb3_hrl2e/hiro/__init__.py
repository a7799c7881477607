from sb3_hrl2e.hiro.hiro import HIRO

__all__ = ["HIRO"]
