from sb3_hrl2e.hrl2e.hrl2e import HRL2E
from sb3_hrl2e.hrl2e.policies import HierarchyState, HRL2EPolicy

__all__ = ["HRL2E", "HRL2EPolicy", "HierarchyState"]
