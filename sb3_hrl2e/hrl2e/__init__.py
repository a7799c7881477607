from sb3_hrl2e.hrl2e.hrl2e import HRL2E
from sb3_hrl2e.hrl2e.policies import Gates, HierarchyState, HighLevelTD3, HRL2EPolicy, LowLevelEnsemble

__all__ = ["HRL2E", "HRL2EPolicy", "HierarchyState", "HighLevelTD3", "LowLevelEnsemble", "Gates"]
