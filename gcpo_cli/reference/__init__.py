"""Reference state-action datasets of the model-based controller (guided policy updates)."""
