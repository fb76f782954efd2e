"""Actuator models: the ideal PD, the series-elastic drive model and the actuator network."""
