"""Drawing helpers shared by the families' scenes (no viewer or plotting library imported here)."""
