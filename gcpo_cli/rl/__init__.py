"""Guided constrained policy optimisation: policy, storage, PPO/aCPPO/hCPPO, guided updates."""
