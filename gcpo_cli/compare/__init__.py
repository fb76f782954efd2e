"""The paper's simulator and actuator-model comparison: its task, gait summary and tables."""
