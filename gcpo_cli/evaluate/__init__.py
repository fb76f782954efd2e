"""Evaluation of a policy or controller: scenarios, agents, the episode runner, metrics, reports."""
