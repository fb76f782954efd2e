"""Controllers that drive the environment through its own action space (joint targets)."""
